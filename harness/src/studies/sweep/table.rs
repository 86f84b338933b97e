//! A sweep's table: one [`Row`] per (variant, controller), as `sweep.json` (the whole
//! table, rows in order, every figure exact) and `sweep.csv` (one line per row), the plot
//! of the chosen metric, the page `sweep.html`, and a short text view. Wall-clock times are not in the table, so a
//! row is the same however it was run.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::HarnessError;
use crate::measure::metrics::Metric;
use crate::render::output::{to_json, write_atomic};
use crate::render::plots::{self, PALETTE, Panel, Series};

/// How a row's run ended: `"ok"` in the files, or the error that stopped it (a divergence).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// The run ended.
    Ok,
    /// What stopped it.
    Failed(String),
}

impl Status {
    /// Whether the run ended.
    pub fn is_ok(&self) -> bool {
        *self == Status::Ok
    }

    /// `ok`, or the message.
    pub fn as_str(&self) -> &str {
        match self {
            Status::Ok => "ok",
            Status::Failed(e) => e,
        }
    }
}

impl Serialize for Status {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Status {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Ok(if s == "ok" { Status::Ok } else { Status::Failed(s) })
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Its number in the plan (row order).
    pub row: usize,
    /// Its controller.
    pub controller: String,
    /// The swept parameters' values, by key.
    pub params: BTreeMap<String, serde_json::Value>,
    /// "ok", or what stopped the run (for example a divergence).
    pub status: Status,
    /// The metrics of [`Metric::SWEEP_COLUMNS`], by name (`null` where a run has no such figure).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Estimates whose truth lay outside the Ω the row ran with.
    pub truth_outside_omega: Vec<String>,
}

/// A sweep's table (sweep.json).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// The sweep's name.
    pub sweep: String,
    /// The sweep file.
    pub sweep_file: String,
    /// The base scenario.
    pub base: String,
    /// SHA-256 of the sweep file's and the base scenario's text: shards of one sweep share it.
    pub sweep_sha256: String,
    /// SHA-256 over the model files the rows ran (see [`super::checkpoint::PlanId`]), and the
    /// suite's version: `merge` joins only parts that agree on both. Empty in a table written
    /// before they were recorded, which therefore merges only with its own kind.
    #[serde(default)]
    pub models_sha256: String,
    /// The suite's version, which `merge` also checks.
    #[serde(default)]
    pub suite_version: String,
    /// The swept keys, in order.
    pub params: Vec<String>,
    /// The plotted metric.
    pub metric: String,
    /// The plot's x key.
    pub plot_x: String,
    /// The plan's rows, in every shard.
    pub rows_total: usize,
    /// `"I/N"` for one shard's part, `null` for a whole sweep (run unsplit or merged).
    pub shard: Option<String>,
    /// This table's rows, in row order.
    pub rows: Vec<Row>,
}

/// A metric's axis label with its unit: `rms_um` → `‖e‖₂ (µm)`.
fn metric_label(metric: &str) -> String {
    let named = match metric {
        "rms_um" => "‖e‖₂ (µm)",
        "max_um" => "‖e‖∞ (µm)",
        "rms_measured_um" => "‖e‖₂ measured (µm)",
        "max_measured_um" => "‖e‖∞ measured (µm)",
        "estimate_error_max_pct" => "worst estimate error (%)",
        _ => "",
    };
    if !named.is_empty() {
        named.to_string()
    } else if let Some(stem) = metric.strip_suffix("_um") {
        format!("{stem} (µm)")
    } else if let Some(stem) = metric.strip_suffix("_pct") {
        format!("{stem} (%)")
    } else {
        metric.to_string()
    }
}

