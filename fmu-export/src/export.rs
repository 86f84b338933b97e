//! `export-fmu SCENARIO.toml --out gantry.fmu`: the scenario's plant as an FMI 2.0
//! co-simulation FMU.
//!
//! ```text
//! gantry.fmu
//! ├── modelDescription.xml          the variables of `variables::Layout`, the GUID
//! ├── resources/scenario.toml       the scenario, its controllers replaced by a placeholder,
//! ├── resources/model/<model>.xml   its model (and the files the model names)
//! └── binaries/linux64/gantry.so    this crate's cdylib (rpath $ORIGIN)
//!     binaries/linux64/libmujoco.so.3.17.0   the MuJoCo runtime the suite links
//! ```
//!
//! The FMU is assembled in a staging folder beside `--out`, checked by loading its
//! `resources/` exactly as the FMU's binary will (so a scenario the FMU would refuse is
//! refused here, naming the key), zipped into `<out>.partial`, and renamed into place: a
//! failed export leaves no file that looks like an FMU. Entries are written in a fixed
//! order with a fixed timestamp, so the same scenario and build give the same bytes.
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use harness::HarnessError;
use harness::setup::experiment::{Context, Experiment, Overrides};

use crate::instance::{Resources, SCENARIO_FILE};
use crate::variables::MODEL_IDENTIFIER;

/// What an export wrote.
#[derive(Clone, Debug)]
pub struct Exported {
    /// The .fmu written.
    pub path: PathBuf,
    /// Its GUID.
    pub guid: String,
    /// Its input variables.
    pub inputs: Vec<String>,
    /// Its output variables.
    pub outputs: Vec<String>,
    /// How many parameters it has.
    pub parameters: usize,
    /// Its size (bytes).
    pub bytes: u64,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> HarnessError + '_ {
    move |err| HarnessError::Write {
        path: path.to_path_buf(),
        err,
    }
}

fn rule(path: &Path, key: &str, why: impl std::error::Error + Send + Sync + 'static) -> HarnessError {
    HarnessError::rule(path, key, why)
}

/// Why a scenario that loads cannot be exported.
#[derive(Debug)]
enum ExportRule {
    /// The FMU's resources do not load back as the FMU will load them.
    AsAnFmu(String),
    /// The MuJoCo runtime this process uses was not found, to be carried into the FMU.
    NoRuntime(String),
    /// The model has a `<compiler meshdir=...>` (or `texturedir`, `assetdir`) folder.
    CompilerFolder {
        /// The model file.
        model: PathBuf,
        /// The attribute (`meshdir`, ...).
        dir: String,
    },
    /// The model names a file outside its folder.
    OutsideFolder {
        /// The model file.
        model: PathBuf,
        /// The file as named.
        file: String,
    },
}

impl std::fmt::Display for ExportRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::AsAnFmu(m) => write!(f, "as an FMU: {m}"),
            Self::NoRuntime(m) => write!(f, "{m}"),
            Self::CompilerFolder { model, dir } => write!(
                f,
                "{}: its <compiler {dir}...> folder is not carried into an FMU; name each file relative to the model instead",
                model.display()
            ),
            Self::OutsideFolder { model, file } => write!(
                f,
                "{} names the file '{file}', outside its folder: an FMU carries the model's folder only",
                model.display()
            ),
        }
    }
}

impl std::error::Error for ExportRule {}

