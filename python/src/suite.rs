//! The suite's own harness, driven from Python: scenarios and specs run by the Rust harness
//! (every feature: two axes, payloads, mechanisms, effects, noise, point-to-point moves,
//! logs, figures, summary.json), with the built-in controllers and with Python objects.
//!
//! A Python controller ([`crate::object`]) enters the registry under a kind name; its runs go
//! one after another on the calling thread, which holds the GIL (`RunOptions::in_place`).
//!
//! As on the command line: a missing file raises `FileNotFoundError`; the warnings the
//! command line prints (saturation, Ω, Lemma 2, learning, ...) arrive as Python warnings, a
//! category per kind (`gantry_ctrl.SaturationWarning`, ... all `GantryWarning`s); a Python
//! object's `name` attribute is its display name (what a spec's bars name); `check` writes
//! check.html and, against a `baseline` folder, baseline.txt.
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use harness::HarnessError;
use harness::judge::baseline::{Percent, Results, table};
use harness::judge::check::Spec;
use harness::present::check::{self as check_job, Outputs, baseline_title};
use harness::render::output;
use harness::run::runner::{self, Logging, RunOptions, RunOutcome};
use harness::setup::experiment::{Context, Experiment, Overrides};
use harness::setup::scenario::{ControllerEntry, ScenarioFile, from_toml};
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use rust_ctrl::registry::{BuildArgs, BuildError, Plan, Registry};

use crate::object::{FailureSlot, PyPlan};

/// The repository's model: what a scenario's `model = "default"` means here.
fn default_model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/gantry.xml")
}

