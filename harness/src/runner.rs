//! Runs scenarios: every (scenario, controller) pair is one independent closed-loop run with
//! its own `MjData`, spread over the cores with rayon. Each run is deterministic by itself,
//! so the results do not depend on how many threads ran them; they come back in the order
//! of the scenario files and their `[[controllers]]` entries.
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::HarnessError;
use crate::mcaplog::{LogHeader, LogOptions, McapSink};
use crate::model::{Gantry, Substeps};
use crate::scenario::{Kind, Scenario};
use crate::sim::{AxisLoop, RunResult};

/// One finished run.
#[derive(Debug)]
pub struct RunOutcome {
    pub scenario: String,
    pub scenario_path: PathBuf,
    pub controller: String,
    pub kind: Kind,
    pub theta_names: Vec<String>,
    /// Ground truth of the estimates (see [`Scenario::truth_for`]).
    pub truth: Vec<Option<f64>>,
    pub result: RunResult,
    pub substeps: usize,
    pub timestep: f64,
    pub model_path: PathBuf,
    pub model_sha256: String,
    pub wall_s: f64,
    /// The run's MCAP log, if it wrote one.
    pub log: Option<PathBuf>,
    /// The controller's parameter set Ω, `(min, max)`, if it has one.
    pub bounds: Option<(Vec<f64>, Vec<f64>)>,
    /// The estimates whose true value lies outside Ω (Assumption 2 violated), by name.
    pub truth_outside_omega: Vec<String>,
    /// Cross-axis figures of a two-axis run (see [`crate::crossaxis`]).
    pub cross: Option<crate::crossaxis::CrossAxis>,
}

/// Names of the estimates whose truth lies outside `(min, max)`.
pub fn outside(names: &[String], truth: &[Option<f64>], bounds: &Option<(Vec<f64>, Vec<f64>)>) -> Vec<String> {
    let Some((lo, hi)) = bounds else { return vec![] };
    names
        .iter()
        .zip(truth)
        .enumerate()
        .filter_map(|(i, (n, t))| {
            t.filter(|t| i < lo.len() && (*t < lo[i] || *t > hi[i]))
                .map(|t| format!("{n} = {t:.4} not in [{}, {}]", lo[i], hi[i]))
        })
        .collect()
}

