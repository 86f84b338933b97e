//! What `compare` and `run` leave behind besides summary.json: Table I beside the paper's,
//! the estimates beside the ground truth, the cross-axis table, the figures and
//! `report.html`.
//!
//! Figures are drawn from a [`TraceView`] (a run's trace with its names), so a run read back
//! from its log (`review --plots`) draws the same figures as the run itself. Writing order:
//! figures, then the report, then `summary.json` last, each through a temporary name
//! renamed into place, so that a folder with a summary is complete and no file is ever half
//! written.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::baseline::Change;
use crate::check::{BarResult, Checked, Spec};
use crate::error::HarnessError;
use crate::html::{Cell, Page};
use crate::metrics::{Metric, estimate_errors};
use crate::output::write_atomic;
use crate::paper::{FIG5, Finding, TABLE_ONE, table_one as paper_table};
use crate::plots::{self, PALETTE, Panel, RGBColor, Series, TRUTH};
use crate::runner::{RunOutcome, find};
use crate::sim::{Tick, XTick};

/// A run's trace with what names it: what the figures are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct TraceView<'a> {
    pub scenario: &'a str,
    pub controller: &'a str,
    pub kind: &'a str,
    pub theta_names: &'a [String],
    pub truth: &'a [Option<f64>],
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
    pub x_window: Option<&'a [XTick]>,
}

impl<'a> TraceView<'a> {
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
    let with_fig5 = p.kind == "c3" && o.scenario() == "exp1";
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
        if with_fig5 { "   paper Fig. 5" } else { "" }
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
        let fig5 = if with_fig5 {
            format!("{:>15.3}", FIG5[i])
        } else {
            String::new()
        };
        let _ = writeln!(s, "  {name:<9}{est:>10.4}{truth}{err}{fig5}");
    }
    s
}

fn error_series(o: &TraceView, color: plots::RGBColor) -> Series {
    Series::line(
        o.controller,
        o.trace.iter().map(|t| (t.t, (t.x - t.reference.x) * 1e6)).collect(),
        color,
    )
}

fn input_series(o: &TraceView, color: plots::RGBColor) -> Series {
    Series::line(
        format!("{} v", o.controller),
        o.trace.iter().map(|t| (t.t, t.v)).collect(),
        color,
    )
}

fn panels_of(
    outs: &[TraceView],
    f: fn(&TraceView, plots::RGBColor) -> Series,
    y_label: &str,
    what: &str,
) -> Vec<Panel> {
    outs.iter()
        .enumerate()
        .map(|(i, o)| panel_of(o, i, f, y_label, what))
        .collect()
}

/// Run `o`'s panel, the `i`th of its figure (which gives its colour).
fn panel_of(o: &TraceView, i: usize, f: fn(&TraceView, plots::RGBColor) -> Series, y_label: &str, what: &str) -> Panel {
    Panel {
        title: format!("{} {what}", o.controller),
        y_label: y_label.into(),
        series: vec![f(o, PALETTE[i % 6])],
        x_label: None,
        log_y: false,
    }
}

/// One panel per estimate, with the truth as a dashed line.
fn estimate_panels(o: &TraceView) -> Vec<Panel> {
    let t_end = o.trace.last().map_or(0.0, |t| t.t);
    o.theta_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut series = vec![Series::line(
                format!("{name} estimate"),
                o.trace.iter().map(|t| (t.t, t.breakdown.theta[i])).collect(),
                PALETTE[0],
            )];
            if let Some(Some(truth)) = o.truth.get(i) {
                series.push(Series::level(
                    format!("{name} truth (model)"),
                    0.0,
                    t_end,
                    *truth,
                    TRUTH,
                ));
            }
            Panel {
                title: format!("{} {name}", o.controller),
                y_label: name.clone(),
                series,
                x_label: None,
                log_y: false,
            }
        })
        .collect()
}

/// The X axis of a two-axis run: its tracking error and its command.
fn x_axis_panels(o: &TraceView) -> Vec<Panel> {
    let Some(tx) = o.x_trace else { return vec![] };
    let t = o.trace.iter().map(|t| t.t);
    let who = format!("{} (X loop of the {} run)", o.x_controller.unwrap_or("X"), o.controller);
    let panel = |title: &str, y_label: &str, label: &str, pts: Vec<(f64, f64)>| Panel {
        title: format!("{who}: {title}"),
        y_label: y_label.into(),
        series: vec![Series::line(label, pts, PALETTE[0])],
        x_label: None,
        log_y: false,
    };
    vec![
        panel(
            "X tracking error",
            "e_x (µm)",
            "x − x_d",
            t.clone()
                .zip(tx)
                .map(|(t, x)| (t, (x.x - x.reference.x) * 1e6))
                .collect(),
        ),
        panel(
            "X control input",
            "v_x (V)",
            "v",
            t.zip(tx).map(|(t, x)| (t, x.v)).collect(),
        ),
    ]
}