/// The registry: the built-in kinds, and each Python object of `controllers` under its key.
fn registry(
    py: Python<'_>,
    controllers: &[(String, Py<PyAny>)],
    failure: &FailureSlot,
    stop: &Arc<AtomicBool>,
) -> PyResult<Registry> {
    let mut r = Registry::builtin();
    fmu_controller::register(&mut r);
    for (key, obj) in controllers {
        // The object's `name`, where it has one, is its display name.
        let display: String = obj
            .bind(py)
            .getattr("name")
            .and_then(|n| n.extract())
            .unwrap_or_else(|_| key.clone());
        let (obj, failure, stop) = (obj.clone_ref(py), failure.clone(), stop.clone());
        r.register_plan(key, &display, move |a: &BuildArgs| {
            if a.params.is_some_and(|p| !p.is_empty()) {
                return Err(BuildError::Other(format!(
                    "'{}' is a Python controller: configure the object in Python, not with `params`",
                    a.name
                )));
            }
            Python::with_gil(|py| {
                PyPlan::new(py, obj.clone_ref(py), a.name, failure.clone(), stop.clone())
                    .map(|p| Box::new(p) as Box<dyn Plan>)
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    // `kind = "python"` entries, unless an object took that key (`controller=obj` does).
    crate::kind::register(&mut r);
    Ok(r)
}

/// The Python controllers of a `controllers={"key": obj}` dict.
fn python_controllers(controllers: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Py<PyAny>)>> {
    let Some(d) = controllers else { return Ok(vec![]) };
    d.iter()
        .map(|(k, v)| Ok((k.extract::<String>()?, v.unbind())))
        .collect()
}

/// A harness error as a Python exception; the Python controller's own error, when it is what
/// stopped the run, as the cause.
fn raise(py: Python<'_>, e: HarnessError, failure: &FailureSlot) -> PyErr {
    let f = failure.lock().unwrap_or_else(|p| p.into_inner()).take();
    match (f, &e) {
        (Some(f), _) if f.err.is_instance_of::<PyKeyboardInterrupt>(py) => f.err,
        (Some(f), HarnessError::Diverged { step, t, .. }) => {
            let trace = f.err.traceback(py).and_then(|tb| tb.format().ok()).unwrap_or_default();
            let err = PyRuntimeError::new_err(format!(
                "the Python controller stopped the run at step {step} (t = {t:.6} s): {}\n{trace}",
                f.err.value(py)
            ));
            err.set_cause(py, Some(f.err));
            err
        }
        (Some(f), _) => {
            let err = PyRuntimeError::new_err(format!("{e} (the Python controller raised at t = {:.6} s)", f.t));
            err.set_cause(py, Some(f.err));
            err
        }
        (None, _) => PyRuntimeError::new_err(e.to_string()),
    }
}

fn f64_bytes<'py>(py: Python<'py>, v: impl Iterator<Item = f64>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = v.flat_map(|x| x.to_le_bytes()).collect();
    PyBytes::new(py, &bytes)
}

/// A finished run as a dict (the trace's columns as little-endian f64 bytes, which the
/// Python wrapper turns into numpy arrays).
fn outcome<'py>(py: Python<'py>, o: &RunOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let p = o.plan();
    let s = harness::present::summary::RunSummary::new(o);
    d.set_item("experiment", &s.run.experiment)?;
    d.set_item("controller", &s.run.controller)?;
    d.set_item("kind", &s.kind)?;
    d.set_item("rms_um", s.rms_um)?;
    d.set_item("max_um", s.max_um)?;
    d.set_item("rms_measured_um", s.rms_measured_um)?;
    d.set_item("max_measured_um", s.max_measured_um)?;
    d.set_item("substeps", s.run.substeps)?;
    d.set_item("theta_names", &p.theta_names)?;
    d.set_item("final_estimates", &s.final_estimates)?;
    d.set_item("true_theta", &s.true_theta)?;
    let metrics = PyDict::new(py);
    for (k, v) in &s.run.metrics {
        metrics.set_item(k, *v)?;
    }
    d.set_item("metrics", metrics)?;
    d.set_item("mcap", o.log.as_ref().map(|l| l.display().to_string()))?;
    // How often Y's actuator limit clipped the command, where the model has one (None else).
    match o.experiment.gantry.y.ctrl_limit {
        Some(limit) => {
            let sat = PyDict::new(py);
            sat.set_item("ticks", o.result.saturation.ticks)?;
            sat.set_item("first_t", o.result.saturation.first_t)?;
            sat.set_item("limit", limit.to_vec())?;
            d.set_item("saturation", sat)?;
        }
        None => d.set_item("saturation", py.None())?,
    }
    if let Some(c) = &o.cross {
        let json = serde_json::to_string(c).unwrap_or_default();
        d.set_item("cross_axis_json", json)?;
    }
    // Every tick, or for a run longer than harness::plant::TRACE_CAP ticks the decimated trace
    // the figures are drawn from (`decimated` says which; the metrics never use it).
    let tr = &o.result.trace;
    d.set_item("steps", o.result.steps)?;
    d.set_item("decimated", o.result.is_decimated())?;
    let cols = PyDict::new(py);
    cols.set_item("t", f64_bytes(py, tr.iter().map(|k| k.t)))?;
    cols.set_item("x_d", f64_bytes(py, tr.iter().map(|k| k.reference.x)))?;
    cols.set_item("v_d", f64_bytes(py, tr.iter().map(|k| k.reference.v)))?;
    cols.set_item("a_d", f64_bytes(py, tr.iter().map(|k| k.reference.a)))?;
    cols.set_item("x", f64_bytes(py, tr.iter().map(|k| k.x)))?;
    cols.set_item("x_measured", f64_bytes(py, tr.iter().map(|k| k.q)))?;
    cols.set_item("v_measured", f64_bytes(py, tr.iter().map(|k| k.qv)))?;
    cols.set_item("e", f64_bytes(py, tr.iter().map(|k| k.x - k.reference.x)))?;
    cols.set_item("v", f64_bytes(py, tr.iter().map(|k| k.v)))?;
    cols.set_item("w", f64_bytes(py, tr.iter().map(|k| k.w)))?;
    for (i, n) in p.theta_names.iter().enumerate() {
        cols.set_item(n, f64_bytes(py, tr.iter().map(|k| k.breakdown.theta[i])))?;
    }
    d.set_item("trace", cols)?;
    Ok(d)
}

/// `FileNotFoundError` for a file that is not there (its path in the message).
fn must_exist(path: &Path) -> PyResult<()> {
    if path.is_file() {
        Ok(())
    } else {
        Err(PyFileNotFoundError::new_err((
            2,
            format!("{}: no such file", path.display()),
            path.display().to_string(),
        )))
    }
}

/// The Python category of a warning kind: `gantry_ctrl.<Kind>Warning`.
fn category_name(kind: harness::setup::experiment::WarningKind) -> String {
    let s = kind.as_str();
    let mut c = s[..1].to_uppercase();
    c.push_str(&s[1..]);
    format!("{c}Warning")
}

/// Each warning as a Python warning of its kind's category.
fn warn_all(py: Python<'_>, warnings: &[harness::setup::experiment::Warning]) -> PyResult<()> {
    if warnings.is_empty() {
        return Ok(());
    }
    let module = py.import("gantry_ctrl")?;
    for w in warnings {
        let category = module.getattr(category_name(w.kind))?;
        let msg = std::ffi::CString::new(w.to_string().replace('\0', " ")).unwrap_or_default();
        PyErr::warn(py, &category, &msg, 2)?;
    }
    Ok(())
}

/// Loads a scenario for Python: the file, with its controllers replaced by `replace` (a
/// Python object, run under `name`) or kept.
fn experiment(
    py: Python<'_>,
    path: &Path,
    ctx: &Context,
    over: &Overrides,
    replace: Option<&str>,
) -> PyResult<Experiment> {
    let err = |e: HarnessError| PyValueError::new_err(e.to_string());
    must_exist(path)?;
    let text = output::read_text(path).map_err(err)?;
    let mut file: ScenarioFile = from_toml(&text, path).map_err(err)?;
    if let Some(name) = replace {
        file.controllers = vec![ControllerEntry {
            kind: "python".into(),
            name: Some(name.to_string()),
            params: None,
            omega: None,
            settings: Default::default(),
        }];
    }
    let _ = py;
    Experiment::from_file(file, text, path, ctx, over).map_err(err)
}

/// Runs a scenario through the harness; see the Python wrapper `gantry_ctrl.run_scenario`.
#[pyfunction]
#[pyo3(signature = (path, controller = None, controllers = None, name = None, out = None, mcap = false, substeps = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_scenario<'py>(
    py: Python<'py>,
    path: PathBuf,
    controller: Option<Bound<'py, PyAny>>,
    controllers: Option<Bound<'py, PyDict>>,
    name: Option<String>,
    out: Option<PathBuf>,
    mcap: bool,
    substeps: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let failure: FailureSlot = Arc::new(Mutex::new(None));
    let stop = Arc::new(AtomicBool::new(false));
    let mut pys = python_controllers(controllers.as_ref())?;
    // `controller` is the name of one of the scenario's controllers, or a Python object to
    // run in place of them.
    let (only, replace) = match &controller {
        None => (None, None),
        Some(c) if c.is_instance_of::<pyo3::types::PyString>() => (Some(c.extract::<String>()?), None),
        Some(c) => {
            let default = c
                .getattr("name")
                .and_then(|n| n.extract::<String>())
                .unwrap_or_else(|_| "python".into());
            let n = name.clone().unwrap_or(default);
            pys.push(("python".into(), c.clone().unbind()));
            (None, Some(n))
        }
    };
    let ctx = Context::new(registry(py, &pys, &failure, &stop)?, default_model());
    let over = Overrides {
        model: None,
        substeps: substeps.map(harness::plant::model::Substeps::Count),
        edits: vec![],
    };
    let mut e = experiment(py, &path, &ctx, &over, replace.as_deref())?;
    if let Some(n) = &only {
        if e.controller(n).is_none() {
            let names: Vec<&str> = e.controllers.iter().map(|c| c.name.as_str()).collect();
            return Err(PyValueError::new_err(format!(
                "{}: no controller named '{n}' (it has {names:?})",
                path.display()
            )));
        }
        e.controllers.retain(|c| &c.name == n);
    }
    let e = Arc::new(e);
    let logging = match &out {
        Some(dir) => {
            output::prepare_out_dir(dir).map_err(|e| PyValueError::new_err(e.to_string()))?;
            mcap.then(|| Logging {
                dir: dir.clone(),
                options: Default::default(),
            })
        }
        None => None,
    };
    let opts = RunOptions {
        logging: logging.as_ref(),
        pool: None,
        in_place: true,
        stop: &stop,
        ..RunOptions::default()
    };
    warn_all(py, &e.warnings())?;
    let outs = runner::run(std::slice::from_ref(&e), &opts).map_err(|err| raise(py, err, &failure))?;
    for o in &outs {
        warn_all(py, &o.warnings())?;
    }
    if let Some(dir) = &out {
        let text: String = outs
            .iter()
            .map(|o| {
                format!(
                    "{}: ‖e‖₂ = {:.3} µm, ‖e‖∞ = {:.3} µm\n",
                    o.controller(),
                    o.result.truth.rms * 1e6,
                    o.result.truth.max * 1e6
                )
            })
            .collect();
        harness::present::report::write_outputs(dir, &format!("gantry-suite: {}", e.name), &outs, false, &text, &[])
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    let list = PyList::empty(py);
    for o in &outs {
        list.append(outcome(py, o)?)?;
    }
    Ok(list)
}

/// Runs a validation spec; see the Python wrapper `gantry_ctrl.check`.
#[pyfunction]
#[pyo3(name = "check", signature = (spec, controllers = None, out = None, baseline = None, tolerance = 0.05))]
pub fn check_spec<'py>(
    py: Python<'py>,
    spec: PathBuf,
    controllers: Option<Bound<'py, PyDict>>,
    out: Option<PathBuf>,
    baseline: Option<PathBuf>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    must_exist(&spec)?;
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "tolerance = {tolerance}: must be a fraction >= 0 (0.05 for 5 %)"
        )));
    }
    let failure: FailureSlot = Arc::new(Mutex::new(None));
    let stop = Arc::new(AtomicBool::new(false));
    let pys = python_controllers(controllers.as_ref())?;
    let ctx = Context::new(registry(py, &pys, &failure, &stop)?, default_model());
    // Loaded with the GIL released: scenarios may be built on other threads, and a Python
    // kind's take the GIL.
    let s = py
        .allow_threads(|| Spec::load(&spec, &ctx))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let opts = RunOptions {
        logging: None,
        pool: None,
        in_place: true,
        stop: &stop,
        ..RunOptions::default()
    };
    // The baseline is read before anything runs, as the command line does.
    let base = match &baseline {
        Some(b) if !b.exists() => {
            return Err(PyFileNotFoundError::new_err((
                2,
                format!("{}: no such results folder", b.display()),
                b.display().to_string(),
            )));
        }
        Some(b) => Some(Results::load(b).map_err(|e| PyValueError::new_err(e.to_string()))?),
        None => None,
    };
    let outputs = out.as_deref().map(Outputs::into_dir);
    if let Some(o) = &outputs {
        output::prepare_out_dir(&o.dir).map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    let ran = check_job::run(&s, &opts, base.as_ref(), Percent(tolerance), outputs.as_ref())
        .map_err(|err| raise(py, err, &failure))?;
    for o in &ran.checked.runs {
        warn_all(py, &o.warnings())?;
    }
    let pass = ran.pass();
    let (checked, changes, mut text) = (&ran.checked, &ran.changes, ran.text.clone());
    if let Some(b) = &base {
        text.push_str(&table(&format!("\n{}", baseline_title(b)), changes, false));
    }
    let d = PyDict::new(py);
    d.set_item("pass", pass)?;
    d.set_item("text", text)?;
    let list = PyList::empty(py);
    for c in changes {
        let x = PyDict::new(py);
        let json = serde_json::to_value(c).unwrap_or_default();
        x.set_item("json", json.to_string())?;
        x.set_item("pass", c.pass())?;
        list.append(x)?;
    }
    d.set_item("changes", list)?;
    let bars = PyList::empty(py);
    for b in &checked.bars {
        let x = PyDict::new(py);
        x.set_item("name", &b.name)?;
        x.set_item("scenario", &b.scenario)?;
        x.set_item("controller", &b.controller)?;
        x.set_item("substeps", b.substeps)?;
        x.set_item("measured", b.measured)?;
        x.set_item("min", b.min)?;
        x.set_item("max", b.max)?;
        x.set_item("pass", b.pass)?;
        bars.append(x)?;
    }
    d.set_item("bars", bars)?;
    let runs = PyList::empty(py);
    for o in &checked.runs {
        runs.append(outcome(py, o)?)?;
    }
    d.set_item("runs", runs)?;
    Ok(d)
}

