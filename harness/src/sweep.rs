//! Parameter sweeps: one base scenario, varied over a grid or a seeded random sample, each
//! variant run with each controller of a set; one row per (variant, controller).
//!
//! ```toml
//! name = "squareness"
//! base = "../cross_squareness.toml"     # the scenario every row starts from
//! metric = "induced_x_rms_um"           # plotted against `plot_x` (default: the first parameter)
//! controllers = ["C3"]                  # a subset of the base's controllers (default: all)
//! [grid]                                # every combination, the last key varying fastest
//! "mechanisms.squareness" = [0.0, 25e-6, 50e-6, 100e-6]
//! "sensor.seed" = [0, 1]
//! # or, instead of [grid]:
//! [random]
//! samples = 20
//! seed = 7
//! params = { "payloads[0].mass" = { min = 0.0, max = 5.0 }, "sensor.seed" = { integers = [0, 99] },
//!            "trajectory.kind" = { choice = ["sinusoids"] } }
//! ```
//!
//! A parameter is any key of the scenario file, written as a path: `dead_zone.m_r`,
//! `mechanisms.yaw.stiffness`, `payloads[0].mass`, `controllers[0].params.k_s` (tables and array entries the base lacks
//! are created; the base's defaults are filled in first). Each row's scenario is the base with its values set, parsed and checked
//! like any scenario file before anything runs: a bad value stops the sweep with an error
//! naming the sweep file, the row and the key (exit 2). A row whose run diverges is
//! recorded with its status and the sweep goes on.
//!
//! **Determinism.** The rows (and every random value) are fixed before any run starts, from
//! the file alone; each run is deterministic by itself. So a row comes out the same on one
//! core, two, or in any shard: `--shard I/N` runs rows `I−1, I−1+N, …` (round robin, which
//! spreads a sweep's slow corner over the shards) and `merge` joins the shards' tables into
//! the table of the unsplit sweep, byte for byte. Wall-clock times are not in the table.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::HarnessError;
use crate::plots::{self, PALETTE, Panel, Series};
use crate::report::write_atomic;
use crate::runner::{self, RunOutcome};
use crate::scenario::{Scenario, from_toml};

/// A distribution of one random parameter: `{ min, max }` (uniform real),
/// `{ integers = [lo, hi] }` (uniform integer, both ends included) or `{ choice = [...] }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dist {
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub integers: Option<[i64; 2]>,
    pub choice: Option<Vec<toml::Value>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Random {
    pub samples: usize,
    #[serde(default)]
    pub seed: u64,
    pub params: BTreeMap<String, Dist>,
}

/// A sweep file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub name: String,
    /// The base scenario, relative to the sweep file.
    pub base: String,
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The parameter on the plot's x axis (default: the first parameter).
    #[serde(default)]
    pub plot_x: Option<String>,
    /// The controllers (names in the base scenario) each variant runs with; default: all.
    #[serde(default)]
    pub controllers: Option<Vec<String>>,
    #[serde(default)]
    pub grid: Option<BTreeMap<String, Vec<toml::Value>>>,
    #[serde(default)]
    pub random: Option<Random>,
}

fn default_metric() -> String {
    "rms_um".into()
}

/// The metrics of a row, in table order.
pub const METRICS: [&str; 13] = [
    "rms_um",
    "max_um",
    "rms_measured_um",
    "max_measured_um",
    "estimate_error_max_pct",
    "x_rms_um",
    "tool_x_rms_um",
    "tool_y_rms_um",
    "induced_x_rms_um",
    "induced_y_rms_um",
    "estimate_induced_x_rms_um",
    "estimate_induced_y_rms_um",
    "contour_rms_um",
];

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub row: usize,
    pub controller: String,
    /// The swept parameters' values, by key.
    pub params: BTreeMap<String, serde_json::Value>,
    /// "ok", or what stopped the run (for example a divergence).
    pub status: String,
    /// The metrics of [`METRICS`], by name (`null` where a run has no such figure).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Estimates whose truth lay outside the Ω the row ran with.
    pub truth_outside_omega: Vec<String>,
}

/// A sweep's table (sweep.json).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub sweep: String,
    pub sweep_file: String,
    pub base: String,
    /// SHA-256 of the sweep file's and the base scenario's text: shards of one sweep share it.
    pub sweep_sha256: String,
    pub params: Vec<String>,
    pub metric: String,
    pub plot_x: String,
    pub rows_total: usize,
    /// `"I/N"` for one shard's part, `null` for a whole sweep (run unsplit or merged).
    pub shard: Option<String>,
    pub rows: Vec<Row>,
}