/// Exports the plant of `scenario` (loaded with `ctx`) to `out`, with the FMU binary
/// `library` (see [`find_library`]).
pub fn export(scenario: &Path, ctx: &Context, out: &Path, library: &Path) -> Result<Exported, HarnessError> {
    let text = fs::read_to_string(scenario).map_err(|err| HarnessError::Read {
        path: scenario.to_path_buf(),
        err,
    })?;
    let mut table: toml::Table = harness::setup::scenario::from_toml(&text, scenario)?;
    // The plant needs no controller: a placeholder keeps the file a scenario, and the
    // user's own kinds need not be known to the FMU.
    let mut placeholder = toml::Table::new();
    placeholder.insert("kind".into(), toml::Value::String("pd".into()));
    table.insert(
        "controllers".into(),
        toml::Value::Array(vec![toml::Value::Table(placeholder)]),
    );
    if let Some(x) = table.get_mut("x_axis").and_then(|x| x.as_table_mut()) {
        x.remove("controller");
    }
    let stripped = toml::to_string(&table).map_err(|e| rule(scenario, "", e))?;
    let exp = Experiment::parse(stripped, scenario, ctx, &Overrides::default())?;
    let model_name = exp
        .model_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model.xml".into());
    table.insert("model".into(), toml::Value::String(format!("model/{model_name}")));

    let out_dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let stage = out_dir.join(format!(
        ".{}.staging-{}",
        out.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&stage);
    let result = assemble(scenario, &exp, &table, &model_name, &stage, out, library);
    let _ = fs::remove_dir_all(&stage);
    result
}

fn assemble(
    scenario: &Path,
    exp: &Experiment,
    table: &toml::Table,
    model_name: &str,
    stage: &Path,
    out: &Path,
    library: &Path,
) -> Result<Exported, HarnessError> {
    let res_dir = stage.join("resources");
    let model_dir = res_dir.join("model");
    fs::create_dir_all(&model_dir).map_err(io(&model_dir))?;
    let mut files: Vec<(String, PathBuf)> = vec![];
    let model_copy = model_dir.join(model_name);
    fs::copy(&exp.model_path, &model_copy).map_err(io(&model_copy))?;
    files.push((format!("resources/model/{model_name}"), model_copy));
    for rel in referenced_files(&exp.model_path, scenario)? {
        let from = exp.model_path.parent().unwrap_or(Path::new(".")).join(&rel);
        let to = model_dir.join(&rel);
        if let Some(p) = to.parent() {
            fs::create_dir_all(p).map_err(io(p))?;
        }
        fs::copy(&from, &to).map_err(|err| HarnessError::Read {
            path: from.clone(),
            err,
        })?;
        files.push((format!("resources/model/{rel}"), to));
    }

    let body = toml::to_string(table).map_err(|e| rule(scenario, "", e))?;
    let res_text = format!(
        "# The plant of {} as an FMU (gantry-suite export-fmu): the scenario as written, its\n\
         # controllers replaced by a placeholder (the host's controller drives the plant), its\n\
         # model copied beside it. Model sha256: {}\n{body}",
        scenario.display(),
        exp.model_sha256
    );
    let res_scenario = res_dir.join(SCENARIO_FILE);
    fs::write(&res_scenario, &res_text).map_err(io(&res_scenario))?;
    files.push((format!("resources/{SCENARIO_FILE}"), res_scenario));

    // The FMU's own check: its resources load as the binary will load them.
    let res = Resources::load(&res_dir).map_err(|r| rule(scenario, "", ExportRule::AsAnFmu(r.message)))?;
    let guid = crate::guid(&res.text);
    let layout = &res.layout;
    let description = format!(
        "MuJoCo gantry plant of scenario '{}' ({}): dead-zone, effects and mechanisms of the scenario",
        exp.name, exp.file.title
    );
    let md = stage.join("modelDescription.xml");
    fs::write(
        &md,
        layout.model_description(&format!("gantry {}", exp.name), &guid, &description),
    )
    .map_err(io(&md))?;
    files.insert(0, ("modelDescription.xml".into(), md));

    let bin = stage.join("binaries").join("linux64");
    fs::create_dir_all(&bin).map_err(io(&bin))?;
    let so = bin.join(format!("{MODEL_IDENTIFIER}.so"));
    fs::copy(library, &so).map_err(|err| HarnessError::Read {
        path: library.to_path_buf(),
        err,
    })?;
    files.push((format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), so));
    let mujoco = mujoco_runtime().map_err(|m| rule(scenario, "", ExportRule::NoRuntime(m)))?;
    let mj_name = mujoco
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mj = bin.join(&mj_name);
    fs::copy(&mujoco, &mj).map_err(|err| HarnessError::Read {
        path: mujoco.clone(),
        err,
    })?;
    files.push((format!("binaries/linux64/{mj_name}"), mj));

    let partial = out.with_extension("fmu.partial");
    zip_into(&partial, &files)?;
    fs::rename(&partial, out).map_err(io(out))?;
    let bytes = fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    let names = |pred: fn(&crate::variables::Role) -> bool| {
        layout
            .vars
            .iter()
            .filter(|v| pred(&v.role))
            .map(|v| v.name.clone())
            .collect::<Vec<_>>()
    };
    Ok(Exported {
        path: out.to_path_buf(),
        guid,
        inputs: names(|r| matches!(r, crate::variables::Role::Input(_))),
        outputs: names(|r| matches!(r, crate::variables::Role::Output(_))),
        parameters: layout.vars.iter().filter(|v| v.is_parameter()).count(),
        bytes,
    })
}

