//! The sections of report.html and check.html: the tracking table beside Table I, the
//! estimates against the truth, the figures embedded, the scenario files, the bars with
//! their headroom and the baseline comparison (each a function that adds to a [`Page`]).
use std::path::Path;

use crate::error::HarnessError;
use crate::judge::baseline::Change;
use crate::judge::check::Checked;
use crate::judge::paper::{Finding, table_one as paper_table};
use crate::measure::metrics::estimate_errors;
use crate::present::report::figures::Fig;
use crate::render::html::{Cell, Page};
use crate::run::runner::{FailedRun, RunOutcome};

/// Whether run `o`'s Y axis held still (its reference never moved): nothing excited its
/// estimates, so their distance from the truth is not a finding.
fn y_held_still(o: &RunOutcome) -> bool {
    o.result
        .trace
        .iter()
        .all(|t| t.reference.v == 0.0 && t.reference.a == 0.0)
}

/// Whether `outs` hold runs of one scenario and controller under more than one substep
/// count (a spec's `substeps = [1, 4]`): then the tables name the substeps.
fn several_substeps(outs: &[RunOutcome]) -> bool {
    let mut seen = std::collections::BTreeSet::new();
    outs.iter().any(|o| !seen.insert((o.scenario(), o.controller())))
}

/// `exp1 C3`, or `exp1 C3 (substeps 4)` where a page holds several substep counts.
fn run_label(o: &RunOutcome, with_substeps: bool) -> String {
    if with_substeps {
        format!(
            "{} {} (substeps {})",
            o.scenario(),
            o.controller(),
            o.experiment.gantry.substeps
        )
    } else {
        format!("{} {}", o.scenario(), o.controller())
    }
}

/// The id of a run's estimates table, `estimates-exp1-C3` (`…-s4` with several substep
/// counts): what the CI's browser check looks up (`.ci/browser-check`).
fn estimates_id(o: &RunOutcome, with_substeps: bool) -> String {
    let base = format!("estimates-{}-{}", o.scenario(), o.controller());
    if with_substeps {
        format!("{base}-s{}", o.experiment.gantry.substeps)
    } else {
        base
    }
}

/// Every run's ‖e‖ beside the paper's Table I (where it has the run): table `tracking`.
pub(super) fn tracking_table(page: &mut Page, outs: &[RunOutcome]) {
    let subs = several_substeps(outs);
    page.h2("Tracking over the last period, beside the paper's Table I (hardware)");
    let rows: Vec<Vec<Cell>> = outs
        .iter()
        .map(|o| {
            let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
            let paper = paper_table(o.scenario(), o.controller());
            let mut row = vec![
                Cell::Text(o.scenario().to_string()),
                Cell::Text(o.controller().to_string()),
            ];
            if subs {
                row.push(Cell::Num(o.experiment.gantry.substeps.to_string()));
            }
            row.extend([
                Cell::num(t.rms, 3),
                Cell::opt(paper.map(|p| p.rms_um), 2),
                Cell::num(t.max, 3),
                Cell::opt(paper.map(|p| p.max_um), 2),
                Cell::num(m.rms, 3),
                Cell::num(m.max, 3),
                Cell::num(o.wall_s, 2),
            ]);
            row
        })
        .collect();
    let mut header = vec!["scenario", "controller"];
    if subs {
        header.push("substeps");
    }
    header.extend([
        "‖e‖₂",
        "paper ‖e‖₂",
        "‖e‖∞",
        "paper ‖e‖∞",
        "measured ‖e‖₂",
        "measured ‖e‖∞",
        "wall (s)",
    ]);
    page.table(
        "tracking",
        "‖e‖ of x − x_d (µm): MuJoCo's true position, and the encoder's",
        &header,
        &rows,
    );
}