impl RunOutcome {
    /// Final estimates (as many as the controller has).
    pub fn final_estimates(&self) -> Vec<f64> {
        let b = self.result.last();
        b.theta[..b.n_theta as usize].to_vec()
    }
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &std::path::Path) -> Result<String, HarnessError> {
    let bytes = std::fs::read(path).map_err(|err| HarnessError::Io {
        path: path.to_path_buf(),
        err,
    })?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// Where and how runs write their MCAP logs: `<dir>/<scenario>_<controller>.mcap`.
#[derive(Clone, Debug)]
pub struct Logging {
    pub dir: PathBuf,
    pub options: LogOptions,
}

/// Runs every controller of every scenario. `substeps` overrides the scenarios' own.
/// `progress` receives one line per finished run.
pub fn run_all(
    scenarios: &[Scenario],
    substeps: Option<Substeps>,
    progress: &(dyn Fn(&RunOutcome) + Sync),
) -> Result<Vec<RunOutcome>, HarnessError> {
    run_all_logged(scenarios, substeps, None, progress)
}

/// As [`run_all`], writing one MCAP log per run when `logging` is given. A run that fails
/// (diverges, is interrupted) still finishes its log, marked with how it ended.
pub fn run_all_logged(
    scenarios: &[Scenario],
    substeps: Option<Substeps>,
    logging: Option<&Logging>,
    progress: &(dyn Fn(&RunOutcome) + Sync),
) -> Result<Vec<RunOutcome>, HarnessError> {
    run_all_with(
        scenarios,
        substeps,
        logging,
        &|s: &Scenario, i: usize| s.controller(i),
        progress,
    )
}

/// Builds the controller of entry `i` of a scenario.
pub type Factory<'a> = dyn Fn(&Scenario, usize) -> Result<Box<dyn rust_ctrl::Controller>, HarnessError> + Sync + 'a;

/// As [`run_all_logged`], with the controllers built by `factory` (tests use it to swap in
/// deliberately broken controllers).
pub fn run_all_with(
    scenarios: &[Scenario],
    substeps: Option<Substeps>,
    logging: Option<&Logging>,
    factory: &Factory<'_>,
    progress: &(dyn Fn(&RunOutcome) + Sync),
) -> Result<Vec<RunOutcome>, HarnessError> {
    // Build everything that can fail on input first, so a bad scenario stops before any run.
    let mut models = Vec::with_capacity(scenarios.len());
    for s in scenarios {
        let g = s.gantry(substeps)?;
        s.validate_loop(&g)?;
        for i in 0..s.file.controllers.len() {
            factory(s, i)?;
        }
        s.x_controller()?;
        let sha = sha256_file(&s.model_path)?;
        models.push((g, sha));
    }
    let jobs: Vec<(usize, usize)> = scenarios
        .iter()
        .enumerate()
        .flat_map(|(si, s)| (0..s.file.controllers.len()).map(move |ci| (si, ci)))
        .collect();
    jobs.par_iter()
        .map(|&(si, ci)| {
            let s = &scenarios[si];
            let (g, sha): &(Gantry, String) = &models[si];
            let start = Instant::now();
            let mut ctrl = factory(s, ci)?;
            let bounds = ctrl.bounds().map(|(a, b)| (a.to_vec(), b.to_vec()));
            let spec = s.loop_spec();
            let kind = s.file.controllers[ci].kind;
            let truth = s.truth_for(kind, &g.truth_y);
            let theta_names: Vec<String> = ctrl.theta_names().iter().map(|n| n.to_string()).collect();
            let truth_outside_omega = outside(&theta_names, &truth, &bounds);
            if !truth_outside_omega.is_empty() {
                eprintln!(
                    "warning: [{}] {}: the true θ lies outside the Ω it runs with (Assumption 2): {}; widen theta_min/theta_max to contain it",
                    s.file.name,
                    ctrl.name(),
                    truth_outside_omega.join(", ")
                );
            }
            let mut ctrl_x = s.x_controller()?;
            let x_names: Vec<&str> = ctrl_x.as_ref().map(|c| c.theta_names().to_vec()).unwrap_or_default();
            let cx = ctrl_x.as_mut().map(|c| c.as_mut() as &mut dyn rust_ctrl::Controller);
            let (result, log) = match logging {
                None => (AxisLoop::new(g).run_axes(&spec, ctrl.as_mut(), cx, &mut crate::sim::NoSink)?, None),
                Some(l) => {
                    let path = l.dir.join(format!("{}_{}.mcap", s.file.name, ctrl.name()));
                    let header = LogHeader {
                        scenario_name: s.file.name.clone(),
                        scenario_path: s.path.display().to_string(),
                        scenario_text: s.text.clone(),
                        model_path: s.model_path.display().to_string(),
                        model_sha256: sha.clone(),
                        controller: ctrl.name().to_string(),
                        kind: format!("{kind:?}").to_lowercase(),
                        theta_names: ctrl.theta_names().iter().map(|n| n.to_string()).collect(),
                        true_theta: truth.clone(),
                        ts: spec.ts,
                        duration: spec.duration,
                        metric_period: spec.metric_period,
                        substeps: g.substeps,
                        timestep: g.timestep(),
                        steps: spec.steps(),
                        decimate: l.options.decimate,
                        two_axis: spec.x_axis.is_some(),
                    };
                    let mut sink = McapSink::create(&path, &header, l.options)?;
                    let r = AxisLoop::new(g).run_axes(&spec, ctrl.as_mut(), cx, &mut sink);
                    let (status, msg) = match &r {
                        Ok(_) => ("complete", String::new()),
                        Err(e @ HarnessError::Interrupted { .. }) => ("interrupted", e.to_string()),
                        Err(e) => ("error", e.to_string()),
                    };
                    sink.finish(status, &msg)?;
                    (r?, Some(path))
                }
            };
            let cross = crate::crossaxis::measure(g, &s.file.mechanisms, &spec, &result, &x_names);
            let out = RunOutcome {
                scenario: s.file.name.clone(),
                scenario_path: s.path.clone(),
                controller: ctrl.name().to_string(),
                kind,
                theta_names: ctrl.theta_names().iter().map(|n| n.to_string()).collect(),
                truth,
                result,
                substeps: g.substeps,
                timestep: g.timestep(),
                model_path: s.model_path.clone(),
                model_sha256: sha.clone(),
                wall_s: start.elapsed().as_secs_f64(),
                log,
                bounds,
                truth_outside_omega,
                cross,
            };
            progress(&out);
            Ok(out)
        })
        .collect()
}

/// The summary of one run, as written to summary.json (schema in the README).
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub experiment: String,
    pub scenario_file: String,
    pub controller: String,
    pub kind: Kind,
    /// ‖e‖₂ and ‖e‖∞ over the last period from MuJoCo's true position (µm).
    pub rms_um: f64,
    pub max_um: f64,
    /// The same from the measured (quantized) position (µm).
    pub rms_measured_um: f64,
    pub max_measured_um: f64,
    pub theta_names: Vec<String>,
    pub final_estimates: Vec<f64>,
    pub true_theta: Vec<Option<f64>>,
    /// The paper's Table I figures for this run, where it has them.
    pub paper: Option<PaperFigures>,
    /// The run's MCAP log (file name in the same folder), if written.
    pub mcap: Option<String>,
    /// Estimates whose truth lies outside the Ω the run used (empty when Assumption 2 holds).
    pub truth_outside_omega: Vec<String>,
    /// Cross-axis figures of a two-axis run (µm), with their first-order estimates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_axis: Option<crate::crossaxis::CrossAxis>,
    pub settings: serde_json::Value,
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct PaperFigures {
    pub rms_um: f64,
    pub max_um: f64,
}

/// Table I of the paper: (experiment, controller) → figures.
pub fn paper_table(experiment: &str, controller: &str) -> Option<PaperFigures> {
    let f = |rms_um, max_um| Some(PaperFigures { rms_um, max_um });
    match (experiment, controller) {
        ("exp1", "C1") => f(23.41, 84.04),
        ("exp1", "C2") => f(8.25, 29.55),
        ("exp1", "C3") => f(2.70, 9.95),
        ("exp1", "C4") => f(2.64, 9.96),
        ("exp2", "C5") => f(31.19, 65.16),
        ("exp2", "C3") => f(2.77, 10.00),
        _ => None,
    }
}

/// The paper's final C3 estimates of Fig. 5.
pub const PAPER_FIG5: [f64; 6] = [0.82, 0.225, 1.42, 1.66, 1.5, -1.49];

impl RunSummary {
    pub fn new(o: &RunOutcome, scenario: &Scenario) -> Self {
        let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
        let entry = scenario
            .file
            .controllers
            .iter()
            .enumerate()
            .find(|(i, _)| scenario.controller_name(*i) == o.controller)
            .map(|(_, e)| e.clone());
        let settings = serde_json::json!({
            "model": o.model_path.display().to_string(),
            "model_sha256": o.model_sha256,
            "ts": scenario.file.control.ts,
            "substeps": o.substeps,
            "timestep": o.timestep,
            "duration": scenario.file.duration,
            "metric_period": scenario.file.metric_period,
            "sensor": scenario.file.sensor,
            "dead_zone": scenario.file.dead_zone,
            "trajectory": scenario.file.trajectory,
            "disturbance": scenario.file.disturbance,
            "payloads": scenario.file.payloads,
            "mechanisms": scenario.file.mechanisms,
            "x_axis": scenario.file.x_axis,
            "effects": scenario.file.effects,
            "controller": entry,
        });
        Self {
            experiment: o.scenario.clone(),
            scenario_file: o.scenario_path.display().to_string(),
            controller: o.controller.clone(),
            kind: o.kind,
            rms_um: t.rms,
            max_um: t.max,
            rms_measured_um: m.rms,
            max_measured_um: m.max,
            theta_names: o.theta_names.clone(),
            final_estimates: o.final_estimates(),
            true_theta: o.truth.clone(),
            paper: paper_table(&o.scenario, &o.controller),
            truth_outside_omega: o.truth_outside_omega.clone(),
            cross_axis: o.cross.clone(),
            mcap: o
                .log
                .as_ref()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().to_string()),
            settings,
        }
    }
}
