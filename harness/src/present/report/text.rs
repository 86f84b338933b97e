//! The console's tables: Table I with the suite's figures beside the paper's, a run's final
//! estimates beside the truth (and the paper's Fig. 5 where it publishes the run), and the
//! cross-axis figures of the two-axis runs.
use std::fmt::Write as _;

use crate::judge::paper::{self, TABLE_ONE, table_one as paper_table};
use crate::measure::metrics::{Metric, estimate_errors};
use crate::run::runner::{RunOutcome, find};

/// Table I with the suite's figures beside the paper's.
pub fn table_one(outs: &[RunOutcome]) -> String {
    let cols = TABLE_ONE;
    let mut s = String::new();
    let _ = writeln!(s, "Table I: performance indexes over the last period (µm)");
    let _ = writeln!(
        s,
        "{:<26}{:>9}{:>9}{:>9}{:>9} |{:>9}{:>9}",
        "", "Exp. I", "", "", "", "Exp. II", ""
    );
    let _ = write!(s, "{:<26}", "");
    for (_, c) in cols {
        let sep = if c == "C5" { " |" } else { "" };
        let _ = write!(s, "{sep}{c:>9}");
    }
    let _ = writeln!(s);
    let cell = |e: &str, c: &str, m: Metric| {
        find(outs, e, c)
            .and_then(|o| o.metric(m))
            .map(|v| format!("{v:>9.2}"))
            .unwrap_or(format!("{:>9}", "-"))
    };
    let rows = [
        ("‖e‖₂ suite (true x)", Metric::RmsUm),
        ("‖e‖₂ suite (measured)", Metric::RmsMeasuredUm),
        ("‖e‖∞ suite (true x)", Metric::MaxUm),
        ("‖e‖∞ suite (measured)", Metric::MaxMeasuredUm),
    ];
    for (i, (label, m)) in rows.into_iter().enumerate() {
        let _ = write!(s, "{label:<26}");
        for (e, c) in cols {
            let sep = if c == "C5" && e == "exp2" { " |" } else { "" };
            let _ = write!(s, "{sep}{}", cell(e, c, m));
        }
        let _ = writeln!(s);
        if i == 1 || i == 3 {
            let _ = write!(
                s,
                "{:<26}",
                if i == 1 {
                    "‖e‖₂ paper (hardware)"
                } else {
                    "‖e‖∞ paper (hardware)"
                }
            );
            for (e, c) in cols {
                let sep = if c == "C5" && e == "exp2" { " |" } else { "" };
                let v = paper_table(e, c)
                    .map(|p| if i == 1 { p.rms_um } else { p.max_um })
                    .unwrap_or(f64::NAN);
                let _ = write!(s, "{sep}{v:>9.2}");
            }
            let _ = writeln!(s);
        }
    }
    s
}

/// Final estimates of one run beside the truth (and the paper's Fig. 5 for C3 in Exp. I).
pub fn estimates_table(o: &RunOutcome) -> String {
    let mut s = String::new();
    let p = o.plan();
    let fig5 = paper::fig5(o.scenario(), o.controller());
    // A Y axis that holds still excites nothing: the estimates stay near θ̂(0), and their
    // distance from the truth says nothing about the controller.
    let still = o
        .result
        .trace
        .iter()
        .all(|t| t.reference.v == 0.0 && t.reference.a == 0.0);
    let _ = writeln!(s, "{} final estimates ({}):", o.controller(), o.scenario());
    if still {
        let _ = writeln!(
            s,
            "  (Y holds still here: nothing excites the estimates, so they stay near θ̂(0); their error against the truth is not a finding)"
        );
    }
    let _ = writeln!(
        s,
        "  {:<9}{:>10}{:>14}{:>9}{}",
        "param",
        "suite",
        "truth(model)",
        "error",
        if fig5.is_some() { "   paper Fig. 5" } else { "" }
    );
    let errs = estimate_errors(&o.final_estimates(), &p.truth);
    for (i, (name, est)) in p.theta_names.iter().zip(o.final_estimates()).enumerate() {
        let truth = p
            .truth
            .get(i)
            .copied()
            .flatten()
            .map(|t| format!("{t:>14.4}"))
            .unwrap_or(format!("{:>14}", "-"));
        let err = errs
            .get(i)
            .copied()
            .flatten()
            .filter(|_| !still)
            .map(|e| format!("{e:>8.2}%"))
            .unwrap_or(format!("{:>9}", "-"));
        let fig5 = fig5.map(|f| format!("{:>15.3}", f[i])).unwrap_or_default();
        let _ = writeln!(s, "  {name:<9}{est:>10.4}{truth}{err}{fig5}");
    }
    s
}

/// The cross-axis figures of the two-axis runs, each beside its first-order estimate.
pub fn cross_axis_table(outs: &[RunOutcome]) -> String {
    let rows: Vec<&RunOutcome> = outs.iter().filter(|o| o.cross.is_some()).collect();
    if rows.is_empty() {
        return String::new();
    }
    let mut s =
        String::from("Cross-axis errors over the last period, RMS / max (µm); induced = tool point − encoders\n");
    let _ = writeln!(
        s,
        "  {:<22}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}{:>15}",
        "run", "X axis", "Y axis", "tool X", "tool Y", "induced X", "estimate X", "induced Y", "estimate Y", "contour"
    );
    let f = |n: &rust_ctrl::norms::Norms| format!("{:>15}", format!("{:.3}/{:.3}", n.rms, n.max));
    for o in rows {
        let c = o.cross.as_ref().unwrap();
        let _ = writeln!(
            s,
            "  {:<22}{}{}{}{}{}{}{}{}{}",
            format!("{} {}+{}", o.scenario(), o.controller(), c.x_controller),
            f(&c.x),
            f(&c.y),
            f(&c.tool_x),
            f(&c.tool_y),
            f(&c.induced_x),
            f(&c.estimate.induced_x),
            f(&c.induced_y),
            f(&c.estimate.induced_y),
            f(&c.contour)
        );
    }
    s
}
