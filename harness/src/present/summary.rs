//! `summary.json` (schema `gantry-suite/summary/1`, documented in docs/src/reference/summary-json.md): every run's
//! figures, estimates and settings, the findings, and the versions. Written last, so a
//! folder with a summary is complete.

use serde::Serialize;

use crate::error::HarnessError;
use crate::judge::baseline::{Change, Recorded};
use crate::judge::check::{self, Checked, Spec};
use crate::judge::paper::{Finding, PaperFigures, table_one};
use crate::measure::crossaxis::CrossAxis;
use crate::render::output::write_atomic;
use crate::run::isolate::sandbox::Sandbox;
use crate::run::runner::{FailedRun, RunOutcome};

/// The suite's version, MuJoCo's and mujoco-rs's, as every output records them.
pub fn versions() -> serde_json::Value {
    serde_json::json!({
        "suite_version": crate::SUITE_VERSION,
        "mujoco_version": crate::MUJOCO_VERSION,
        "mujoco_rs_version": crate::MUJOCO_RS_VERSION,
    })
}

/// The summary of one run.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// Who ran (the scenario's and the controller's names), under how many physics
    /// substeps per control period, and every figure by its metric's name
    /// ([`crate::measure::metrics::Metric::PER_RUN`]; `null` where the run has none): what
    /// names a run across result folders and what `check --baseline` and `diff` read back,
    /// with this same type.
    #[serde(flatten)]
    pub run: Recorded,
    /// The scenario file.
    pub scenario_file: String,
    /// Its registry kind.
    pub kind: String,
    /// How it ended: `ok` (a run that did not has a record of its own, with its message).
    pub status: crate::error::RunStatus,
    /// ‖e‖₂ over the last period from MuJoCo's true position (µm).
    pub rms_um: f64,
    /// ‖e‖∞ from the true position (µm).
    pub max_um: f64,
    /// ‖e‖₂ from the measured (quantized) position (µm).
    pub rms_measured_um: f64,
    /// ‖e‖∞ from the measured position (µm).
    pub max_measured_um: f64,
    /// The names of its estimates.
    pub theta_names: Vec<String>,
    /// Their values at the run's end.
    pub final_estimates: Vec<f64>,
    /// The model's truth of each (`null`: no truth).
    pub true_theta: Vec<Option<f64>>,
    /// The paper's Table I figures for this run, where it has them.
    pub paper: Option<PaperFigures>,
    /// The run's MCAP log (file name in the same folder), if written.
    pub mcap: Option<String>,
    /// Estimates whose truth lies outside the Ω the run used (empty when Assumption 2 holds).
    pub truth_outside_omega: Vec<String>,
    /// The axes driven, by name, with each one's truth read from the model (M, B, A, E and
    /// gravity's acceleration along it, m/s²; see [`crate::plant::model::AxisTruth`]).
    pub plant: serde_json::Value,
    /// Lemma 2 for a controller with a threshold H.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lemma2: Option<crate::measure::truth::Lemma2>,
    /// How often an actuator limit clipped Y's command, where the model has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub saturation: Option<serde_json::Value>,
    /// Cross-axis figures of a two-axis run (µm), with their first-order estimates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_axis: Option<CrossAxis>,
    /// A foreign controller's run (an FMU, a Python class): the limits it ran under, and
    /// whether all held (`contained`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sandbox: Option<Sandbox>,
    /// The scenario's settings as run (control, physics, sensor, dead-zone, effects, …).
    pub settings: serde_json::Value,
}