/// The files the model names (`file="..."`), relative to its folder. A compiler folder
/// (`meshdir`, `texturedir`, `assetdir`), an absolute path or one that leaves the folder
/// is refused: the FMU could not carry it as it is.
fn referenced_files(model: &Path, scenario: &Path) -> Result<Vec<String>, HarnessError> {
    let text = fs::read_to_string(model).map_err(|err| HarnessError::Read {
        path: model.to_path_buf(),
        err,
    })?;
    for dir in ["meshdir=", "texturedir=", "assetdir="] {
        if text.contains(dir) {
            let dir = dir.trim_end_matches('=').to_string();
            let model = model.to_path_buf();
            return Err(rule(scenario, "model", ExportRule::CompilerFolder { model, dir }));
        }
    }
    let mut out = vec![];
    let mut rest = text.as_str();
    while let Some(i) = rest.find("file=\"") {
        rest = &rest[i + 6..];
        let Some(end) = rest.find('"') else { break };
        let rel = &rest[..end];
        rest = &rest[end..];
        if rel.starts_with('/') || rel.split('/').any(|p| p == "..") {
            let (model, file) = (model.to_path_buf(), rel.to_string());
            return Err(rule(scenario, "model", ExportRule::OutsideFolder { model, file }));
        }
        if !out.iter().any(|o| o == rel) {
            out.push(rel.to_string());
        }
    }
    Ok(out)
}

/// The MuJoCo library this process runs with (the one the FMU's binary is linked against).
fn mujoco_runtime() -> Result<PathBuf, String> {
    let maps = fs::read_to_string("/proc/self/maps").map_err(|e| format!("cannot read /proc/self/maps: {e}"))?;
    maps.lines()
        .filter_map(|l| l.split_whitespace().nth(5))
        .find(|p| {
            Path::new(p)
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("libmujoco.so"))
        })
        .map(PathBuf::from)
        .ok_or_else(|| "the MuJoCo runtime is not loaded in this process: cannot put it into the FMU".into())
}

/// The FMU's binary (this crate's cdylib): `GANTRY_FMU_LIB`, or the newest
/// `libgantry_fmu.so` cargo built beside the running program (`target/<profile>/` or its
/// `deps/`: `cargo run` builds it with the suite, which links this crate).
pub fn find_library(exe: &Path) -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("GANTRY_FMU_LIB") {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("GANTRY_FMU_LIB = {}: no such file", p.display()))
        };
    }
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [
        dir.join("libgantry_fmu.so"),
        dir.join("deps").join("libgantry_fmu.so"),
        dir.join("..").join("libgantry_fmu.so"),
    ];
    candidates
        .iter()
        .filter_map(|p| Some((fs::metadata(p).ok()?.modified().ok()?, p.clone())))
        .max_by_key(|(t, _)| *t)
        .map(|(_, p)| p)
        .ok_or_else(|| {
            format!(
                "the FMU's binary libgantry_fmu.so is not beside {} (build it with `cargo build --release -p gantry-fmu`, or set GANTRY_FMU_LIB)",
                exe.display()
            )
        })
}

/// Zips `files` (name in the FMU, file) into `path`: deflated, in the given order, with a
/// fixed time; the binaries executable.
fn zip_into(path: &Path, files: &[(String, PathBuf)]) -> Result<(), HarnessError> {
    use zip::write::SimpleFileOptions;
    let f = fs::File::create(path).map_err(io(path))?;
    let mut z = zip::ZipWriter::new(f);
    let zerr = |e: zip::result::ZipError| HarnessError::Write {
        path: path.to_path_buf(),
        err: std::io::Error::other(e),
    };
    for (name, file) in files {
        let mode = if name.ends_with(".so") || name.contains(".so.") {
            0o755
        } else {
            0o644
        };
        let opts = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(mode);
        z.start_file(name.as_str(), opts).map_err(zerr)?;
        let bytes = fs::read(file).map_err(|err| HarnessError::Read {
            path: file.clone(),
            err,
        })?;
        z.write_all(&bytes).map_err(io(path))?;
    }
    z.finish().map_err(zerr)?;
    Ok(())
}
