//! What `compare` and `run` leave behind besides summary.json: Table I beside the paper's,
//! the estimates beside the ground truth, the cross-axis table, the figures and
//! `report.html`; and what `check` writes besides its summary: check.html.
//!
//! | module | job |
//! |--------|-----|
//! | [`text`] | the console's tables |
//! | [`figures`] | the figures as panels, drawn in parallel |
//! | `page` | the HTML pages' sections |
//! | this module | [`TraceView`] and the writers: [`write_outputs`], [`write_check_outputs`], [`log_figures`] |
//!
//! Figures are drawn from a [`TraceView`] (a run's trace with its names), so a run read back
//! from its log (`review --plots`) draws the same figures as the run itself. Writing order:
//! figures, then the report, then `summary.json` last, each through a temporary name
//! renamed into place, so that a folder with a summary is complete and no file is ever half
//! written.
pub mod figures;
mod page;
pub mod text;

use std::path::{Path, PathBuf};

pub use figures::{RunFigures, run_figures};
pub use text::{cross_axis_table, estimates_table, table_one};

use crate::error::HarnessError;
use crate::judge::baseline::Change;
use crate::judge::check::{Checked, Spec};
use crate::judge::paper::Finding;
use crate::plant::{Tick, XTick};
use crate::render::html::Page;
use crate::render::output::write_atomic;
use crate::render::plots;
use crate::run::runner::{FailedRun, RunOutcome};
use figures::{compare_figures, draw, headroom_figure, scenario_figures, written_files};
use page::{
    bars_table, baseline_table, estimate_tables, figures as figure_section, report_page, scenario_files, tracking_table,
};

/// A run's trace with what names it: what the figures are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct TraceView<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// The controller's display name.
    pub controller: &'a str,
    /// Its registry kind.
    pub kind: &'a str,
    /// The names of its estimates.
    pub theta_names: &'a [String],
    /// The model's truth of each.
    pub truth: &'a [Option<f64>],
    /// The ticks kept (every tick, or the decimated trace).
    pub trace: &'a [Tick],
    /// Ticks of the metric window (the last ones).
    pub n_metric: usize,
    /// A two-axis run's X ticks, one per Y tick.
    pub x_trace: Option<&'a [XTick]>,
    /// The X loop's controller of a two-axis run.
    pub x_controller: Option<&'a str>,
    /// The metric window's ticks (the trace's last `n_metric` where it is not decimated), Y's
    /// and X's.
    pub window: &'a [Tick],
    /// X's ticks of the metric window.
    pub x_window: Option<&'a [XTick]>,
}

impl<'a> TraceView<'a> {
    /// The view of a finished run.
    pub fn of(o: &'a RunOutcome) -> Self {
        let p = o.plan();
        Self {
            scenario: o.scenario(),
            controller: &p.name,
            kind: &p.kind,
            theta_names: &p.theta_names,
            truth: &p.truth,
            trace: &o.result.trace,
            n_metric: o.result.n_metric,
            x_trace: o.result.x_axis.as_ref().map(|x| x.trace.as_slice()),
            x_controller: o.result.x_axis.as_ref().map(|x| x.controller.as_str()),
            window: o.result.window(),
            x_window: o.result.x_axis.as_ref().map(|x| x.window(o.result.n_metric)),
        }
    }
}