/// What the official-mujoco helpers need of a scenario file, from the harness's own reading
/// of it (defaults filled, every key checked).
#[pyfunction]
pub fn scenario_info<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let ctx = Context::new(Registry::builtin(), default_model());
    let e = Experiment::load(&path, &ctx, &Overrides::default()).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let f = &e.file;
    let d = PyDict::new(py);
    d.set_item("path", e.path.display().to_string())?;
    d.set_item("name", &e.name)?;
    d.set_item("duration", f.duration)?;
    d.set_item("metric_period", f.metric_period)?;
    d.set_item("ts", f.control.ts)?;
    d.set_item("substeps", e.gantry.substeps)?;
    d.set_item("resolution", f.sensor.resolution)?;
    d.set_item("model_path", e.model_path.display().to_string())?;
    d.set_item(
        "dead_zone",
        (f.dead_zone.m_r, f.dead_zone.b_r, f.dead_zone.m_l, f.dead_zone.b_l),
    )?;
    d.set_item("trajectory", crate::Trajectory(f.trajectory.clone()))?;
    // What the official-mujoco path cannot run: it has the ideal plant of the file only.
    let mut native: Vec<&str> = vec![];
    if f.sensor.noise_std != 0.0 {
        native.push("sensor.noise_std");
    }
    if !f.disturbance.is_zero() {
        native.push("disturbance");
    }
    if !f.payloads.is_empty() {
        native.push("payloads");
    }
    if !f.mechanisms.is_ideal() {
        native.push("mechanisms");
    }
    if !f.effects.is_none() {
        native.push("effects");
    }
    if f.x_axis.is_some() {
        native.push("x_axis");
    }
    d.set_item("harness_only", native)?;
    let cs = PyList::empty(py);
    for c in &e.controllers {
        let x = PyDict::new(py);
        x.set_item("name", &c.name)?;
        x.set_item("kind", &c.kind)?;
        let params = c.entry.params.clone().unwrap_or_default();
        x.set_item(
            "params_json",
            serde_json::to_string(&params).map_err(|e| PyValueError::new_err(e.to_string()))?,
        )?;
        cs.append(x)?;
    }
    d.set_item("controllers", cs)?;
    Ok(d)
}

