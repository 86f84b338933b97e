//! The suite's binary package's build script:
//!
//! 1. the rpath to the MuJoCo runtime for the suite's binary and its end-to-end tests (the
//!    folder comes from harness/build.rs, which fetches the runtime, through the `links`
//!    metadata `DEP_MUJOCO_RUNTIME_LIBDIR`);
//! 2. a copy of that runtime in the user's data folder
//!    (`$XDG_DATA_HOME/gantry-suite/mujoco-3.17.0/lib`, by default
//!    `~/.local/share/gantry-suite/...`), also on the rpath, with `$ORIGIN/../lib/gantry-suite`
//!    and `$ORIGIN` for a packager who puts the library beside the binary: a binary that
//!    `cargo install` built still finds MuJoCo after its checkout is deleted;
//! 3. `embedded.rs` in OUT_DIR: every file of models/, scenarios/ (top level) and specs/, as
//!    bytes, which the binary unpacks into its data folder when it runs away from its
//!    checkout (see `Defaults`);
//! 4. the test FMUs (git-ignored): `examples/fmu/pd.fmu`, `examples/fmu/pd/pd.c` compiled
//!    against the standard FMI 2.0 headers (vendor/fmi-sys/fmi-standard2/headers) into
//!    `binaries/linux64/pd.so`, and its FMI 3.0 twin `examples/fmu/pd3.fmu` from
//!    `examples/fmu/pd3/pd3.c` (vendor/fmi-sys/fmi-standard3/headers, `binaries/x86_64-linux`
//!    as FMI 3.0 names the platform), both with the law of `examples/fmu/pd/pd_law.h`, and
//!    `examples/fmu/misbehave.fmu`, the PD that crashes, hangs, allocates, opens a socket or
//!    writes outside its folders on purpose (`examples/fmu/misbehave/misbehave.c`), and
//!    `tests/fixtures/escape.fmu`, the PD that tries every way out of the sandbox
//!    (`tests/fixtures/escape/escape.c`, for tests/it/escape.rs); each zipped with its
//!    `modelDescription.xml`, written under a temporary name and renamed into place.
use std::io::Write;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    println!("cargo::rerun-if-env-changed=XDG_DATA_HOME");
    println!("cargo::rerun-if-env-changed=HOME");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
        if let Some(user) = user_runtime_dir() {
            match copy_runtime(Path::new(&dir), &user) {
                Ok(()) => println!("cargo::rustc-link-arg=-Wl,-rpath,{}", user.display()),
                Err(e) => println!(
                    "cargo::warning=MuJoCo's runtime was not copied to {}: {e}",
                    user.display()
                ),
            }
        }
        println!("cargo::rustc-link-arg=-Wl,-rpath,$ORIGIN/../lib/gantry-suite:$ORIGIN");
    }
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    if let Err(e) = embed(&root) {
        panic!("cannot embed the default files: {e}");
    }
    println!("cargo::rerun-if-changed=examples/fmu/pd/pd_law.h");
    println!("cargo::rerun-if-changed=examples/fmu/pd/fmi2_wrapper.h");
    let fmu2 = |id, dir| TestFmu {
        id,
        dir,
        standard: "fmi-standard2",
        platform: "linux64",
    };
    for fmu in [
        fmu2("pd", "examples/fmu"),
        fmu2("misbehave", "examples/fmu"),
        fmu2("escape", "tests/fixtures"),
        TestFmu {
            id: "pd3",
            dir: "examples/fmu",
            standard: "fmi-standard3",
            platform: "x86_64-linux",
        },
    ] {
        if let Err(e) = fmu.build(&root) {
            println!(
                "cargo::warning=the test FMU {}/{}.fmu was not built: {e}",
                fmu.dir, fmu.id
            );
        }
    }
}

/// `$XDG_DATA_HOME/gantry-suite/mujoco-3.17.0/lib` (or `~/.local/share/...`).
fn user_runtime_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))?;
    Some(base.join("gantry-suite").join("mujoco-3.17.0").join("lib"))
}

