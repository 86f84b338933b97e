//! A spec's bars measured on its runs ([`evaluate`] → [`Checked`]), and the verdict as text
//! and as JUnit XML for CI systems.
use std::fmt::Write as _;

use serde::Serialize;

use std::sync::Arc;

use super::{Bar, Spec, bar_text};
use crate::error::HarnessError;
use crate::judge::baseline::Change;
use crate::render::html::escape;
use crate::run::runner::{self, FailedRun, RunOptions, RunOutcome};
use crate::setup::experiment::Experiment;

/// One bar, measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BarResult {
    /// The bar's name.
    pub name: String,
    /// Its scenario.
    pub scenario: String,
    /// Its controller.
    pub controller: String,
    /// The substep count of the runs measured (`None`: the scenario's own).
    pub substeps: Option<usize>,
    /// The figure on those runs (NaN: not measured).
    pub measured: f64,
    /// The bar's lower bound.
    pub min: Option<f64>,
    /// The bar's upper bound.
    pub max: Option<f64>,
    /// Whether the figure meets the bar.
    pub pass: bool,
}

impl BarResult {
    /// `bar` measured on `outs`, the runs of its scenario under `substeps`.
    pub fn of(bar: &Bar, outs: &[RunOutcome], substeps: Option<usize>) -> Self {
        let measured = bar.measure(outs);
        Self {
            name: bar.name.clone(),
            scenario: bar.scenario.clone(),
            controller: bar.controller.clone(),
            substeps,
            measured,
            min: bar.min,
            max: bar.max,
            pass: bar.passes(measured),
        }
    }

    /// The bar's name, with its substep count where it has one.
    pub fn label(&self) -> String {
        match self.substeps {
            Some(n) => format!("{} [substeps={n}]", self.name),
            None => self.name.clone(),
        }
    }

    /// The bar as text (`≥ 1.8`).
    pub fn bar_text(&self) -> String {
        bar_text(self.min, self.max)
    }

    /// How far the measured figure lies inside its bar, at the nearer bound: positive inside,
    /// negative outside (NaN for a figure not measured); and the same as a fraction of that
    /// bound's magnitude (`None` where the bound is 0). What "headroom" means in the report:
    /// a bar that passes with 60 % to spare is a weaker test than one with 5 %.
    pub fn headroom(&self) -> (f64, Option<f64>) {
        let x = self.measured;
        let sides = [self.min.map(|m| (x - m, m)), self.max.map(|m| (m - x, m))];
        let nearer = sides.into_iter().flatten().min_by(|a, b| a.0.total_cmp(&b.0));
        match nearer {
            Some((d, bound)) if x.is_finite() => (d, (bound != 0.0).then(|| d / bound.abs())),
            _ => (f64::NAN, None),
        }
    }
}

/// A spec's runs and its bars measured on them.
#[derive(Debug)]
pub struct Checked {
    /// Every run of the spec's experiments that ran to its end.
    pub runs: Vec<RunOutcome>,
    /// The runs that did not (their controllers' bars fail).
    pub failed: Vec<FailedRun>,
    /// Every bar, measured.
    pub bars: Vec<BarResult>,
}

impl Checked {
    /// Whether every bar passes and every run ran to its end.
    pub fn pass(&self) -> bool {
        self.bars.iter().all(|b| b.pass) && self.failed.is_empty()
    }
}

