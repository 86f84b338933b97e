//! `diff A B`: what changed between two result folders, or between two MCAP logs of a run.
//!
//! Two folders: every run (matched by scenario, controller and substeps) with every metric
//! of its summary.json, before and after ([`crate::judge::baseline::compare`] with no tolerance:
//! any change beyond 1e-9 shows). Two logs: the metrics recomputed from each log alone, and
//! where the tracking-error traces part: the first tick at which |e_B − e_A| exceeds a
//! threshold, with a figure of both traces and their difference.
use std::path::Path;

use crate::error::HarnessError;
use crate::judge::baseline::{Percent, Recorded, Results, Tolerances};
use crate::measure::metrics::{Metric, Norms, worst_estimate_error};
use crate::render::plots::{self, PALETTE, Panel, Series};
use crate::run::mcaplog::LogContents;

/// A log's figures, as its run's summary would record them (the paper's indexes, the
/// estimate error, a two-axis log's tool-point figures).
/// Pairs the runs of `a` and `b` that match by scenario and controller but not by substeps,
/// where each folder has that scenario's controller once (a compare folder against one run
/// with `--substeps 2`): both records' substeps are cleared, so that they match as one run,
/// and each pair is returned as (scenario, controller, A's substeps, B's).
pub fn pair_by_name(a: &mut Results, b: &mut Results) -> Vec<(String, String, usize, usize)> {
    let mut paired = vec![];
    let once =
        |r: &Results, e: &str, c: &str| r.runs.iter().filter(|x| x.experiment == e && x.controller == c).count() == 1;
    let names: Vec<(String, String, Option<usize>)> = a
        .runs
        .iter()
        .map(|r| (r.experiment.clone(), r.controller.clone(), r.substeps))
        .collect();
    for (e, c, sa) in names {
        if b.find(&e, &c, sa.unwrap_or(0)).is_some() || !once(a, &e, &c) || !once(b, &e, &c) {
            continue;
        }
        let Some(rb) = b.runs.iter_mut().find(|x| x.experiment == e && x.controller == c) else {
            continue;
        };
        let sb = rb.substeps.take();
        if let Some(ra) = a.runs.iter_mut().find(|x| x.experiment == e && x.controller == c) {
            ra.substeps = None;
        }
        paired.push((e, c, sa.unwrap_or(0), sb.unwrap_or(0)));
    }
    paired
}

/// A log's run as a record: its metrics recomputed from the ticks, its own substeps.
pub fn recorded(log: &LogContents) -> Recorded {
    let h = &log.header;
    let (t, m) = log.metrics();
    let (t, m) = (t.scaled(1e6), m.scaled(1e6));
    let last = log.ticks.last().map(|(_, t)| t.breakdown).unwrap_or_default();
    let tool = log.tool_norms();
    let mut metrics = std::collections::BTreeMap::new();
    let mut put = |m: Metric, v: Option<f64>| {
        metrics.insert(m.to_string(), v);
    };
    put(Metric::RmsUm, Some(t.rms));
    put(Metric::MaxUm, Some(t.max));
    put(Metric::RmsMeasuredUm, Some(m.rms));
    put(Metric::MaxMeasuredUm, Some(m.max));
    put(
        Metric::EstimateErrorMaxPct,
        worst_estimate_error(last.theta(), &h.true_theta),
    );
    if let Some(c) = tool {
        put(Metric::ToolXRmsUm, Some(c.tool_x.rms));
        put(Metric::ToolYRmsUm, Some(c.tool_y.rms));
        put(Metric::InducedXRmsUm, Some(c.induced_x.rms));
        put(Metric::InducedYRmsUm, Some(c.induced_y.rms));
        put(Metric::ContourRmsUm, Some(c.contour.rms));
    }
    Recorded {
        experiment: h.scenario_name.clone(),
        controller: h.controller.clone(),
        substeps: Some(h.substeps),
        metrics,
    }
}

/// The tolerances of a plain comparison: none (changes beyond 1e-9 show).
pub fn exact() -> Tolerances {
    Tolerances {
        default: Percent(0.0),
        per_metric: Default::default(),
        per_scenario: Default::default(),
    }
}

/// Where two runs' tracking errors part.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceDiff {
    /// Ticks present in both logs (by tick number).
    pub compared: usize,
    /// The first tick where |e_B − e_A| exceeds the threshold: (tick, t in s, difference in m).
    pub first: Option<(usize, f64, f64)>,
    /// The largest |e_B − e_A| (m) and the RMS of the difference.
    pub largest: Norms,
}

/// The error traces `e = x − x_d` (true position) of `a` and `b`, tick by tick.
pub fn traces(a: &LogContents, b: &LogContents, threshold: f64) -> TraceDiff {
    let bm: std::collections::BTreeMap<usize, f64> = b.ticks.iter().map(|(k, t)| (*k, t.x - t.reference.x)).collect();
    let mut first = None;
    let mut deltas = Vec::with_capacity(a.ticks.len());
    for (k, t) in &a.ticks {
        let Some(eb) = bm.get(k) else { continue };
        let d = eb - (t.x - t.reference.x);
        if first.is_none() && d.abs() > threshold {
            first = Some((*k, t.t, d));
        }
        deltas.push(d);
    }
    TraceDiff {
        compared: deltas.len(),
        first,
        largest: Norms::of(deltas),
    }
}

/// `diff_errors.{png,svg}` in `dir`: both error traces, and their difference (µm).
pub fn figure(dir: &Path, a: &LogContents, b: &LogContents, labels: [&str; 2]) -> Result<[String; 2], HarnessError> {
    let e = |l: &LogContents| -> Vec<(f64, f64)> {
        l.ticks
            .iter()
            .map(|(_, t)| (t.t, (t.x - t.reference.x) * 1e6))
            .collect()
    };
    let bm: std::collections::BTreeMap<usize, f64> = b.ticks.iter().map(|(k, t)| (*k, t.x - t.reference.x)).collect();
    let delta: Vec<(f64, f64)> = a
        .ticks
        .iter()
        .filter_map(|(k, t)| bm.get(k).map(|eb| (t.t, (eb - (t.x - t.reference.x)) * 1e6)))
        .collect();
    let panels = [
        Panel {
            title: "tracking error x − x_d".into(),
            y_label: "e (µm)".into(),
            series: vec![
                Series::line(labels[0], e(a), PALETTE[0]),
                Series::line(labels[1], e(b), PALETTE[1]),
            ],
            x_label: None,
            log_y: false,
        },
        Panel {
            title: format!("difference ({} − {})", labels[1], labels[0]),
            y_label: "Δe (µm)".into(),
            series: vec![Series::line("Δe", delta, PALETTE[3])],
            x_label: None,
            log_y: false,
        },
    ];
    plots::figure(dir, "diff_errors", "diff: tracking errors", &panels)
}