/// Per run with estimates, its final θ̂ against the model's truth: tables `estimates-…`.
pub(super) fn estimate_tables(page: &mut Page, outs: &[RunOutcome]) {
    let subs = several_substeps(outs);
    for o in outs.iter().filter(|o| !o.plan().theta_names.is_empty()) {
        let p = o.plan();
        let still = y_held_still(o);
        let est = o.final_estimates();
        let errs = estimate_errors(&est, &p.truth);
        let rows: Vec<Vec<Cell>> = p
            .theta_names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                vec![
                    Cell::Text(name.clone()),
                    Cell::num(est[i], 4),
                    Cell::opt(p.truth.get(i).copied().flatten(), 4),
                    if still {
                        Cell::Num("–".into())
                    } else {
                        Cell::opt(errs.get(i).copied().flatten(), 2)
                    },
                ]
            })
            .collect();
        page.h2(&format!(
            "{}: final estimates against the model's truth",
            run_label(o, subs)
        ));
        if still {
            page.p("Y holds still in this scenario: nothing excites the estimates, so they stay near θ̂(0) and their error is not a finding.");
        }
        page.table(
            &estimates_id(o, subs),
            "θ̂ at the end of the run; truth read from the model",
            &["parameter", "estimate", "truth", "error (%)"],
            &rows,
        );
    }
}

/// The figures, embedded, each with its caption and a link to its SVG.
pub(super) fn figures(page: &mut Page, dir: &Path, figs: &[Fig], written: &[[String; 2]]) -> Result<(), HarnessError> {
    page.h2("Figures");
    for (f, names) in figs.iter().zip(written) {
        page.figure(&dir.join(&names[0]), &f.title, &f.caption, &names[1])?;
    }
    Ok(())
}

/// Each scenario file the runs read (once), folded, with its model's path.
pub(super) fn scenario_files(page: &mut Page, outs: &[RunOutcome]) {
    page.h2("Scenario files");
    let mut seen = std::collections::BTreeSet::new();
    for o in outs {
        let e = &o.experiment;
        if seen.insert(e.path.clone()) {
            page.details_pre(
                &format!("{} ({}), model {}", e.name, e.path.display(), e.model_path.display()),
                &e.text,
            );
        }
    }
}

/// report.html: the findings with PASS/FAIL, every run beside the paper's Table I where it
/// has the run, the estimates against the truth, every figure (embedded), the scenario files,
/// and the console's text; the versions, commit and date on top. One self-contained file.
/// The runs that did not run to their end, in red with their messages, first on the page.
pub(super) fn failed_runs(page: &mut Page, failed: &[FailedRun]) {
    if failed.is_empty() {
        return;
    }
    page.h2(&format!("Failed runs: {}", failed.len()));
    let rows: Vec<Vec<Cell>> = failed
        .iter()
        .map(|f| {
            vec![
                Cell::Text(f.scenario().to_string()),
                Cell::Text(f.controller().to_string()),
                Cell::Failed(f.failure.status.as_str().to_string()),
                Cell::Text(f.failure.t.map_or_else(String::new, |t| format!("{t:.4}"))),
                Cell::Text(f.failure.message.clone()),
            ]
        })
        .collect();
    page.table(
        "failed",
        "Runs that did not run to their end: their controllers' bars fail",
        &["scenario", "controller", "status", "t (s)", "what happened"],
        &rows,
    );
}