/// A shard `I/N` (1 ≤ I ≤ N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("'{s}': expected I/N with 1 <= I <= N, for example 1/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    pub fn contains(&self, row: usize) -> bool {
        row % self.count == self.index - 1
    }
}

/// A sweep ready to run: every row's scenario parsed and checked.
#[derive(Debug)]
pub struct Plan {
    pub file: SweepFile,
    pub path: PathBuf,
    pub base_path: PathBuf,
    pub sha256: String,
    pub params: Vec<String>,
    pub plot_x: String,
    /// Per row: its values (in `params` order), its controller, its scenario.
    pub rows: Vec<(Vec<toml::Value>, String, Scenario)>,
}

fn key_error(path: &Path, key: &str, msg: impl std::fmt::Display) -> HarnessError {
    HarnessError::Scenario {
        path: path.to_path_buf(),
        key: key.to_string(),
        msg: msg.to_string(),
    }
}

enum Seg {
    Key(String),
    Index(usize),
}

/// `a.b[0].c` → segments.
fn parse_key(key: &str) -> Option<Vec<Seg>> {
    let mut out = vec![];
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        out.push(Seg::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            if !rest.starts_with('[') {
                return None;
            }
            out.push(Seg::Index(rest[1..close].parse().ok()?));
            rest = &rest[close + 1..];
        }
    }
    Some(out)
}

/// Sets `key` (a path) in `table` to `value`, creating missing tables and array entries.
fn set_path(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segs = parse_key(key)
        .ok_or_else(|| format!("'{key}' is not a key path (for example dead_zone.m_r or payloads[0].mass)"))?;
    let mut cur = &mut *table;
    let mut i = 0;
    loop {
        let Seg::Key(k) = &segs[i] else {
            unreachable!("paths start with a key")
        };
        let last = i + 1 == segs.len();
        if last {
            cur.insert(k.clone(), value);
            return Ok(());
        }
        let mut slot = cur.entry(k.clone()).or_insert_with(|| match segs[i + 1] {
            Seg::Index(_) => toml::Value::Array(vec![]),
            Seg::Key(_) => toml::Value::Table(toml::Table::new()),
        });
        i += 1;
        while let Seg::Index(ix) = segs[i] {
            let arr = slot
                .as_array_mut()
                .ok_or_else(|| format!("'{key}': the base's value before [{ix}] is not an array"))?;
            if ix == arr.len() {
                arr.push(toml::Value::Table(toml::Table::new()));
            }
            let n = arr.len();
            slot = arr
                .get_mut(ix)
                .ok_or_else(|| format!("'{key}': index {ix} is past the end (the base has {n} entries)"))?;
            if i + 1 == segs.len() {
                *slot = value;
                return Ok(());
            }
            i += 1;
        }
        cur = slot.as_table_mut().ok_or_else(|| {
            format!(
                "'{key}': the base's value before '.{}' is not a table",
                match &segs[i] {
                    Seg::Key(k) => k.as_str(),
                    Seg::Index(_) => "",
                }
            )
        })?;
    }
}

fn to_json(v: &toml::Value) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

