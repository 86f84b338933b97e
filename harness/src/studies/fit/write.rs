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
    rollouts: usize,
    converged: bool,
    rms_with_fitted_starts_um: f64,
    wall_s: f64,
    threads: usize,
    warnings: &'a [String],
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
        converged: o.converged,
        rms_with_fitted_starts_um: o.rms_shooting_um,
        wall_s: o.wall_s,
        threads,
        warnings: &o.warnings,
        trace: &o.trace,
    };
    let p = out.join("fit.json");
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| HarnessError::in_file(&p, "(top level)", Problem::Parse(e.to_string())))?;
    write_atomic(&p, text.as_bytes())?;
    files.push(p);
    Ok(files)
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
    let xml = spec.save_xml_string(1 << 20).map_err(|e| err(LoadError::Edit(e)))?;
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
