//! Figures as PNG and SVG (plotters): stacked panels of time series, each series decimated
//! to a min/max envelope of 1500 buckets so that peaks survive and drawing stays fast.
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary (the `dejavu` crate),
//! so PNGs need no system fonts. Each file is drawn under a temporary name and renamed into
//! place: a file that exists is complete.
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
pub use plotters::style::RGBColor;

use crate::error::HarnessError;

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend's label.
    pub label: String,
    /// Its points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Its colour.
    pub color: RGBColor,
    /// Drawn dashed (a truth, a bound).
    pub dashed: bool,
    /// Draw each point as a marker.
    pub markers: bool,
    /// Join the points with a line.
    pub line: bool,
    /// The points are the outline of a band (a min-max range), filled translucent.
    pub fill: bool,
}

impl Series {
    /// A solid line through `points` (decimated to the figure's resolution where there are more).
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label: label.into(),
            points: decimate(&points, 1500),
            color,
            dashed: false,
            markers: false,
            line: true,
            fill: false,
        }
    }

    /// A line through points each drawn as a marker (a sweep's values).
    pub fn line_markers(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            dashed: false,
            markers: true,
            line: true,
            fill: false,
        }
    }

    /// The band between `lo` and `hi` at each x (`(x, lo, hi)`, x ascending), filled.
    pub fn band(label: impl Into<String>, range: &[(f64, f64, f64)], color: RGBColor) -> Self {
        let mut points: Vec<(f64, f64)> = range.iter().map(|&(x, lo, _)| (x, lo)).collect();
        points.extend(range.iter().rev().map(|&(x, _, hi)| (x, hi)));
        Self {
            label: label.into(),
            points,
            color,
            dashed: false,
            markers: false,
            line: false,
            fill: true,
        }
    }

    /// Points without a line (kept as they are: a sweep's rows).
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            dashed: false,
            markers: true,
            line: false,
            fill: false,
        }
    }

    /// A horizontal reference line from `t0` to `t1` at `y` (for example a true value).
    pub fn level(label: impl Into<String>, t0: f64, t1: f64, y: f64, color: RGBColor) -> Self {
        Self {
            label: label.into(),
            points: vec![(t0, y), (t1, y)],
            color,
            dashed: true,
            markers: false,
            line: true,
            fill: false,
        }
    }
}

/// A panel: a title, a y-axis label, and its series.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The panel's title.
    pub title: String,
    /// Its y axis label.
    pub y_label: String,
    /// Its series.
    pub series: Vec<Series>,
    /// The x axis's label (default "t (s)").
    pub x_label: Option<String>,
    /// A logarithmic y axis (every value must be > 0; the others are left out).
    pub log_y: bool,
}

/// The colours of a figure's runs, in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];
/// The colour of a ground truth's dashed line.
pub const TRUTH: RGBColor = RGBColor(200, 0, 0);