impl Plan {
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|err| HarnessError::Io {
            path: path.to_path_buf(),
            err,
        })?;
        let file: SweepFile = from_toml(&text, path)?;
        let p = path;
        if file.name.is_empty()
            || !file
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(key_error(
                p,
                "name",
                format!("'{}' must be non-empty letters, digits, '_' or '-'", file.name),
            ));
        }
        if !METRICS.contains(&file.metric.as_str()) {
            return Err(key_error(
                p,
                "metric",
                format!("'{}' is not one of {}", file.metric, METRICS.join(", ")),
            ));
        }
        let base_path = p.parent().unwrap_or(Path::new(".")).join(&file.base);
        let base_text = std::fs::read_to_string(&base_path)
            .map_err(|e| key_error(p, "base", format!("{}: {e}", base_path.display())))?;
        let base = Scenario::parse(&base_text, &base_path)?;
        // The base with every default filled in, so that a row can set one key of a table
        // the base file leaves out (dead_zone.m_r of a file without [dead_zone]).
        let base_table = toml::Table::try_from(&base.file).map_err(|e| key_error(&base_path, "(top level)", e))?;
        let all: Vec<String> = (0..base.file.controllers.len())
            .map(|i| base.controller_name(i))
            .collect();
        let controllers = match &file.controllers {
            None => all.clone(),
            Some(list) => {
                if list.is_empty() {
                    return Err(key_error(p, "controllers", "an empty list runs nothing"));
                }
                for (i, c) in list.iter().enumerate() {
                    if !all.contains(c) {
                        return Err(key_error(
                            p,
                            &format!("controllers[{i}]"),
                            format!(
                                "'{c}' is not a controller of {} ({})",
                                base_path.display(),
                                all.join(", ")
                            ),
                        ));
                    }
                }
                list.clone()
            }
        };
        let (params, variants) = match (&file.grid, &file.random) {
            (Some(_), Some(_)) => return Err(key_error(p, "grid", "give [grid] or [random], not both")),
            (None, None) => return Err(key_error(p, "grid", "a sweep needs a [grid] or a [random] table")),
            (Some(g), None) => {
                if g.is_empty() {
                    return Err(key_error(p, "grid", "no parameters"));
                }
                for (k, vs) in g {
                    if vs.is_empty() {
                        return Err(key_error(p, &format!("grid.\"{k}\""), "an empty list of values"));
                    }
                }
                let params: Vec<String> = g.keys().cloned().collect();
                let mut variants: Vec<Vec<toml::Value>> = vec![vec![]];
                for k in &params {
                    variants = variants
                        .into_iter()
                        .flat_map(|v| g[k].iter().map(move |x| [v.clone(), vec![x.clone()]].concat()))
                        .collect();
                }
                (params, variants)
            }
            (None, Some(r)) => {
                if r.samples == 0 || r.params.is_empty() {
                    return Err(key_error(
                        p,
                        "random",
                        "needs samples >= 1 and at least one entry in params",
                    ));
                }
                for (k, d) in &r.params {
                    let forms = [
                        d.min.is_some() || d.max.is_some(),
                        d.integers.is_some(),
                        d.choice.is_some(),
                    ];
                    let key = format!("random.params.\"{k}\"");
                    if forms.iter().filter(|f| **f).count() != 1 {
                        return Err(key_error(
                            p,
                            &key,
                            "give exactly one of { min, max }, { integers = [lo, hi] }, { choice = [...] }",
                        ));
                    }
                    if forms[0] {
                        match (d.min, d.max) {
                            (Some(a), Some(b)) if a.is_finite() && b.is_finite() && a <= b => {}
                            _ => {
                                return Err(key_error(
                                    p,
                                    &key,
                                    format!("min = {:?}, max = {:?}: need finite min <= max", d.min, d.max),
                                ));
                            }
                        }
                    }
                    if let Some([a, b]) = d.integers
                        && a > b
                    {
                        return Err(key_error(p, &key, format!("integers = [{a}, {b}]: need lo <= hi")));
                    }
                    if d.choice.as_ref().is_some_and(|c| c.is_empty()) {
                        return Err(key_error(p, &key, "an empty choice"));
                    }
                }
                let params: Vec<String> = r.params.keys().cloned().collect();
                // One stream for the whole sweep, drawn in row order: row i's values do not
                // depend on which shard or thread runs it.
                let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
                let variants = (0..r.samples)
                    .map(|_| {
                        params
                            .iter()
                            .map(|k| {
                                let d = &r.params[k];
                                if let (Some(a), Some(b)) = (d.min, d.max) {
                                    toml::Value::Float(if a == b { a } else { rng.random_range(a..=b) })
                                } else if let Some([a, b]) = d.integers {
                                    toml::Value::Integer(rng.random_range(a..=b))
                                } else {
                                    let c = d.choice.as_ref().unwrap();
                                    c[rng.random_range(0..c.len())].clone()
                                }
                            })
                            .collect()
                    })
                    .collect();
                (params, variants)
            }
        };
        let plot_x = file.plot_x.clone().unwrap_or_else(|| params[0].clone());
        if !params.contains(&plot_x) {
            return Err(key_error(
                p,
                "plot_x",
                format!("'{plot_x}' is not a swept parameter ({})", params.join(", ")),
            ));
        }
        let mut rows = Vec::with_capacity(variants.len() * controllers.len());
        for values in variants {
            for c in &controllers {
                let i = rows.len();
                let mut t = base_table.clone();
                let row_desc = params
                    .iter()
                    .zip(&values)
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                for (k, v) in params.iter().zip(&values) {
                    set_path(&mut t, k, v.clone())
                        .map_err(|e| key_error(p, &format!("row {i} ({row_desc}) {k}"), e))?;
                }
                t.insert("name".into(), toml::Value::String(format!("{}-{i}", file.name)));
                // The controller's entry as the row's values left it (a row may set
                // `controllers[0].params.k_s`), named as in the base.
                let j = (0..base.file.controllers.len())
                    .find(|j| &base.controller_name(*j) == c)
                    .unwrap();
                let mut entry = t
                    .get("controllers")
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.get(j))
                    .and_then(|v| v.as_table())
                    .cloned()
                    .ok_or_else(|| {
                        key_error(
                            p,
                            &format!("row {i}"),
                            "the row's values removed the base's [[controllers]] entries",
                        )
                    })?;
                entry.insert("name".into(), toml::Value::String(c.clone()));
                t.insert(
                    "controllers".into(),
                    toml::Value::Array(vec![toml::Value::Table(entry)]),
                );
                let text = toml::to_string(&t).map_err(|e| key_error(p, "grid", e))?;
                let s = Scenario::parse(&text, &base_path)
                    .map_err(|e| key_error(p, &format!("row {i} ({row_desc})"), e))?;
                rows.push((values.clone(), c.clone(), s));
            }
        }
        // Every row's model and loop are checked before any run starts.
        rows.par_iter()
            .enumerate()
            .try_for_each(|(i, (_, _, s))| -> Result<(), HarnessError> {
                let err = |e: HarnessError| key_error(p, &format!("row {i}"), e);
                let g = s.gantry(None).map_err(err)?;
                s.validate_loop(&g).map_err(err)?;
                s.controller(0).map_err(err)?;
                s.x_controller().map_err(err)?;
                Ok(())
            })?;
        let sha = Sha256::digest(format!("{text}\u{0}{base_text}").as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(Self {
            file,
            path: path.to_path_buf(),
            base_path,
            sha256: sha,
            params,
            plot_x,
            rows,
        })
    }

    /// Runs the rows of `shard` (all without one) in parallel on rayon's pool, with a
    /// progress bar and ETA on stderr when it is a terminal (`progress`).
    pub fn run(&self, shard: Option<Shard>, progress: bool) -> Result<Table, HarnessError> {
        let todo: Vec<usize> = (0..self.rows.len())
            .filter(|i| shard.is_none_or(|s| s.contains(*i)))
            .collect();
        let bar = if progress {
            ProgressBar::new(todo.len() as u64)
        } else {
            ProgressBar::with_draw_target(Some(todo.len() as u64), ProgressDrawTarget::hidden())
        };
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:36}] {pos}/{len} rows, {elapsed} elapsed, ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(self.file.name.clone());
        let rows: Result<Vec<Row>, HarnessError> = todo
            .par_iter()
            .map(|&i| {
                let r = self.run_row(i);
                bar.inc(1);
                r
            })
            .collect();
        bar.finish_and_clear();
        Ok(self.table(rows?, shard))
    }

    fn run_row(&self, i: usize) -> Result<Row, HarnessError> {
        let (values, controller, s) = &self.rows[i];
        let params = self
            .params
            .iter()
            .zip(values)
            .map(|(k, v)| (k.clone(), to_json(v)))
            .collect();
        let mut row = Row {
            row: i,
            controller: controller.clone(),
            params,
            status: "ok".into(),
            metrics: BTreeMap::new(),
            truth_outside_omega: vec![],
        };
        match runner::run_all(std::slice::from_ref(s), None, &|_| {}) {
            Ok(mut outs) => {
                let o = outs.remove(0);
                row.metrics = metrics_of(&o);
                row.truth_outside_omega = o.truth_outside_omega;
            }
            Err(e @ HarnessError::Interrupted { .. }) => return Err(e),
            Err(e) => {
                row.status = e.to_string();
                row.metrics = METRICS.iter().map(|m| (m.to_string(), None)).collect();
            }
        }
        Ok(row)
    }

    fn table(&self, rows: Vec<Row>, shard: Option<Shard>) -> Table {
        Table {
            sweep: self.file.name.clone(),
            sweep_file: self.path.display().to_string(),
            base: self.base_path.display().to_string(),
            sweep_sha256: self.sha256.clone(),
            params: self.params.clone(),
            metric: self.file.metric.clone(),
            plot_x: self.plot_x.clone(),
            rows_total: self.rows.len(),
            shard: shard.map(|s| format!("{}/{}", s.index, s.count)),
            rows,
        }
    }
}

