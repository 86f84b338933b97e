//! What a fit writes: `fit.json` (the numbers), `fitted.toml` (the base with the fitted
//! values, which `run`, `check`, `compare` and `sweep` take as it is) with `fitted.xml`
//! where MJCF attributes were fitted, and `replay/<recording>.csv`. Every file is written
//! whole or not at all ([`write_atomic`]).
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::MjSpec;
use serde::Serialize;

use super::setup::{Fit, Target};
use super::solve::{FitOutcome, ParamResult, Score, Screened};
use crate::error::{HarnessError, LoadError, Problem};
use crate::plant::attribute::{AttributeEdit, apply_all};
use crate::render::output::write_atomic;

/// `fit.json`.
#[derive(Serialize)]
struct FitJson<'a> {
    name: &'a str,
    fit_file: String,
    base: String,
    params: &'a [ParamResult],
    correlation_keys: &'a [String],
    correlation: &'a [Vec<f64>],
    recordings: &'a [Score],
    integer_screening: &'a [Screened],
    iterations: usize,
    /// The replays the fit made (the word the console and docs use).
    #[serde(rename = "replays")]
    rollouts: usize,
    converged: bool,
    stop: &'static str,
    rms_with_fitted_starts_um: f64,
    wall_s: f64,
    threads: usize,
    warnings: Vec<&'a str>,
    trace: &'a [super::lm::TracePoint],
}

/// Writes every file of the fit into `out` (which exists); returns them in order.
pub fn write_all(fit: &Fit, o: &FitOutcome, out: &Path, threads: usize) -> Result<Vec<PathBuf>, HarnessError> {
    let mut files = vec![];
    let replay_dir = out.join("replay");
    std::fs::create_dir_all(&replay_dir).map_err(|err| HarnessError::Write {
        path: replay_dir.clone(),
        err,
    })?;
    for r in &o.replays {
        let mut csv = String::from("t,x_measured,x_sim,segment\n");
        for (t, m, s, j) in &r.rows {
            let _ = writeln!(csv, "{t:.6},{m:.9e},{s:.9e},{j}");
        }
        let p = replay_dir.join(format!("{}.csv", r.name));
        write_atomic(&p, csv.as_bytes())?;
        files.push(p);
    }
    let edits: Vec<AttributeEdit> = fit
        .params
        .iter()
        .zip(&o.values)
        .filter_map(|(p, &v)| match &p.target {
            Target::Model(e) => Some(AttributeEdit { value: v, ..e.clone() }),
            Target::Scenario => None,
        })
        .collect();
    let mut table = fit.scenario_with(&o.values)?;
    table.insert("name".into(), toml::Value::String(format!("{}_fitted", fit.file.name)));
    reanchor(&mut table, fit.base_path.parent().unwrap_or(Path::new(".")), out);
    let model = if edits.is_empty() {
        crate::setup::scaffold::relative(out, &fit.base.model_path)
    } else {
        let xml = fitted_xml(&fit.base.model_path, &edits)?;
        let p = out.join("fitted.xml");
        write_atomic(&p, xml.as_bytes())?;
        files.push(p);
        "fitted.xml".to_string()
    };
    table.insert("model".into(), toml::Value::String(model));
    let mut text = format!(
        "# The plant of {} fitted by `gantry-suite fit {}`: its fitted keys set ({}).\n",
        fit.base_path.display(),
        fit.path.display(),
        fit.params.iter().map(|p| p.key.as_str()).collect::<Vec<_>>().join(", ")
    );
    text.push_str(
        &toml::to_string(&table).map_err(|e| {
            HarnessError::in_file(out.join("fitted.toml"), "(top level)", Problem::Parse(e.to_string()))
        })?,
    );
    let p = out.join("fitted.toml");
    write_atomic(&p, text.as_bytes())?;
    files.push(p);
    let json = FitJson {
        name: &fit.file.name,
        fit_file: fit.path.display().to_string(),
        base: fit.base_path.display().to_string(),
        params: &o.params,
        correlation_keys: &o.correlated,
        correlation: &o.correlation,
        recordings: &o.scores,
        integer_screening: &o.screening,
        iterations: o.iterations,
        rollouts: o.rollouts,
        converged: o.converged(),
        stop: o.stop.name(),
        rms_with_fitted_starts_um: o.rms_shooting_um,
        wall_s: o.wall_s,
        threads,
        warnings: o.warnings.iter().map(|w| w.message.as_str()).collect(),
        trace: &o.trace,
    };
    let p = out.join("fit.json");
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| HarnessError::in_file(&p, "(top level)", Problem::Parse(e.to_string())))?;
    write_atomic(&p, text.as_bytes())?;
    files.push(p);
    Ok(files)
}