/// A swept key's axis label with its unit, where the key's last part names one the
/// scenario format documents (`payloads[0].mass` → `payloads[0].mass (kg)`).
fn key_label(key: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    let unit = match last {
        "mass" => "kg",
        "squareness" | "yaw" => "rad",
        "stiffness" => "N/m",
        "damping" => "N·s/m",
        "noise_std" | "pitch" | "resolution" => "m",
        "ts" | "duration" | "metric_period" => "s",
        "frequency_hz" | "velocity_cutoff_hz" | "cutoff_hz" => "Hz",
        "b_r" | "b_l" => "V",
        "m_r" | "m_l" => "1",
        "amplitude" if key.contains("cogging") || key.contains("cutting") => "N",
        _ => "",
    };
    if unit.is_empty() {
        key.to_string()
    } else {
        format!("{key} ({unit})")
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn json_scalar(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Table {
    /// The table as CSV: a header, then a row per run (its number, controller, values,
    /// status, every metric column, the truths outside Ω).
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let mut head = vec!["row".to_string(), "controller".into()];
        head.extend(self.params.iter().cloned());
        head.push("status".into());
        head.extend(Metric::SWEEP_COLUMNS.iter().map(|m| m.to_string()));
        head.push("truth_outside_omega".into());
        let _ = writeln!(s, "{}", head.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(","));
        for r in &self.rows {
            let mut f = vec![r.row.to_string(), csv_field(&r.controller)];
            f.extend(
                self.params
                    .iter()
                    .map(|k| csv_field(&r.params.get(k).map(json_scalar).unwrap_or_default())),
            );
            f.push(csv_field(r.status.as_str()));
            f.extend(Metric::SWEEP_COLUMNS.iter().map(|m| {
                r.metrics
                    .get(m.as_str())
                    .copied()
                    .flatten()
                    .map(|v| v.to_string())
                    .unwrap_or_default()
            }));
            f.push(csv_field(&r.truth_outside_omega.join("; ")));
            let _ = writeln!(s, "{}", f.join(","));
        }
        s
    }

    /// The chosen metric against `plot_x`: one line per controller (and per value of the
    /// other parameters, while there are at most 6 such groups; points otherwise).
    pub fn plot(&self, dir: &Path) -> Result<[String; 2], HarnessError> {
        // Seeds (a key ending in `seed`) are repeats, not a parameter: one line per group
        // through the mean over them, their min-max as a band.
        let others: Vec<&String> = self
            .params
            .iter()
            .filter(|k| **k != self.plot_x && !k.ends_with("seed"))
            // A key with one value for every row says nothing about a line.
            .filter(|k| {
                let mut vals = self.rows.iter().map(|r| r.params.get(*k).map(json_scalar));
                let first = vals.next().flatten();
                vals.any(|v| v != first)
            })
            .collect();
        let group_of = |r: &Row, with_others: bool| {
            let mut g = r.controller.clone();
            if with_others {
                for k in &others {
                    let _ = write!(g, ", {k} = {}", r.params.get(*k).map(json_scalar).unwrap_or_default());
                }
            }
            g
        };
        let n_groups = |w| {
            self.rows
                .iter()
                .map(|r| group_of(r, w))
                .collect::<std::collections::BTreeSet<_>>()
                .len()
        };
        let with_others = !others.is_empty() && n_groups(true) <= 6;
        let scatter = !with_others && !others.is_empty();
        let mut groups: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for r in self.rows.iter().filter(|r| r.status.is_ok()) {
            let x = r.params.get(&self.plot_x).and_then(|v| v.as_f64());
            let y = r.metrics.get(&self.metric).copied().flatten();
            if let (Some(x), Some(y)) = (x, y) {
                groups.entry(group_of(r, with_others)).or_default().push((x, y));
            }
        }
        let all: Vec<f64> = groups.values().flatten().map(|p| p.1).collect();
        let (lo, hi) = all
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        // A log axis where the values span more than a decade (and are all positive): the
        // cogging sweep's C2/C3 crossing sits an order of magnitude below C1.
        let log_y = lo > 0.0 && hi / lo > 10.0;
        let mut series = vec![];
        for (i, (label, mut pts)) in groups.into_iter().enumerate() {
            let color = PALETTE[i % 6];
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if scatter {
                series.push(Series::points(label, pts, color));
                continue;
            }
            // (x, mean, min, max) over the repeats at each x.
            let mut at: Vec<(f64, f64, f64, f64, usize)> = vec![];
            for (x, y) in pts {
                match at.last_mut() {
                    Some(last) if last.0 == x => {
                        last.1 += y;
                        last.2 = last.2.min(y);
                        last.3 = last.3.max(y);
                        last.4 += 1;
                    }
                    _ => at.push((x, y, y, y, 1)),
                }
            }
            if at.iter().any(|a| a.4 > 1) {
                let range: Vec<(f64, f64, f64)> = at.iter().map(|a| (a.0, a.2, a.3)).collect();
                series.push(Series::band(format!("{label}: min-max over seeds"), &range, color));
                let mean = at.iter().map(|a| (a.0, a.1 / a.4 as f64)).collect();
                series.push(Series::line_markers(format!("{label}: mean"), mean, color));
            } else {
                series.push(Series::line_markers(
                    label,
                    at.iter().map(|a| (a.0, a.1)).collect(),
                    color,
                ));
            }
        }
        let panel = Panel {
            title: format!("{} against {}", self.metric, self.plot_x),
            y_label: metric_label(&self.metric),
            series,
            x_label: Some(key_label(&self.plot_x)),
            log_y,
        };
        plots::figure(
            dir,
            &format!("sweep_{}", self.metric),
            &format!("sweep {}: {} rows", self.sweep, self.rows.len()),
            &[panel],
        )
    }

    /// sweep.html: what was swept, the plot (embedded), every row with its parameters, status
    /// (failed rows in red) and every metric some row has, the sweep file and the base
    /// scenario, and the text view; self-contained ([`crate::render::html`]). `figure` is the plot's
    /// PNG and SVG names in `dir`.
    pub fn page(&self, dir: &Path, figure: &[String; 2]) -> Result<String, HarnessError> {
        use crate::render::html::{Cell, Page};
        let mut page = Page::new();
        let failed = self.rows.iter().filter(|r| !r.status.is_ok()).count();
        page.p(&format!(
            "{} rows ({} parameter(s) × controllers) over the base scenario {}; metric {} against {}; {}.",
            self.rows.len(),
            self.params.len(),
            self.base,
            self.metric,
            self.plot_x,
            if failed == 0 {
                "every row finished".to_string()
            } else {
                format!("{failed} row(s) did not finish")
            }
        ));
        page.h2("Plot");
        page.figure(
            &dir.join(&figure[0]),
            &format!("{} against {}", self.metric, self.plot_x),
            &format!(
                "{} against {}: one line per controller (and value of the other swept keys), the seeds as a mean with their min-max band",
                metric_label(&self.metric),
                key_label(&self.plot_x)
            ),
            &figure[1],
        )?;
        // The chosen metric first, then every other one some row has.
        let mut metrics: Vec<&str> = vec![self.metric.as_str()];
        metrics.extend(
            Metric::SWEEP_COLUMNS
                .iter()
                .map(|m| m.as_str())
                .filter(|m| *m != self.metric)
                .filter(|m| self.rows.iter().any(|r| r.metrics.get(*m).copied().flatten().is_some())),
        );
        let mut header: Vec<String> = vec!["row".into(), "controller".into()];
        header.extend(self.params.iter().map(|k| key_label(k)));
        header.push("status".into());
        header.extend(metrics.iter().map(|m| metric_label(m)));
        header.push("truth outside Ω".into());
        let rows: Vec<Vec<Cell>> = self
            .rows
            .iter()
            .map(|r| {
                let mut row = vec![Cell::Num(r.row.to_string()), Cell::Text(r.controller.clone())];
                row.extend(self.params.iter().map(|k| {
                    let v = r.params.get(k);
                    let text = v.map(json_scalar).unwrap_or_default();
                    if v.is_some_and(|v| v.is_number()) {
                        Cell::Num(text)
                    } else {
                        Cell::Text(text)
                    }
                }));
                row.push(if r.status.is_ok() {
                    Cell::Text("ok".into())
                } else {
                    Cell::Failed(r.status.as_str().to_string())
                });
                row.extend(
                    metrics
                        .iter()
                        .map(|m| Cell::opt(r.metrics.get(*m).copied().flatten(), 4)),
                );
                row.push(Cell::Text(r.truth_outside_omega.join(", ")));
                row
            })
            .collect();
        page.h2("Rows");
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        page.table("sweep", "Every row; – where a run has no such figure", &header, &rows);
        page.h2("The sweep file and its base scenario");
        for path in [&self.sweep_file, &self.base] {
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| format!("(not readable now: {e})"));
            page.details_pre(path, &text);
        }
        page.details_pre("The console's summary", &self.summary());
        page.raw("<p>Every figure, exact: <a href=\"sweep.json\">sweep.json</a> and <a href=\"sweep.csv\">sweep.csv</a>.</p>\n");
        Ok(page.finish(
            &format!("sweep {}", self.sweep),
            &crate::render::html::meta_line(crate::run::mcaplog::GIT_COMMIT),
        ))
    }

    /// Writes sweep.json and sweep.csv (and, for a whole sweep, the plot and sweep.html)
    /// into `dir`; the JSON last, so a folder with sweep.json holds a complete part.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, HarnessError> {
        let mut files = vec![];
        if self.shard.is_none() {
            let figure = self.plot(dir)?;
            for f in &figure {
                files.push(dir.join(f));
            }
            write_atomic(&dir.join("sweep.html"), self.page(dir, &figure)?.as_bytes())?;
            files.push(dir.join("sweep.html"));
        }
        write_atomic(&dir.join("sweep.csv"), self.csv().as_bytes())?;
        files.push(dir.join("sweep.csv"));
        let json = to_json(&dir.join("sweep.json"), self)?;
        write_atomic(&dir.join("sweep.json"), format!("{json}\n").as_bytes())?;
        files.push(dir.join("sweep.json"));
        Ok(files)
    }

    /// A short text view: the swept values and the chosen metric per row.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:>5}  {:<8}{}  {:>14}  status",
            "row",
            "ctrl",
            self.params.iter().map(|k| format!("{k:>24}")).collect::<String>(),
            self.metric
        );
        for r in &self.rows {
            let vals: String = self
                .params
                .iter()
                .map(|k| format!("{:>24}", r.params.get(k).map(json_scalar).unwrap_or_default()))
                .collect();
            let m = r
                .metrics
                .get(&self.metric)
                .copied()
                .flatten()
                .map(|v| format!("{v:>14.4}"))
                .unwrap_or(format!("{:>14}", "-"));
            let st = if r.status.is_ok() {
                "ok".to_string()
            } else {
                r.status.as_str().chars().take(60).collect()
            };
            let _ = writeln!(s, "{:>5}  {:<8}{vals}  {m}  {st}", r.row, r.controller);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_labels_carry_units() {
        assert_eq!(metric_label("rms_um"), "‖e‖₂ (µm)");
        assert_eq!(metric_label("tool_x_rms_um"), "tool_x_rms (µm)");
        assert_eq!(key_label("payloads[0].mass"), "payloads[0].mass (kg)");
        assert_eq!(key_label("effects.cogging.amplitude"), "effects.cogging.amplitude (N)");
        assert_eq!(key_label("mechanisms.squareness"), "mechanisms.squareness (rad)");
        assert_eq!(key_label("sensor.seed"), "sensor.seed");
    }
}