/// Runs a parameter sweep; see the Python wrapper `gantry_ctrl.sweep`.
#[pyfunction]
#[pyo3(name = "sweep", signature = (file, controllers = None, out = None))]
pub fn sweep_file<'py>(
    py: Python<'py>,
    file: PathBuf,
    controllers: Option<Bound<'py, PyDict>>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    must_exist(&file)?;
    let failure: FailureSlot = Arc::new(Mutex::new(None));
    let stop = Arc::new(AtomicBool::new(false));
    let pys = python_controllers(controllers.as_ref())?;
    let ctx = Context::new(registry(py, &pys, &failure, &stop)?, default_model());
    let w = |e: HarnessError| PyValueError::new_err(e.to_string());
    if let Some(dir) = &out {
        // As the command line: an unwritable folder stops it before anything is read.
        output::prepare_out_dir(dir).map_err(w)?;
    }
    // The rows are built on rayon's threads, and a Python kind's rows take the GIL.
    let plan = py
        .allow_threads(|| harness::studies::sweep::Plan::load(&file, &ctx))
        .map_err(w)?;
    let opts = RunOptions {
        logging: None,
        pool: None,
        in_place: true,
        stop: &stop,
        ..RunOptions::default()
    };
    let table = plan.run(None, &opts, &|_| {}).map_err(|err| raise(py, err, &failure))?;
    if let Some(k) = failure.lock().unwrap_or_else(|p| p.into_inner()).take()
        && k.err.is_instance_of::<PyKeyboardInterrupt>(py)
    {
        return Err(k.err);
    }
    let d = PyDict::new(py);
    let files = PyList::empty(py);
    if let Some(dir) = &out {
        for f in table.write(dir).map_err(w)? {
            files.append(f.display().to_string())?;
        }
    }
    let json = serde_json::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
    d.set_item("json", json)?;
    d.set_item("text", table.summary())?;
    d.set_item("files", files)?;
    Ok(d)
}