// SAFETY: the signatures of MuJoCo 3.17.0's (checked in its library: both use one
// thread-local int).
#[allow(unsafe_code)]
unsafe extern "C" {
    /// The significant digits of the numbers MuJoCo's XML writer prints on this thread (6
    /// unless set): exported hooks of MuJoCo's own (`src/xml/xml_numeric_format.h`, which
    /// its tests use for full precision), in the pinned 3.17.0 a thread-local `int`.
    fn _mjPRIVATE__get_xml_precision() -> std::ffi::c_int;
    fn _mjPRIVATE__set_xml_precision(digits: std::ffi::c_int);
}

/// MuJoCo's XML writer at 15 significant digits on this thread while this lives, as before
/// after.
///
/// Why: six would write a fitted mass of 17.000323 kg as 17.0003, 0.12 of its standard
/// error off what fit.json reports. Fifteen, not seventeen: every number a person wrote
/// (0.21, 0.0002) reads back as written, so fitted.xml differs from the original only where
/// the fit changed it (and the inertia a mass scales), and a fitted value is within 10⁻¹⁵
/// of itself.
struct XmlDigits(std::ffi::c_int);

impl XmlDigits {
    fn fifteen() -> Self {
        // SAFETY: both read or write one thread-local int of MuJoCo's.
        #[allow(unsafe_code)]
        let before = unsafe {
            let d = _mjPRIVATE__get_xml_precision();
            _mjPRIVATE__set_xml_precision(15);
            d
        };
        Self(before)
    }
}

impl Drop for XmlDigits {
    fn drop(&mut self) {
        // SAFETY: as in `fifteen`.
        #[allow(unsafe_code)]
        unsafe {
            _mjPRIVATE__set_xml_precision(self.0)
        };
    }
}

/// The base's relative files re-anchored from its folder to `out`, so that `fitted.toml`
/// runs where it is written, as `model` is: a table reference's `file` (`trajectory`,
/// `x_axis.trajectory`) and a `python` or `fmu` controller's `path`. A python `module` is
/// looked up from the scenario's folder too, and a fitted.toml away from the base's loses
/// it (README); an absolute path stays as it is.
fn reanchor(table: &mut toml::Table, base_dir: &Path, out: &Path) {
    let fix = |v: Option<&mut toml::Value>| {
        if let Some(toml::Value::String(s)) = v
            && Path::new(s.as_str()).is_relative()
        {
            *s = crate::setup::scaffold::relative(out, &base_dir.join(s.as_str()));
        }
    };
    let table_file = |t: Option<&mut toml::Value>| {
        if let Some(toml::Value::Table(t)) = t
            && t.get("kind").and_then(toml::Value::as_str) == Some("table")
        {
            fix(t.get_mut("file"));
        }
    };
    table_file(table.get_mut("trajectory"));
    if let Some(toml::Value::Table(x)) = table.get_mut("x_axis") {
        table_file(x.get_mut("trajectory"));
    }
    if let Some(toml::Value::Array(cs)) = table.get_mut("controllers") {
        for c in cs.iter_mut().filter_map(toml::Value::as_table_mut) {
            if matches!(c.get("kind").and_then(toml::Value::as_str), Some("python" | "fmu")) {
                fix(c.get_mut("path"));
            }
        }
    }
}

/// The model at `model` with `edits` applied, as MJCF.
fn fitted_xml(model: &Path, edits: &[AttributeEdit]) -> Result<String, HarnessError> {
    let err = |err: LoadError| HarnessError::ModelLoad {
        path: model.to_path_buf(),
        err,
    };
    let mut spec = MjSpec::from_xml(model).map_err(|e| err(LoadError::Edit(e)))?;
    apply_all(&mut spec, edits).map_err(err)?;
    // MuJoCo writes a spec it has compiled.
    spec.compile().map_err(|e| err(LoadError::Compile(e)))?;
    let xml = {
        let _digits = XmlDigits::fifteen();
        spec.save_xml_string(1 << 20).map_err(|e| err(LoadError::Edit(e)))?
    };
    Ok(format!(
        "<!-- {} with the attributes a fit identified: {}. -->\n{xml}",
        model.display(),
        edits
            .iter()
            .map(|e| format!("{} = {}", e.key(), e.value))
            .collect::<Vec<_>>()
            .join(", ")
    ))
}