/// Keeps the first and last point and, per bucket, the minimum and maximum (in time order).
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * buckets {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    if out.last() != points.last() {
        out.push(*points.last().unwrap());
    }
    out
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

fn bounds(panel: &Panel) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return (0.0, 1.0, -1.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    // A flat series (or one flat to rounding: a still axis's error of 1e-15 µm) gets a range
    // around its value, ±1 around 0, so that its tick labels are not all "0.0" and "-0.0".
    let scale = y0.abs().max(y1.abs());
    if y1 - y0 <= 1e-9 * scale.max(1.0) {
        let mid = 0.5 * (y0 + y1);
        let pad = if scale < 1e-9 { 1.0 } else { 0.5 * scale };
        return (x0, x1, mid - pad, mid + pad);
    }
    let pad = 0.05 * (y1 - y0);
    (x0, x1, y0 - pad, y1 + pad)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, panels: &[Panel]) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(e)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, p) in areas.iter().zip(panels) {
        // A log axis: the series' log10, its labels the values again.
        let logged;
        let p = if p.log_y {
            logged = Panel {
                series: p
                    .series
                    .iter()
                    .map(|s| Series {
                        points: s
                            .points
                            .iter()
                            .filter(|pt| pt.1 > 0.0)
                            .map(|&(x, y)| (x, y.log10()))
                            .collect(),
                        label: s.label.clone(),
                        ..*s
                    })
                    .collect(),
                ..p.clone()
            };
            &logged
        } else {
            p
        };
        let (x0, x1, y0, y1) = bounds(p);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 15))
            .margin(6)
            .margin_right(26)
            .x_label_area_size(28)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let log_label = |v: &f64| {
            let x = 10f64.powf(*v);
            if (1e-3..1e4).contains(&x.abs()) {
                format!("{x:.3}")
            } else {
                format!("{x:.1e}")
            }
        };
        let linear_label = |v: &f64| format!("{v}");
        let y_fmt: &dyn Fn(&f64) -> String = if p.log_y { &log_label } else { &linear_label };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(p.x_label.as_deref().unwrap_or("t (s)"))
            .y_desc(if p.log_y {
                format!("{} (log scale)", p.y_label)
            } else {
                p.y_label.clone()
            })
            .label_style(("sans-serif", 12))
            .light_line_style(RGBColor(235, 235, 235));
        if p.log_y {
            mesh.y_label_formatter(y_fmt);
        }
        // Small x values (a squareness in rad) as 1.0e-4, not a clipped 0.0001.
        let small_x = |v: &f64| if *v == 0.0 { "0".to_string() } else { format!("{v:.1e}") };
        if x1.abs().max(x0.abs()) < 1e-2 {
            mesh.x_label_formatter(&small_x);
        }
        mesh.draw().map_err(e)?;
        for s in &p.series {
            let style = ShapeStyle::from(&s.color).stroke_width(if s.dashed { 2 } else { 1 });
            let anno = if s.fill {
                let fill = s.color.mix(0.18).filled();
                chart
                    .draw_series(std::iter::once(Polygon::new(s.points.clone(), fill)))
                    .map_err(e)?
            } else if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
                    .map_err(e)?
            } else if s.line {
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), style))
                    .map_err(e)?
            } else {
                let fill = ShapeStyle::from(&s.color).filled();
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, fill)))
                    .map_err(e)?
            };
            if s.fill {
                let band = s.color.mix(0.18).filled();
                anno.label(s.label.as_str())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 18, y + 4)], band));
            } else {
                anno.label(s.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
            if s.markers && s.line {
                let fill = ShapeStyle::from(&s.color).filled();
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, fill)))
                    .map_err(e)?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

fn tmp_path(final_path: &Path) -> PathBuf {
    let name = final_path.file_name().unwrap().to_string_lossy();
    final_path.with_file_name(format!(".partial-{}-{name}", std::process::id()))
}

/// Writes `<stem>.png` and `<stem>.svg` in `dir`; returns the two file names.
pub fn figure(dir: &Path, stem: &str, title: &str, panels: &[Panel]) -> Result<[String; 2], HarnessError> {
    register_font();
    let height = (190 * panels.len() as u32).clamp(320, 1400) + 40;
    let size = (1100u32, height);
    let mut names = [String::new(), String::new()];
    for (i, ext) in ["png", "svg"].iter().enumerate() {
        let path = dir.join(format!("{stem}.{ext}"));
        let tmp = tmp_path(&path);
        let res = if *ext == "png" {
            draw(BitMapBackend::new(&tmp, size).into_drawing_area(), title, panels)
        } else {
            draw(SVGBackend::new(&tmp, size).into_drawing_area(), title, panels)
        };
        if let Err(msg) = res {
            let _ = std::fs::remove_file(&tmp);
            return Err(HarnessError::Write {
                path,
                err: std::io::Error::other(msg),
            });
        }
        std::fs::rename(&tmp, &path).map_err(|err| HarnessError::Write {
            path: path.clone(),
            err,
        })?;
        names[i] = format!("{stem}.{ext}");
    }
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_series_gets_a_readable_range() {
        let panel = |ys: &[f64]| Panel {
            title: String::new(),
            y_label: String::new(),
            series: vec![Series::line(
                "s",
                ys.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect(),
                TRUTH,
            )],
            x_label: None,
            log_y: false,
        };
        assert_eq!(bounds(&panel(&[0.0, 0.0])), (0.0, 1.0, -1.0, 1.0));
        // Flat to rounding, and flat at a value: a range around it.
        let (_, _, lo, hi) = bounds(&panel(&[1e-15, -1e-15]));
        assert!(lo <= -0.99 && hi >= 0.99);
        assert_eq!(bounds(&panel(&[2.0, 2.0])), (0.0, 1.0, 1.0, 3.0));
        // A series that moves keeps 5 % of its range either side.
        let (_, _, lo, hi) = bounds(&panel(&[0.0, 10.0]));
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| (i as f64, if i == 51_234 { 9.0 } else { (i as f64 * 0.01).sin() }))
            .collect();
        let d = decimate(&pts, 1000);
        assert!(d.len() <= 2002);
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.iter().any(|p| p.1 == 9.0));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