/// The metrics of one run (µm, %), by name.
fn metrics_of(o: &RunOutcome) -> BTreeMap<String, Option<f64>> {
    let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
    let est = crate::report::worst_estimate_error(o);
    let c = o.cross.as_ref();
    let vals = [
        Some(t.rms),
        Some(t.max),
        Some(m.rms),
        Some(m.max),
        est,
        c.map(|c| c.x.rms),
        c.map(|c| c.tool_x.rms),
        c.map(|c| c.tool_y.rms),
        c.map(|c| c.induced_x.rms),
        c.map(|c| c.induced_y.rms),
        c.map(|c| c.estimate.induced_x.rms),
        c.map(|c| c.estimate.induced_y.rms),
        c.map(|c| c.contour.rms),
    ];
    METRICS.iter().zip(vals).map(|(k, v)| (k.to_string(), v)).collect()
}

/// Joins the parts of one sweep (each a shard's sweep.json) into the unsplit sweep's table.
pub fn merge(parts: &[PathBuf]) -> Result<Table, HarnessError> {
    let mut tables = vec![];
    for p in parts {
        let file = if p.is_dir() { p.join("sweep.json") } else { p.clone() };
        let text = std::fs::read_to_string(&file).map_err(|err| HarnessError::Io {
            path: file.clone(),
            err,
        })?;
        let t: Table =
            serde_json::from_str(&text).map_err(|e| key_error(&file, "(json)", format!("not a sweep table: {e}")))?;
        tables.push((file, t));
    }
    let Some((first_path, first)) = tables.first() else {
        return Err(HarnessError::setting(
            "merge",
            "no parts",
            "give the shards' sweep.json files or folders",
        ));
    };
    let mut rows: BTreeMap<usize, Row> = BTreeMap::new();
    for (path, t) in &tables {
        if t.sweep_sha256 != first.sweep_sha256 || t.rows_total != first.rows_total || t.params != first.params {
            return Err(key_error(
                path,
                "sweep_sha256",
                format!(
                    "a part of another sweep (or of another version of it) than {}",
                    first_path.display()
                ),
            ));
        }
        for r in &t.rows {
            if rows.insert(r.row, r.clone()).is_some() {
                return Err(key_error(path, "rows", format!("row {} is in two parts", r.row)));
            }
        }
    }
    let missing: Vec<usize> = (0..first.rows_total).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(8).map(|i| i.to_string()).collect();
        return Err(HarnessError::setting(
            "merge",
            format!("{} of {} rows missing", missing.len(), first.rows_total),
            format!(
                "no part has rows {}{}",
                shown.join(", "),
                if missing.len() > 8 { ", …" } else { "" }
            ),
        ));
    }
    Ok(Table {
        shard: None,
        rows: rows.into_values().collect(),
        ..first.clone()
    })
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
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let mut head = vec!["row".to_string(), "controller".into()];
        head.extend(self.params.iter().cloned());
        head.push("status".into());
        head.extend(METRICS.iter().map(|m| m.to_string()));
        head.push("truth_outside_omega".into());
        let _ = writeln!(s, "{}", head.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(","));
        for r in &self.rows {
            let mut f = vec![r.row.to_string(), csv_field(&r.controller)];
            f.extend(
                self.params
                    .iter()
                    .map(|k| csv_field(&r.params.get(k).map(json_scalar).unwrap_or_default())),
            );
            f.push(csv_field(&r.status));
            f.extend(METRICS.iter().map(|m| {
                r.metrics
                    .get(*m)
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
        let others: Vec<&String> = self.params.iter().filter(|k| **k != self.plot_x).collect();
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
        for r in self.rows.iter().filter(|r| r.status == "ok") {
            let x = r.params.get(&self.plot_x).and_then(|v| v.as_f64());
            let y = r.metrics.get(&self.metric).copied().flatten();
            if let (Some(x), Some(y)) = (x, y) {
                groups.entry(group_of(r, with_others)).or_default().push((x, y));
            }
        }
        let series = groups
            .into_iter()
            .enumerate()
            .map(|(i, (label, mut pts))| {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                if scatter {
                    Series::points(label, pts, PALETTE[i % 6])
                } else {
                    Series::line(label, pts, PALETTE[i % 6])
                }
            })
            .collect();
        let panel = Panel {
            title: format!("{} against {}", self.metric, self.plot_x),
            y_label: self.metric.clone(),
            series,
            x_label: Some(self.plot_x.clone()),
        };
        plots::figure(
            dir,
            &format!("sweep_{}", self.metric),
            &format!("sweep {}: {} rows", self.sweep, self.rows.len()),
            &[panel],
        )
    }

    /// Writes sweep.json and sweep.csv (and, for a whole sweep, the plot) into `dir`;
    /// the JSON last, so a folder with sweep.json holds a complete part.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, HarnessError> {
        let mut files = vec![];
        if self.shard.is_none() {
            for f in self.plot(dir)? {
                files.push(dir.join(f));
            }
        }
        write_atomic(&dir.join("sweep.csv"), self.csv().as_bytes())?;
        files.push(dir.join("sweep.csv"));
        let json = serde_json::to_string_pretty(self).map_err(|e| HarnessError::Output {
            path: dir.join("sweep.json"),
            msg: e.to_string(),
        })?;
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
            let st = if r.status == "ok" {
                "ok".to_string()
            } else {
                r.status.chars().take(60).collect()
            };
            let _ = writeln!(s, "{:>5}  {:<8}{vals}  {m}  {st}", r.row, r.controller);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> toml::Table {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn key_paths_set_tables_and_array_entries() {
        let mut t = table("[dead_zone]\nm_r = 0.9\n[[payloads]]\ncarriage = \"y\"\nmass = 5.0\n");
        set_path(&mut t, "dead_zone.m_r", toml::Value::Float(0.95)).unwrap();
        set_path(&mut t, "payloads[0].mass", toml::Value::Float(2.5)).unwrap();
        set_path(&mut t, "payloads[1].mass", toml::Value::Float(1.0)).unwrap();
        set_path(&mut t, "mechanisms.yaw.stiffness", toml::Value::Float(1e6)).unwrap();
        set_path(
            &mut t,
            "payloads[0].offset",
            toml::Value::Array(vec![toml::Value::Float(0.0); 3]),
        )
        .unwrap();
        assert_eq!(t["dead_zone"]["m_r"].as_float(), Some(0.95));
        assert_eq!(t["payloads"][0]["mass"].as_float(), Some(2.5));
        assert_eq!(t["payloads"][0]["carriage"].as_str(), Some("y"));
        assert_eq!(t["payloads"][1]["mass"].as_float(), Some(1.0));
        assert_eq!(t["mechanisms"]["yaw"]["stiffness"].as_float(), Some(1e6));
        // A whole array entry, and nested indices.
        let mut t = table("x = [[1, 2], [3]]\n");
        set_path(&mut t, "x[0][1]", toml::Value::Integer(9)).unwrap();
        set_path(&mut t, "x[1]", toml::Value::Integer(7)).unwrap();
        assert_eq!(t["x"][0][1].as_integer(), Some(9));
        assert_eq!(t["x"][1].as_integer(), Some(7));
    }

    #[test]
    fn bad_key_paths_say_why() {
        let mut t = table("[[payloads]]\nmass = 5.0\nname = \"p\"\n");
        assert!(
            set_path(&mut t, "payloads[3].mass", toml::Value::Float(1.0))
                .unwrap_err()
                .contains("past the end")
        );
        assert!(
            set_path(&mut t, "payloads[0].name.first", toml::Value::Float(1.0))
                .unwrap_err()
                .contains("not a table")
        );
        assert!(
            set_path(&mut t, "payloads[0].mass[0]", toml::Value::Float(1.0))
                .unwrap_err()
                .contains("not an array")
        );
        for bad in ["", "a..b", "a[x]", "a[0", "a]0[", "a-b"] {
            assert!(set_path(&mut t, bad, toml::Value::Float(1.0)).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn shards_partition_the_rows() {
        let s: Vec<Shard> = (1..=3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for row in 0..20 {
            assert_eq!(s.iter().filter(|sh| sh.contains(row)).count(), 1);
        }
        for bad in ["3/2", "0/4", "1/0", "a/b", "1", "1/2/3", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
