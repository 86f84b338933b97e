//! What the paper publishes, in one place: Table I (its hardware's ‖e‖₂ and ‖e‖∞ per
//! controller), the final C3 estimates of Fig. 5, and its findings, measured.
//!
//! The findings' bars are not restated here: the default spec (`specs/paper.toml`) is their
//! one statement. `compare` evaluates the spec's bars of its scenarios on its runs
//! ([`findings`]) and prints each beside the paper's own figure, where Table I has one.
use std::fmt::Write as _;

use serde::Serialize;

use crate::judge::check::Bar;
use crate::measure::metrics::Metric;
use crate::run::runner::RunOutcome;

/// One entry of Table I (µm).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct PaperFigures {
    /// ‖e‖₂ over the last period (µm).
    pub rms_um: f64,
    /// ‖e‖∞ over the last period (µm).
    pub max_um: f64,
}

/// Table I of the paper, its one statement: (experiment, controller, ‖e‖₂, ‖e‖∞ in µm).
/// Experiment I: C1-C4; II: C5, C3.
const TABLE_I: [(&str, &str, f64, f64); 6] = [
    ("exp1", "C1", 23.41, 84.04),
    ("exp1", "C2", 8.25, 29.55),
    ("exp1", "C3", 2.70, 9.95),
    ("exp1", "C4", 2.64, 9.96),
    ("exp2", "C5", 31.19, 65.16),
    ("exp2", "C3", 2.77, 10.00),
];

/// Table I's columns: (experiment, controller), in its order.
pub const TABLE_ONE: [(&str, &str); TABLE_I.len()] = {
    let mut cols = [("", ""); TABLE_I.len()];
    let mut i = 0;
    while i < TABLE_I.len() {
        cols[i] = (TABLE_I[i].0, TABLE_I[i].1);
        i += 1;
    }
    cols
};

/// Table I of the paper: the figures of `controller` in `experiment`, where it has them.
pub fn table_one(experiment: &str, controller: &str) -> Option<PaperFigures> {
    TABLE_I
        .iter()
        .find(|(e, c, _, _)| *e == experiment && *c == controller)
        .map(|&(_, _, rms_um, max_um)| PaperFigures { rms_um, max_um })
}

/// The paper's final C3 estimates in Experiment I (Fig. 5), in θ's order.
pub const FIG5: [f64; 6] = [0.82, 0.225, 1.42, 1.66, 1.5, -1.49];

/// The paper's final estimates of `controller` in `experiment`, where it publishes them
/// (Fig. 5: C3 in Experiment I).
pub fn fig5(experiment: &str, controller: &str) -> Option<[f64; 6]> {
    (experiment == "exp1" && controller == "C3").then_some(FIG5)
}

/// The paper's own value of a bar's figure, where Table I gives one.
pub fn paper_value(bar: &Bar) -> Option<f64> {
    let t = |c: &str| table_one(&bar.scenario, c);
    let over = || bar.over.as_deref().and_then(t);
    match bar.metric {
        Metric::RmsUm => t(&bar.controller).map(|p| p.rms_um),
        Metric::MaxUm => t(&bar.controller).map(|p| p.max_um),
        Metric::RmsRatio => t(&bar.controller).zip(over()).map(|(a, b)| a.rms_um / b.rms_um),
        Metric::MaxRatio => t(&bar.controller).zip(over()).map(|(a, b)| a.max_um / b.max_um),
        _ => None,
    }
}

/// One of the paper's findings, measured.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Finding {
    /// The bar's name.
    pub what: String,
    /// Its figure on the runs.
    pub measured: f64,
    /// The bar as text (`≥ 1.8`).
    pub bar: String,
    /// The paper's own figure, where Table I has it.
    pub paper: Option<f64>,
    /// Whether the figure meets the bar.
    pub pass: bool,
}

/// The `bars` whose scenario ran in `outs`, measured there.
pub fn findings(bars: &[Bar], outs: &[RunOutcome]) -> Vec<Finding> {
    bars.iter()
        .filter(|b| outs.iter().any(|o| o.scenario() == b.scenario))
        .map(|b| {
            let measured = b.measure(outs);
            Finding {
                what: b.name.clone(),
                measured,
                bar: b.text(),
                paper: paper_value(b),
                pass: b.passes(measured),
            }
        })
        .collect()
}

/// Findings as text lines.
pub fn findings_text(f: &[Finding]) -> String {
    let mut s = String::from("The paper's findings, measured:\n");
    for x in f {
        let paper = x.paper.map(|p| format!("; paper {p:.2}")).unwrap_or_default();
        let _ = writeln!(
            s,
            "  {} {:<56} {:>8.3}  (bar {}{paper})",
            if x.pass { "PASS" } else { "FAIL" },
            x.what,
            x.measured,
            x.bar
        );
    }
    s
}