/// Runs every experiment of the spec (all at once, over the pool of `opts`) and measures
/// every bar: per `[[scenarios]]` entry and substep count, its bars in file order.
pub fn evaluate(spec: &Spec, opts: &RunOptions) -> Result<Checked, HarnessError> {
    let experiments: Vec<Arc<Experiment>> = spec.runs.iter().map(|r| r.experiment.clone()).collect();
    let runner::Runs { done: outs, failed } = runner::run_all(&experiments, opts)?;
    // The runner returns the runs in the order of the experiments and their controllers
    // (a failed run left out: its controller's bars measure NaN and fail).
    let mut results = vec![];
    let mut first = 0;
    for run in &spec.runs {
        let n = outs[first..]
            .iter()
            .take_while(|o| Arc::ptr_eq(&o.experiment, &run.experiment))
            .count();
        let mine = &outs[first..first + n];
        first += mine.len();
        for bar in spec.file.bars.iter().filter(|b| b.scenario == run.experiment.name) {
            results.push(BarResult::of(bar, mine, run.substeps));
        }
    }
    Ok(Checked {
        runs: outs,
        failed,
        bars: results,
    })
}

/// The plain summary: one line per bar, failures named with their measured value.
pub fn summary_text(spec: &Spec, results: &[BarResult]) -> String {
    let mut s = String::new();
    let failed = results.iter().filter(|r| !r.pass).count();
    let _ = writeln!(
        s,
        "spec {} ({}): {} bars",
        spec.file.name,
        spec.path.display(),
        results.len()
    );
    for r in results {
        let _ = writeln!(
            s,
            "  {} {:<62} measured {:>10.4}  (bar {})",
            if r.pass { "PASS" } else { "FAIL" },
            r.label(),
            r.measured,
            r.bar_text()
        );
    }
    if failed == 0 {
        let _ = writeln!(s, "all {} bars pass", results.len());
    } else {
        let _ = writeln!(s, "{failed} of {} bars FAIL:", results.len());
        for r in results.iter().filter(|r| !r.pass) {
            let _ = writeln!(s, "  {}: measured {:.4}, bar {}", r.label(), r.measured, r.bar_text());
        }
    }
    s
}

/// A JUnit XML report (one testcase per bar, and one per metric compared with a
/// baseline), for CI systems.
pub fn junit_xml(spec: &Spec, results: &[BarResult], baseline: &[Change]) -> String {
    let failures = results.iter().filter(|r| !r.pass).count();
    let b_failures = baseline.iter().filter(|c| !c.pass()).count();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let name = escape(&spec.file.name);
    let _ = writeln!(
        x,
        "<testsuites name=\"{name}\" tests=\"{}\" failures=\"{}\">",
        results.len() + baseline.len(),
        failures + b_failures
    );
    let _ = writeln!(
        x,
        "  <testsuite name=\"{name}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\">",
        results.len()
    );
    for r in results {
        let _ = write!(
            x,
            "    <testcase classname=\"{name}.{}.{}\" name=\"{}\"",
            escape(&r.scenario),
            escape(&r.controller),
            escape(&r.label())
        );
        if r.pass {
            let _ = writeln!(x, "/>");
        } else {
            let msg = format!("measured {:.6}, bar {}", r.measured, r.bar_text());
            let _ = writeln!(
                x,
                ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>",
                escape(&msg),
                escape(&msg)
            );
        }
    }
    x.push_str("  </testsuite>\n");
    if !baseline.is_empty() {
        let _ = writeln!(
            x,
            "  <testsuite name=\"{name}.baseline\" tests=\"{}\" failures=\"{b_failures}\" errors=\"0\">",
            baseline.len()
        );
        for c in baseline {
            let _ = write!(
                x,
                "    <testcase classname=\"{name}.baseline.{}.{}\" name=\"{}\"",
                escape(&c.scenario),
                escape(&c.controller),
                escape(&c.label())
            );
            if c.pass() {
                let _ = writeln!(x, "/>");
            } else {
                let msg = format!(
                    "{}: before {}, after {}, tolerance {:.1}%",
                    c.metric,
                    c.before.map_or("-".into(), |v| format!("{v:.6}")),
                    c.after.map_or("-".into(), |v| format!("{v:.6}")),
                    100.0 * c.tolerance
                );
                let _ = writeln!(
                    x,
                    ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>",
                    escape(&msg),
                    escape(&msg)
                );
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    x
}