/// The foreign controllers' runs (FMUs, Python classes) and the limits each ran under: a
/// run whose limits did not all hold is marked NOT contained, in red, with what was missing.
pub(super) fn sandboxes(page: &mut Page, outs: &[RunOutcome], failed: &[FailedRun]) {
    let rows: Vec<Vec<Cell>> = outs
        .iter()
        .map(|o| (o.scenario(), o.controller(), &o.sandbox))
        .chain(failed.iter().map(|f| (f.scenario(), f.controller(), &f.sandbox)))
        .filter_map(|(s, c, sandbox)| sandbox.as_ref().map(|b| (s, c, b)))
        .map(|(s, c, b)| {
            vec![
                Cell::Text(s.to_string()),
                Cell::Text(c.to_string()),
                if b.contained {
                    Cell::Text("contained".to_string())
                } else {
                    Cell::Failed("NOT contained".to_string())
                },
                Cell::Text(b.line()),
            ]
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    page.h2("Foreign code: the limits it ran under");
    page.table(
        "sandbox",
        "Each FMU's or Python class's run: whether its worker's limits held (summary.json's `sandbox`)",
        &["scenario", "controller", "sandbox", "limits"],
        &rows,
    );
}

pub(super) fn report_page(
    dir: &Path,
    title: &str,
    (outs, failed): (&[RunOutcome], &[FailedRun]),
    text_summary: &str,
    findings: &[Finding],
    figs: &[Fig],
    written: &[[String; 2]],
) -> Result<String, HarnessError> {
    let mut page = Page::new();
    failed_runs(&mut page, failed);
    sandboxes(&mut page, outs, failed);
    if !findings.is_empty() {
        let passed = findings.iter().filter(|f| f.pass).count();
        page.h2(&format!("Findings: {passed} of {} pass", findings.len()));
        let rows: Vec<Vec<Cell>> = findings
            .iter()
            .map(|f| {
                vec![
                    Cell::Text(f.what.clone()),
                    Cell::num(f.measured, 4),
                    Cell::Text(f.bar.clone()),
                    Cell::opt(f.paper, 3),
                    Cell::Pass(f.pass),
                ]
            })
            .collect();
        page.table(
            "findings",
            "The paper's findings, measured",
            &["finding", "measured", "bar", "paper", "result"],
            &rows,
        );
    }
    tracking_table(&mut page, outs);
    estimate_tables(&mut page, outs);
    figures(&mut page, dir, figs, written)?;
    scenario_files(&mut page, outs);
    page.details_pre("The console's summary", text_summary);
    page.raw("<p>Numbers for every run, with the settings that produced them: <a href=\"summary.json\">summary.json</a>.</p>\n");
    Ok(page.finish(title, &crate::render::html::meta_line(crate::run::mcaplog::GIT_COMMIT)))
}

/// The bars measured: table `bars`, with each bar's headroom.
pub(super) fn bars_table(page: &mut Page, checked: &Checked) {
    let passed = checked.bars.iter().filter(|b| b.pass).count();
    page.h2(&format!("Bars: {passed} of {} pass", checked.bars.len()));
    let rows: Vec<Vec<Cell>> = checked
        .bars
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let (d, rel) = b.headroom();
            vec![
                Cell::Num((i + 1).to_string()),
                Cell::Text(b.name.clone()),
                Cell::Text(b.scenario.clone()),
                Cell::Text(b.controller.clone()),
                Cell::Num(b.substeps.map(|n| n.to_string()).unwrap_or_else(|| "–".into())),
                Cell::num(b.measured, 4),
                Cell::Text(b.bar_text()),
                Cell::num(d, 4),
                Cell::opt(rel.map(|r| 100.0 * r), 1),
                Cell::Pass(b.pass),
            ]
        })
        .collect();
    page.table(
        "bars",
        "Each bar on its runs; headroom: the distance from the nearer bound, positive inside",
        &[
            "#",
            "bar",
            "scenario",
            "controller",
            "substeps",
            "measured",
            "bar",
            "headroom",
            "headroom (%)",
            "result",
        ],
        &rows,
    );
}

/// The comparison with a baseline folder: table `baseline`, every metric of every run.
pub(super) fn baseline_table(page: &mut Page, path: &Path, changes: &[Change]) {
    let worse = changes.iter().filter(|c| !c.pass()).count();
    page.h2(&format!(
        "Against the baseline {}: {} of {} figures within their tolerance",
        path.display(),
        changes.len() - worse,
        changes.len()
    ));
    let rows: Vec<Vec<Cell>> = changes
        .iter()
        .map(|c| {
            vec![
                Cell::Text(c.label()),
                Cell::opt(c.before, 6),
                Cell::opt(c.after, 6),
                Cell::opt(c.change.map(|x| 100.0 * x), 2),
                Cell::num(100.0 * c.tolerance, 1),
                Cell::Text(format!("{:?}", c.status).to_lowercase()),
                Cell::Pass(c.pass()),
            ]
        })
        .collect();
    page.table(
        "baseline",
        "Each metric before (the baseline) and after (this check); change relative to before",
        &[
            "run, metric",
            "before",
            "after",
            "change (%)",
            "tolerance (%)",
            "status",
            "result",
        ],
        &rows,
    );
}
