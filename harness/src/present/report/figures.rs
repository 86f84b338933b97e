//! The figures of a result folder as panels: each run's tracking error, command, estimates
//! (with the truth dashed), X axis and tool point; the paper's Figs. 4-9 for `compare`;
//! each scenario's figures otherwise; a spec's headroom chart. Drawn from a [`TraceView`],
//! so a run read back from its log draws the same figures as the run itself.
use std::path::{Path, PathBuf};

use crate::error::HarnessError;
use crate::judge::check::BarResult;
use crate::measure::crossaxis::{ToolError, tool_errors};
use crate::measure::truth::estimates_dead_zone;
use crate::present::report::TraceView;
use crate::render::plots::{self, PALETTE, Panel, RGBColor, Series, TRUTH};
use crate::run::runner::{RunOutcome, find};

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
    let errs: Vec<(f64, ToolError)> = o
        .window
        .iter()
        .zip(xw)
        .map(|(a, b)| (a.t, tool_errors(a, b, (y0, x0))))
        .collect();
    let pts = |f: fn(&ToolError) -> f64| -> Vec<(f64, f64)> { errs.iter().map(|(t, te)| (*t, f(te) * 1e6)).collect() };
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
    /// No runs yet, for figures titled `title`.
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
        if estimates_dead_zone(o.theta_names) {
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
pub(super) struct Fig {
    pub stem: String,
    pub title: String,
    pub caption: String,
    pub panels: Vec<Panel>,
}

pub(super) fn compare_figures(outs: &[RunOutcome]) -> Vec<Fig> {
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

pub(super) fn scenario_figures(outs: &[TraceView]) -> Vec<Fig> {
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

/// The bars' headroom (see [`BarResult::headroom`]) as a chart: one point per bar, numbered
/// as in the table, green where it passes and red where it fails, the bar's bound at 0.
pub(super) fn headroom_figure(bars: &[BarResult]) -> Fig {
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

/// Draws `figs` into `dir`, in parallel; their PNG and SVG names, in order.
pub(super) fn draw(dir: &Path, figs: &[Fig]) -> Result<Vec<[String; 2]>, HarnessError> {
    use rayon::prelude::*;
    figs.par_iter()
        .map(|f| plots::figure(dir, &f.stem, &f.title, &f.panels))
        .collect()
}

/// The paths of the figure files [`draw`] wrote.
pub(super) fn written_files(dir: &Path, written: &[[String; 2]]) -> Vec<PathBuf> {
    written.iter().flat_map(|n| n.iter().map(|n| dir.join(n))).collect()
}