impl RunSummary {
    /// The summary of the finished run `o`.
    pub fn new(o: &RunOutcome) -> Self {
        let e = &o.experiment;
        let f = &e.file;
        let p = o.plan();
        let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
        let settings = serde_json::json!({
            "model": e.model_path.display().to_string(),
            "model_sha256": e.model_sha256,
            "ts": f.control.ts,
            "substeps": e.gantry.substeps,
            "timestep": e.gantry.timestep(),
            "duration": f.duration,
            "metric_period": f.metric_period,
            "sensor": f.sensor,
            "dead_zone": f.dead_zone,
            "trajectory": f.trajectory,
            "disturbance": f.disturbance,
            "payloads": f.payloads,
            "mechanisms": f.mechanisms,
            "x_axis": f.x_axis,
            "effects": f.effects,
            "controller": p.entry,
        });
        let g = &e.gantry;
        let axis = |names: &crate::plant::model::AxisNames,
                    t: &crate::plant::model::AxisTruth,
                    ix: &crate::plant::model::AxisIndex| {
            serde_json::json!({
                "joint": names.joint, "actuator": names.actuator,
                "mass": t.mass, "B": t.b, "A": t.a, "E": t.e, "gravity": t.gravity,
                "ctrl_limit": ix.ctrl_limit,
            })
        };
        let mut plant = serde_json::json!({
            "y": axis(&g.plant.y, &g.truth_y, &g.y),
            "x": match (&g.plant.x, &g.truth_x, &g.x) {
                (Some(n), Some(t), Some(ix)) => axis(n, t, ix),
                _ => serde_json::Value::Null,
            },
            "tool_site": g.tool_site.map(|_| g.plant.tool_site.clone()),
        });
        if !g.other_joints.is_empty() {
            // The joints nobody drives, and what the ones that couple did to Y's mass.
            plant["other_joints"] = serde_json::to_value(&g.other_joints).unwrap_or_default();
        }
        if let Some(r) = o.result.mass_range {
            plant["y"]["mass_range"] = serde_json::to_value(r).unwrap_or_default();
        }
        if !g.changes.is_empty() {
            // A payload picked up or put down: Y's plant from each change on.
            plant["changes"] = g
                .changes
                .iter()
                .map(|c| serde_json::json!({ "at": c.at, "y": axis(&g.plant.y, &c.truth_y, &g.y) }))
                .collect();
        }
        let saturation = g.y.ctrl_limit.map(|limit| {
            let s = o.result.saturation;
            serde_json::json!({ "ticks": s.ticks, "first_t": s.first_t, "limit": limit })
        });
        Self {
            plant,
            lemma2: p.lemma2.clone(),
            saturation,
            run: Recorded::of(o),
            scenario_file: e.path.display().to_string(),
            kind: p.kind.clone(),
            status: crate::error::RunStatus::Ok,
            rms_um: t.rms,
            max_um: t.max,
            rms_measured_um: m.rms,
            max_measured_um: m.max,
            theta_names: p.theta_names.clone(),
            final_estimates: o.final_estimates(),
            true_theta: p.truth.clone(),
            paper: table_one(&e.name, &p.name),
            truth_outside_omega: p.truth_outside_omega.clone(),
            cross_axis: o.cross.clone(),
            sandbox: o.sandbox.clone(),
            mcap: o
                .log
                .as_ref()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().to_string()),
            settings,
        }
    }
}

/// The record of a run that did not run to its end: who ran, its status, message, step and
/// time (and signal), its log; no figures.
fn failed_summary(f: &FailedRun) -> serde_json::Value {
    let e = &f.experiment;
    let p = f.plan();
    let mut record = serde_json::json!({
        "experiment": e.name,
        "scenario_file": e.path.display().to_string(),
        "controller": p.name,
        "kind": p.kind,
        "status": f.failure.status,
        "message": f.failure.message,
        "step": f.failure.step,
        "t": f.failure.t,
        "signal": f.failure.signal,
        "wall_s": f.wall_s,
        "mcap": f.log.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().to_string()),
        "settings": { "controller": p.entry },
    });
    if let Some(s) = &f.sandbox {
        record["sandbox"] = serde_json::to_value(s).unwrap_or_default();
    }
    record
}

/// A check's results as `check` writes them, each file atomically: the JUnit XML at `junit`
/// and summary.json at `summary`, with every run, the bars, and the comparison with the
/// baseline folder `baseline.0` (its `changes`) when there is one.
pub fn write_check(
    spec: &Spec,
    checked: &Checked,
    baseline: Option<(&std::path::Path, &[Change])>,
    junit: &std::path::Path,
    summary: &std::path::Path,
) -> Result<(), HarnessError> {
    let changes = baseline.map_or(&[][..], |(_, c)| c);
    write_atomic(junit, check::junit_xml(spec, &checked.bars, changes).as_bytes())?;
    let mut extra = serde_json::Map::new();
    extra.insert("bars".into(), serde_json::to_value(&checked.bars).unwrap_or_default());
    if let Some((path, changes)) = baseline {
        extra.insert(
            "baseline".into(),
            serde_json::json!({ "path": path.display().to_string(), "changes": changes }),
        );
    }
    write_atomic(
        summary,
        summary_json(summary, &checked.runs, &checked.failed, &[], extra)?.as_bytes(),
    )
}

/// The whole summary.json text: the versions, every run, the findings, and `extra` keys
/// (a check's bars and baseline comparison).
pub fn summary_json(
    path: &std::path::Path,
    outs: &[RunOutcome],
    failed: &[FailedRun],
    findings: &[Finding],
    extra: serde_json::Map<String, serde_json::Value>,
) -> Result<String, HarnessError> {
    let mut runs: Vec<serde_json::Value> = outs
        .iter()
        .map(|o| serde_json::to_value(RunSummary::new(o)).unwrap_or_default())
        .collect();
    runs.extend(failed.iter().map(failed_summary));
    let mut summary = serde_json::json!({ "schema": "gantry-suite/summary/1" });
    if let (Some(obj), serde_json::Value::Object(v)) = (summary.as_object_mut(), versions()) {
        obj.extend(v);
        obj.insert("runs".into(), serde_json::to_value(runs).unwrap_or_default());
        obj.insert("findings".into(), serde_json::to_value(findings).unwrap_or_default());
        obj.extend(extra);
    }
    crate::render::output::to_json(path, &summary)
}
