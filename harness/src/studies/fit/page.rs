//! `fit.html`, in the style of the other reports: the parameters with their intervals and
//! starts, each recording's RMS before and after, the warnings, per recording the measured
//! and replayed positions overlaid with a zoom on a reversal and the residuals, the
//! correlation matrix as a picture, and the optimiser's trace.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::setup::Fit;
use super::solve::{FitOutcome, ReplayTrace};
use crate::error::HarnessError;
use crate::render::html::{Cell, Page, escape, meta_line};
use crate::render::output::write_atomic;
use crate::render::plots::{self, PALETTE, Panel, Series};

/// What an integer key's row says in place of an interval: the value chosen and those
/// screened (`chose 1 of 0, 1, 2`).
pub fn integer_choice(o: &FitOutcome, param: usize) -> String {
    let j = o.params[..param].iter().filter(|p| p.integer).count();
    let mut tried: Vec<f64> = o.screening.iter().filter_map(|s| s.values.get(j).copied()).collect();
    tried.sort_by(f64::total_cmp);
    tried.dedup();
    let chosen = o.params[param].value;
    if tried.len() < 2 {
        return format!("{chosen:.0}, its one value");
    }
    let list: Vec<String> = tried.iter().map(|v| format!("{v:.0}")).collect();
    format!("chose {chosen:.0} of {}, each screened", list.join(", "))
}

/// Writes `fit.html` (and its figures) into `out`; returns the files.
pub fn write_page(fit: &Fit, o: &FitOutcome, out: &Path) -> Result<Vec<PathBuf>, HarnessError> {
    let mut files = vec![];
    let mut page = Page::new();
    page.p(&format!(
        "The plant of {} fitted to {} recording(s), checked on {} held out: {} iterations, {} replays, {:.1} s; stop: {}.",
        fit.base_path.display(),
        fit.train.len(),
        fit.held_out.len(),
        o.iterations,
        o.rollouts,
        o.wall_s,
        o.stop.describe()
    ));
    page.h2("Parameters");
    let rows = param_rows(o);
    page.table(
        "params",
        "Each parameter: where it started (the base), the fitted value, its standard error and 95 % interval: the cluster-robust \
         (statistical) one from the Jacobian where the optimiser stopped and the Gauss-Newton step it left (remaining) in quadrature",
        &["key", "start", "fitted", "std. error", "statistical", "remaining", "95 % interval", "bounds", "inside"],
        &rows,
    );
    page.h2("Recordings");
    let rows: Vec<Vec<Cell>> = o
        .scores
        .iter()
        .map(|s| {
            vec![
                Cell::Text(s.name.clone()),
                Cell::Text(s.role.into()),
                Cell::Num(s.segments.to_string()),
                Cell::num(s.rms_before_um, 3),
                Cell::num(s.rms_after_um, 3),
                Cell::num(s.rms_after_starts_fitted_um, 3),
                Cell::num(s.rms_after_observed_um, 3),
            ]
        })
        .collect();
    page.table(
        "recordings",
        "Segment-replay RMS (µm): every segment from the state estimated from the recording, before (the base) and after (the fit); and after, each segment's start fitted to it with the parameters held (the plant's own error, not the estimate's); and after, each segment started from the state observed over the recording before it through the plant (a prediction: nothing of the segment is used)",
        &["recording", "role", "segments", "before (µm)", "after (µm)", "after, starts fitted (µm)", "after, observed (µm)"],
        &rows,
    );
    if !o.warnings.is_empty() {
        page.h2("Identifiability");
        let mut html = String::from("<ul>");
        for w in &o.warnings {
            let _ = write!(html, "<li>{}</li>", escape(&w.message));
        }
        html.push_str("</ul>\n");
        page.raw(&html);
    }
    page.h2("Replays");
    for (i, r) in o.replays.iter().enumerate() {
        let stem = format!("fit_{}_{}", r.role, r.name);
        plots::figure(out, &stem, &format!("{} ({})", r.name, r.role), &panels(r, i))?;
        page.figure(
            &out.join(format!("{stem}.png")),
            &r.name,
            "the replayed positions with the recorded ones dashed over them, a zoom on a reversal, and the residual of the \
             prediction: each segment replayed from the state observed before it (rms_after_observed_um)",
            &format!("{stem}.svg"),
        )?;
        files.extend([out.join(format!("{stem}.png")), out.join(format!("{stem}.svg"))]);
    }
    page.h2("Correlations");
    page.raw(&correlation_svg(&o.correlated, &o.correlation));
    page.h2("The optimiser");
    let trace: Vec<(f64, f64)> = o
        .trace
        .iter()
        .filter(|t| t.cost > 0.0)
        .map(|t| (t.iteration as f64, t.cost))
        .collect();
    let panel = Panel {
        title: "sum of squared residuals".into(),
        y_label: "cost (m²)".into(),
        series: vec![Series::line_markers("cost", trace, PALETTE[0])],
        x_label: Some("iteration".into()),
        log_y: true,
    };
    plots::figure(out, "fit_trace", "Levenberg-Marquardt", &[panel])?;
    page.figure(
        &out.join("fit_trace.png"),
        "trace",
        "the cost at each accepted iteration",
        "fit_trace.svg",
    )?;
    files.extend([out.join("fit_trace.png"), out.join("fit_trace.svg")]);
    let html = page.finish(
        &format!("Fit: {}", fit.file.name),
        &meta_line(crate::run::mcaplog::GIT_COMMIT),
    );
    let p = out.join("fit.html");
    write_atomic(&p, html.as_bytes())?;
    files.push(p);
    Ok(files)
}