/// The tool point of a two-axis run: its error, the induced part and the contour error.
fn tool_panels(o: &TraceView) -> Vec<Panel> {
    let (Some(tx), Some(xw)) = (o.x_trace, o.x_window) else {
        return vec![];
    };
    let ty = o.trace;
    let (Some(y0), Some(x0)) = (ty.first(), tx.first()) else {
        return vec![];
    };
    // Over the metric window (the last period): the start's transient would hide it.
    let errs: Vec<(f64, crate::crossaxis::ToolError)> = o
        .window
        .iter()
        .zip(xw)
        .map(|(a, b)| (a.t, crate::crossaxis::tool_errors(a, b, (y0, x0))))
        .collect();
    let pts = |f: fn(&crate::crossaxis::ToolError) -> f64| -> Vec<(f64, f64)> {
        errs.iter().map(|(t, te)| (*t, f(te) * 1e6)).collect()
    };
    let panel = |title: &str, series: Vec<Series>| Panel {
        title: format!("{} {title}", o.controller),
        y_label: "µm".into(),
        series,
        x_label: None,
        log_y: false,
    };
    vec![
        panel(
            "tool-point error",
            vec![
                Series::line("X", pts(|te| te.e[0]), PALETTE[0]),
                Series::line("Y", pts(|te| te.e[1]), PALETTE[1]),
            ],
        ),
        panel(
            "induced (tool − encoders)",
            vec![
                Series::line("X", pts(|te| te.induced[0]), PALETTE[0]),
                Series::line("Y", pts(|te| te.induced[1]), PALETTE[1]),
            ],
        ),
        panel(
            "contour error",
            vec![Series::line("ε", pts(|te| te.contour), PALETTE[2])],
        ),
    ]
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
    let f = |n: &crate::metrics::Norms| format!("{:>15}", format!("{:.3}/{:.3}", n.rms, n.max));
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

/// Writes `<stem>_errors` (tracking errors of `outs`) and, for each run with estimates,
/// `<stem>_<controller>_estimates` into `dir`; returns the PNG file names.
pub fn run_figures(dir: &Path, stem: &str, title: &str, outs: &[TraceView]) -> Result<Vec<String>, HarnessError> {
    let mut figs = RunFigures::new(title);
    for o in outs {
        figs.add(o);
    }
    figs.draw(dir, stem)
}

/// The figures of [`run_figures`] as data, taken from one run after another: a caller that
/// holds many runs (the ablation) takes each run's part as it ends and lets its trace go.
/// The panels hold decimated series (see [`Series::line`]), a few kB per run.
#[derive(Clone, Debug)]
pub struct RunFigures {
    title: String,
    errors: Vec<Panel>,
    /// Per run with estimates: its controller and its panels.
    estimates: Vec<(String, Vec<Panel>)>,
}

impl RunFigures {
    pub fn new(title: &str) -> Self {
        Self {
            title: title.to_string(),
            errors: vec![],
            estimates: vec![],
        }
    }

    /// Takes the next run's panels (its colour is its place among the runs added).
    pub fn add(&mut self, o: &TraceView) {
        let i = self.errors.len();
        self.errors
            .push(panel_of(o, i, error_series, "e (µm)", "tracking error"));
        if !o.theta_names.is_empty() && o.kind == "c3" {
            self.estimates.push((o.controller.to_string(), estimate_panels(o)));
        }
    }

    /// Writes the figures into `dir`; returns the PNG file names.
    pub fn draw(&self, dir: &Path, stem: &str) -> Result<Vec<String>, HarnessError> {
        let title = &self.title;
        let mut names = vec![
            plots::figure(
                dir,
                &format!("{stem}_errors"),
                &format!("{title}: tracking errors"),
                &self.errors,
            )?[0]
                .clone(),
        ];
        for (controller, panels) in &self.estimates {
            names.push(
                plots::figure(
                    dir,
                    &format!("{stem}_{controller}_estimates"),
                    &format!("{title}: {controller} estimates"),
                    panels,
                )?[0]
                    .clone(),
            );
        }
        Ok(names)
    }
}

/// A figure to write: file stem, title, caption, panels.
struct Fig {
    stem: String,
    title: String,
    caption: String,
    panels: Vec<Panel>,
}

fn compare_figures(outs: &[RunOutcome]) -> Vec<Fig> {
    let view = |e: &str, c: &str| find(outs, e, c).map(TraceView::of);
    let e1: Vec<TraceView> = ["C1", "C2", "C3", "C4"]
        .iter()
        .filter_map(|c| view("exp1", c))
        .collect();
    let e2: Vec<TraceView> = ["C5", "C3"].iter().filter_map(|c| view("exp2", c)).collect();
    let mut figs = vec![Fig {
        stem: "fig4_errors".into(),
        title: "Fig. 4: tracking errors, Exp. I".into(),
        caption: "Tracking error x − x_d (µm) of C1-C4 (MuJoCo true position)".into(),
        panels: panels_of(&e1, error_series, "e (µm)", "tracking error"),
    }];
    if let Some(c3) = view("exp1", "C3") {
        figs.push(Fig {
            stem: "fig5_c3_estimates".into(),
            title: "Fig. 5: C3 parameter estimates, Exp. I".into(),
            caption: "C3's θ̂(t) with the ground truth read from the model (dashed)".into(),
            panels: estimate_panels(&c3),
        });
    }
    if let Some(c4) = view("exp1", "C4") {
        figs.push(Fig {
            stem: "fig6_c4_estimates".into(),
            title: "Fig. 6: C4 parameter estimates, Exp. I".into(),
            caption: "C4's [B, A, E, f_N](t) with the ground truth (dashed)".into(),
            panels: estimate_panels(&c4),
        });
    }
    figs.push(Fig {
        stem: "fig7_inputs".into(),
        title: "Fig. 7: control inputs, Exp. I".into(),
        caption: "Controller output v (V), the input of the dead-zone".into(),
        panels: panels_of(&e1, input_series, "v (V)", "control input"),
    });
    figs.push(Fig {
        stem: "fig8_exp2_errors".into(),
        title: "Fig. 8: tracking errors, Exp. II".into(),
        caption: "Tracking error (µm) of C5 and C3 with the equal-slope dead-zone (39)".into(),
        panels: panels_of(&e2, error_series, "e (µm)", "tracking error"),
    });
    figs.push(Fig {
        stem: "fig9_exp2_inputs".into(),
        title: "Fig. 9: control inputs, Exp. II".into(),
        caption: "Control input v (V) of C5 and C3".into(),
        panels: panels_of(&e2, input_series, "v (V)", "control input"),
    });
    figs
}

fn scenario_figures(outs: &[TraceView]) -> Vec<Fig> {
    let mut figs = vec![];
    let mut names: Vec<&str> = outs.iter().map(|o| o.scenario).collect();
    names.dedup();
    for sc in names {
        let runs: Vec<TraceView> = outs.iter().filter(|o| o.scenario == sc).copied().collect();
        figs.push(Fig {
            stem: format!("{sc}_errors"),
            title: format!("{sc}: tracking errors"),
            caption: "Tracking error x − x_d (µm)".into(),
            panels: panels_of(&runs, error_series, "e (µm)", "tracking error"),
        });
        figs.push(Fig {
            stem: format!("{sc}_inputs"),
            title: format!("{sc}: control inputs"),
            caption: "Controller output v (V)".into(),
            panels: panels_of(&runs, input_series, "v (V)", "control input"),
        });
        for o in runs.iter().filter(|o| o.x_trace.is_some()) {
            figs.push(Fig {
                stem: format!("{sc}_{}_x_axis", o.controller),
                title: format!("{sc}: {} X axis", o.controller),
                caption: "The X axis under its own loop: tracking error x − x_d (µm, MuJoCo) and its controller's output v (V)".into(),
                panels: x_axis_panels(o),
            });
            figs.push(Fig {
                stem: format!("{sc}_{}_tool", o.controller),
                title: format!("{sc}: {} tool point", o.controller),
                caption: "Over the last period: tool-point error (X, Y), the part the encoders do not see (induced), and the contour error (µm)".into(),
                panels: tool_panels(o),
            });
        }
        for o in runs.iter().filter(|o| !o.theta_names.is_empty()) {
            figs.push(Fig {
                stem: format!("{sc}_{}_estimates", o.controller),
                title: format!("{sc}: {} estimates", o.controller),
                caption: "Estimates with the ground truth (dashed)".into(),
                panels: estimate_panels(o),
            });
        }
    }
    figs
}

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
fn tracking_table(page: &mut Page, outs: &[RunOutcome]) {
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
fn estimate_tables(page: &mut Page, outs: &[RunOutcome]) {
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

/// Draws `figs` into `dir`, in parallel; their PNG and SVG names, in order.
fn draw(dir: &Path, figs: &[Fig]) -> Result<Vec<[String; 2]>, HarnessError> {
    use rayon::prelude::*;
    figs.par_iter()
        .map(|f| plots::figure(dir, &f.stem, &f.title, &f.panels))
        .collect()
}

/// The paths of the figure files [`draw`] wrote.
fn written_files(dir: &Path, written: &[[String; 2]]) -> Vec<PathBuf> {
    written.iter().flat_map(|n| n.iter().map(|n| dir.join(n))).collect()
}

/// The figures, embedded, each with its caption and a link to its SVG.
fn figures(page: &mut Page, dir: &Path, figs: &[Fig], written: &[[String; 2]]) -> Result<(), HarnessError> {
    page.h2("Figures");
    for (f, names) in figs.iter().zip(written) {
        page.figure(&dir.join(&names[0]), &f.title, &f.caption, &names[1])?;
    }
    Ok(())
}

/// Each scenario file the runs read (once), folded, with its model's path.
fn scenario_files(page: &mut Page, outs: &[RunOutcome]) {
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
fn report_page(
    dir: &Path,
    title: &str,
    outs: &[RunOutcome],
    text_summary: &str,
    findings: &[Finding],
    figs: &[Fig],
    written: &[[String; 2]],
) -> Result<String, HarnessError> {
    let mut page = Page::new();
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
    Ok(page.finish(title, &crate::html::meta_line(crate::mcaplog::GIT_COMMIT)))
}

/// The bars' headroom (see [`BarResult::headroom`]) as a chart: one point per bar, numbered
/// as in the table, green where it passes and red where it fails, the bar's bound at 0.
fn headroom_figure(bars: &[BarResult]) -> Fig {
    let (mut pass, mut fail) = (vec![], vec![]);
    for (i, b) in bars.iter().enumerate() {
        if let (_, Some(h)) = b.headroom() {
            let p = ((i + 1) as f64, 100.0 * h);
            if b.pass { pass.push(p) } else { fail.push(p) }
        }
    }
    let mut series = vec![Series::level(
        "the bar's bound",
        0.5,
        bars.len() as f64 + 0.5,
        0.0,
        RGBColor(90, 90, 90),
    )];
    series.push(Series::points(format!("pass ({})", pass.len()), pass, PALETTE[2]));
    if !fail.is_empty() {
        series.push(Series::points(format!("fail ({})", fail.len()), fail, PALETTE[3]));
    }
    Fig {
        stem: "check_headroom".into(),
        title: "Headroom of each bar".into(),
        caption: "How far each bar's measured figure lies inside its bound, as a percentage of that bound (below 0: outside, a failure), numbered as in the table; bars with a bound of 0 are left out".into(),
        panels: vec![Panel {
            title: "headroom per bar".into(),
            y_label: "headroom (% of the bound)".into(),
            series,
            x_label: Some("bar (number in the table)".into()),
            log_y: false,
        }],
    }
}

/// The bars measured: table `bars`, with each bar's headroom.
fn bars_table(page: &mut Page, checked: &Checked) {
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
fn baseline_table(page: &mut Page, path: &Path, changes: &[Change]) {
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
        crate::html::escape(&spec.path.display().to_string()),
        spec.file.scenarios.len(),
        checked.runs.len(),
        checked.bars.len(),
        crate::html::badge(pass)
    ));
    bars_table(&mut page, checked);
    if let Some((path, changes)) = baseline {
        baseline_table(&mut page, path, changes);
    }
    tracking_table(&mut page, &checked.runs);
    estimate_tables(&mut page, &checked.runs);
    figures(&mut page, dir, &figs, &written)?;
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
        &crate::html::meta_line(crate::mcaplog::GIT_COMMIT),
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
    let figs = if paper_figures {
        compare_figures(outs)
    } else {
        let views: Vec<TraceView> = outs.iter().map(TraceView::of).collect();
        scenario_figures(&views)
    };
    let written = draw(dir, &figs)?;

    let html = report_page(dir, title, outs, text_summary, findings, &figs, &written)?;
    write_atomic(&dir.join("report.html"), html.as_bytes())?;

    let summary = dir.join("summary.json");
    write_atomic(
        &summary,
        crate::summary::summary_json(&summary, outs, findings, serde_json::Map::new())?.as_bytes(),
    )?;

    let mut files = written_files(dir, &written);
    files.push(dir.join("report.html"));
    files.push(summary);
    Ok(files)
}

/// The figures of one run read back from its MCAP log (`review --plots`).
pub fn log_figures(dir: &Path, log: &crate::mcaplog::LogContents) -> Result<Vec<PathBuf>, HarnessError> {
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