/// Everything `check` writes into `dir` besides summary.json and the JUnit XML: the
/// headroom chart, each scenario's figures (at the spec's first substep count for it, the
/// others differing only in the physics step), and check.html with the bars (PASS/FAIL and
/// headroom), the baseline comparison, every run beside Table I, the estimates against the
/// truth, every figure, the spec and the scenario files, and the console's text. Returns the
/// written files.
pub fn write_check_outputs(
    dir: &Path,
    spec: &Spec,
    checked: &Checked,
    baseline: Option<(&Path, &[Change])>,
    text_summary: &str,
) -> Result<Vec<PathBuf>, HarnessError> {
    let mut seen = std::collections::BTreeSet::new();
    let firsts: Vec<TraceView> = checked
        .runs
        .iter()
        .filter(|o| seen.insert((o.scenario().to_string(), o.controller().to_string())))
        .map(TraceView::of)
        .collect();
    let mut figs = vec![headroom_figure(&checked.bars)];
    figs.extend(scenario_figures(&firsts));
    let written = draw(dir, &figs)?;
    let mut page = Page::new();
    let pass = checked.pass() && baseline.is_none_or(|(_, c)| c.iter().all(Change::pass));
    page.raw(&format!(
        "<p>Spec <code>{}</code>: {} scenario(s), {} run(s), {} bar(s). Result: {}</p>\n",
        crate::render::html::escape(&spec.path.display().to_string()),
        spec.file.scenarios.len(),
        checked.runs.len() + checked.failed.len(),
        checked.bars.len(),
        crate::render::html::badge(pass)
    ));
    page::failed_runs(&mut page, &checked.failed);
    page::sandboxes(&mut page, &checked.runs, &checked.failed);
    bars_table(&mut page, checked);
    if let Some((path, changes)) = baseline {
        baseline_table(&mut page, path, changes);
    }
    tracking_table(&mut page, &checked.runs);
    estimate_tables(&mut page, &checked.runs);
    figure_section(&mut page, dir, &figs, &written)?;
    page.h2("The spec");
    page.details_pre(&format!("{} ({})", spec.file.name, spec.path.display()), &spec.text);
    scenario_files(&mut page, &checked.runs);
    page.details_pre("The console's summary", text_summary);
    page.raw("<p>Every run and bar, with the settings: <a href=\"summary.json\">summary.json</a>; for CI systems: the JUnit XML.</p>\n");
    let title = if spec.file.title.is_empty() {
        &spec.file.name
    } else {
        &spec.file.title
    };
    let html = page.finish(
        &format!("check: {title}"),
        &crate::render::html::meta_line(crate::run::mcaplog::GIT_COMMIT),
    );
    write_atomic(&dir.join("check.html"), html.as_bytes())?;
    let mut files = written_files(dir, &written);
    files.push(dir.join("check.html"));
    Ok(files)
}

/// Everything `compare` / `run` write into `dir` (the paper's Figs. 4-9 with
/// `paper_figures`, each scenario's figures otherwise), `findings` in summary.json.
/// Returns the written files.
pub fn write_outputs(
    dir: &Path,
    title: &str,
    outs: &[RunOutcome],
    paper_figures: bool,
    text_summary: &str,
    findings: &[Finding],
) -> Result<Vec<PathBuf>, HarnessError> {
    write_run_outputs(dir, title, outs, &[], paper_figures, text_summary, findings)
}

/// As [`write_outputs`], with the runs that did not run to their end (`failed`): in red at
/// the top of report.html, and in summary.json with their status and message.
pub fn write_run_outputs(
    dir: &Path,
    title: &str,
    outs: &[RunOutcome],
    failed: &[FailedRun],
    paper_figures: bool,
    text_summary: &str,
    findings: &[Finding],
) -> Result<Vec<PathBuf>, HarnessError> {
    let figs = if paper_figures {
        compare_figures(outs)
    } else {
        let views: Vec<TraceView> = outs.iter().map(TraceView::of).collect();
        scenario_figures(&views)
    };
    let written = draw(dir, &figs)?;

    let html = report_page(dir, title, (outs, failed), text_summary, findings, &figs, &written)?;
    write_atomic(&dir.join("report.html"), html.as_bytes())?;

    let summary = dir.join("summary.json");
    write_atomic(
        &summary,
        crate::present::summary::summary_json(&summary, outs, failed, findings, serde_json::Map::new())?.as_bytes(),
    )?;

    let mut files = written_files(dir, &written);
    files.push(dir.join("report.html"));
    files.push(summary);
    Ok(files)
}

/// The figures of one run read back from its MCAP log (`review --plots`).
pub fn log_figures(dir: &Path, log: &crate::run::mcaplog::LogContents) -> Result<Vec<PathBuf>, HarnessError> {
    let h = &log.header;
    let trace: Vec<Tick> = log.ticks.iter().map(|(_, t)| *t).collect();
    let view = TraceView {
        scenario: &h.scenario_name,
        controller: &h.controller,
        kind: &h.kind,
        theta_names: &h.theta_names,
        truth: &h.true_theta,
        trace: &trace,
        n_metric: log.n_metric(),
        x_trace: None,
        x_controller: None,
        window: &trace[trace.len() - log.n_metric().min(trace.len())..],
        x_window: None,
    };
    let figs = scenario_figures(&[view]);
    let mut files = vec![];
    for f in &figs {
        for n in plots::figure(dir, &f.stem, &f.title, &f.panels)? {
            files.push(dir.join(n));
        }
    }
    Ok(files)
}