/// The parameter table's rows: a continuous key's figures, an integer key's choice.
fn param_rows(o: &FitOutcome) -> Vec<Vec<Cell>> {
    o.params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p.integer {
                // No standard error: each value was tried, the best kept.
                let dash = || Cell::Num("—".into());
                return vec![
                    Cell::Text(p.key.clone()),
                    Cell::Num(format!("{:.0}", p.start)),
                    Cell::Num(format!("{:.0}", p.value)),
                    dash(),
                    dash(),
                    dash(),
                    Cell::Text(integer_choice(o, i)),
                    Cell::Text(format!("[{}, {}]", p.bounds[0], p.bounds[1])),
                    Cell::Text("chosen".into()),
                ];
            }
            vec![
                Cell::Text(p.key.clone()),
                Cell::Num(format!("{:.6}", p.start)),
                Cell::Num(format!("{:.6}", p.value)),
                Cell::Num(format!("{:.3e}", p.std_error)),
                Cell::Num(format!("{:.3e}", p.std_error_statistical)),
                Cell::Num(format!("{:+.3e}", p.remaining)),
                Cell::Text(format!("[{:.6}, {:.6}]", p.interval_95[0], p.interval_95[1])),
                Cell::Text(format!("[{}, {}]", p.bounds[0], p.bounds[1])),
                Cell::Pass(!p.on_bound),
            ]
        })
        .collect()
}

/// The recorded positions as the figures draw them: dashed, black, over the replay.
fn recorded(points: Vec<(f64, f64)>) -> Series {
    Series {
        dashed: true,
        ..Series::line("recorded", points, plots::RGBColor(0, 0, 0))
    }
}

/// Overlay, zoom on the first reversal of the recorded motion, residual.
fn panels(r: &ReplayTrace, i: usize) -> Vec<Panel> {
    let meas: Vec<(f64, f64)> = r.rows.iter().map(|&(t, m, _, _)| (t, m * 1e3)).collect();
    let sim: Vec<(f64, f64)> = r.rows.iter().map(|&(t, _, s, _)| (t, s * 1e3)).collect();
    // The residual of the score that judges the fit: each segment replayed from the state
    // observed before it (a prediction), not from the estimates, whose error the
    // segment's start carries into every tick.
    let res: Vec<(f64, f64)> = r
        .rows
        .iter()
        .zip(&r.observed)
        .map(|(&(t, m, _, _), o)| (t, (o - m) * 1e6))
        .collect();
    // A reversal: where the recorded position's 10 ms difference changes sign.
    let step = 50.min(meas.len().saturating_sub(1)).max(1);
    let rev = (2 * step..meas.len())
        .find(|&k| {
            let a = meas[k - step].1 - meas[k - 2 * step].1;
            let b = meas[k].1 - meas[k - step].1;
            a * b < 0.0 && a.abs() > 1e-4
        })
        .unwrap_or(meas.len() / 2);
    let t_rev = meas.get(rev).map_or(0.0, |p| p.0);
    let window =
        |v: &[(f64, f64)]| -> Vec<(f64, f64)> { v.iter().copied().filter(|p| (p.0 - t_rev).abs() <= 0.15).collect() };
    let c = PALETTE[(i + 1) % PALETTE.len()];
    let panel = |title: &str, y: &str, series: Vec<Series>| Panel {
        title: title.into(),
        y_label: y.into(),
        series,
        x_label: None,
        log_y: false,
    };
    vec![
        panel(
            "position",
            "x (mm)",
            // The replay first, the recording dashed over it: both show where they agree.
            vec![
                Series::line("replayed (fitted, from the estimated starts)", sim.clone(), c),
                recorded(meas.clone()),
            ],
        ),
        panel(
            &format!("zoom on a reversal at t = {t_rev:.3} s"),
            "x (mm)",
            vec![
                Series::line("replayed (fitted, from the estimated starts)", window(&sim), c),
                recorded(window(&meas)),
            ],
        ),
        panel(
            "residual of the prediction (rms_after_observed_um)",
            "prediction − recorded (µm)",
            vec![Series::line("observed − recorded", res, c)],
        ),
    ]
}

/// The correlation matrix as an SVG heat map (blue −1, white 0, red +1), values written in.
fn correlation_svg(keys: &[String], m: &[Vec<f64>]) -> String {
    let n = keys.len();
    let (cell, label) = (54.0, 260.0);
    let size = label + cell * n as f64;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">",
        w = size + 10.0,
        h = size + 10.0
    );
    for (i, k) in keys.iter().enumerate() {
        let y = label + cell * i as f64 + cell / 2.0;
        let _ = write!(
            s,
            "<text x=\"{}\" y=\"{y}\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
            label - 6.0,
            escape(k)
        );
        let x = label + cell * i as f64 + cell / 2.0;
        let _ = write!(
            s,
            "<text transform=\"translate({x},{}) rotate(-60)\" text-anchor=\"start\">{}</text>",
            label - 6.0,
            escape(k)
        );
        for (j, &v) in m[i].iter().enumerate() {
            let (r, g, b) = if !v.is_finite() {
                (200, 200, 200)
            } else if v >= 0.0 {
                (255, (255.0 * (1.0 - v)) as u8, (255.0 * (1.0 - v)) as u8)
            } else {
                ((255.0 * (1.0 + v)) as u8, (255.0 * (1.0 + v)) as u8, 255)
            };
            let _ = write!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"{cell}\" height=\"{cell}\" fill=\"rgb({r},{g},{b})\" stroke=\"#fff\"/><text x=\"{}\" y=\"{}\" text-anchor=\"middle\" dominant-baseline=\"middle\">{:.2}</text>",
                label + cell * j as f64,
                label + cell * i as f64,
                label + cell * j as f64 + cell / 2.0,
                label + cell * i as f64 + cell / 2.0,
                v
            );
        }
    }
    s.push_str("</svg>\n");
    s
}