/// Copies `libmujoco.so.3.17.0` from `from` into `to` unless an identical copy is there
/// (same size and bytes), under a temporary name renamed into place.
fn copy_runtime(from: &Path, to: &Path) -> Result<(), String> {
    const LIB: &str = "libmujoco.so.3.17.0";
    let src = from.join(LIB);
    let dst = to.join(LIB);
    let bytes = std::fs::read(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    if std::fs::read(&dst).is_ok_and(|b| b == bytes) {
        return Ok(());
    }
    std::fs::create_dir_all(to).map_err(|e| format!("{}: {e}", to.display()))?;
    let tmp = to.join(format!(".{LIB}.partial-{}", std::process::id()));
    std::fs::write(&tmp, &bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, &dst).map_err(|e| format!("{}: {e}", dst.display()))
}

/// `embedded.rs`: `pub const FILES: &[(&str, &[u8])]`, every default file by its path in
/// the repository.
fn embed(root: &Path) -> Result<(), String> {
    let mut files = vec![];
    for dir in ["models", "scenarios", "specs"] {
        println!("cargo::rerun-if-changed={dir}");
        let mut names: Vec<String> = std::fs::read_dir(root.join(dir))
            .map_err(|e| format!("{dir}: {e}"))?
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.ends_with(".xml") || n.ends_with(".toml"))
            .collect();
        names.sort();
        for n in names {
            println!("cargo::rerun-if-changed={dir}/{n}");
            files.push(format!("{dir}/{n}"));
        }
    }
    let mut out = String::from(
        "/// Every default file, by its path in the repository.\npub const FILES: &[(&str, &[u8])] = &[\n",
    );
    for f in &files {
        let abs = root.join(f);
        out.push_str(&format!(
            "    ({f:?}, include_bytes!({:?})),\n",
            abs.display().to_string()
        ));
    }
    out.push_str("];\n");
    let path = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("embedded.rs");
    std::fs::write(&path, out).map_err(|e| format!("{}: {e}", path.display()))
}

/// One test FMU: its model identifier (its folder under `dir`, its C file, its library,
/// `dir/<id>.fmu`), the headers of its FMI version, and the platform folder that version
/// names.
struct TestFmu {
    id: &'static str,
    dir: &'static str,
    standard: &'static str,
    platform: &'static str,
}

impl TestFmu {
    fn build(&self, root: &Path) -> Result<(), String> {
        let id = self.id;
        let src = root.join(self.dir).join(id);
        let headers = root.join("vendor/fmi-sys").join(self.standard).join("headers");
        let c_file = src.join(format!("{id}.c"));
        for f in [&c_file, &src.join("modelDescription.xml")] {
            println!("cargo::rerun-if-changed={}", f.display());
        }
        let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
        let lib = out.join(format!("{id}.so"));
        // The C compiler the cc crate would use; a shared library, with the C standard's
        // floating point (no contraction into fused multiply-adds: the FMU must compute what
        // rust-ctrl's PD computes).
        let cc = cc::Build::new().get_compiler();
        let status = cc
            .to_command()
            .args(["-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99"])
            .arg("-I")
            .arg(&headers)
            .arg("-I")
            .arg(root.join("examples/fmu/pd"))
            .arg(&c_file)
            .arg("-o")
            .arg(&lib)
            .arg("-lm")
            .status()
            .map_err(|e| format!("cannot run the C compiler: {e}"))?;
        if !status.success() {
            return Err(format!("the C compiler failed ({status})"));
        }
        let fmu = root.join(self.dir).join(format!("{id}.fmu"));
        let tmp = fmu.with_file_name(format!(".{id}.fmu.partial-{}", std::process::id()));
        let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
        let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(file);
        let lib_name = format!("binaries/{}/{id}.so", self.platform);
        let opts = zip::write::SimpleFileOptions::default();
        for (name, bytes) in [
            ("modelDescription.xml", read(&src.join("modelDescription.xml"))?),
            (lib_name.as_str(), read(&lib)?),
        ] {
            zip.start_file(name, opts).map_err(|e| e.to_string())?;
            zip.write_all(&bytes).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))
    }
}
