//! A sweep's rows, fixed before anything runs: every combination of a `[grid]` (keys in
//! sorted order, the last varying fastest), or `[random]`'s samples drawn from one seeded
//! stream in row order, each with each controller of the set. Each row's scenario is the
//! base with its values set ([`super::keypath`]), parsed and checked as an [`Experiment`]
//! like any scenario file: a bad value stops the sweep naming the sweep file, the row and
//! the key.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use super::SweepRule;
use super::file::{Dist, SweepFile};
use super::keypath::set_path;
use crate::error::{HarnessError, Problem, Rule};
use crate::measure::metrics::Metric;
use crate::render::output::read_text;
use crate::setup::experiment::{Context, Experiment, Overrides};
use crate::setup::scenario::{from_toml, is_file_name};

/// One row: its values (in the plan's `params` order), its controller, its experiment.
#[derive(Debug)]
pub struct PlannedRow {
    /// Its values, in the plan's `params` order.
    pub values: Vec<toml::Value>,
    /// Its controller (a name in the base).
    pub controller: String,
    /// Its scenario, built and checked.
    pub experiment: Arc<Experiment>,
}

/// A sweep ready to run: every row's experiment built and checked.
#[derive(Debug)]
pub struct Plan {
    /// The sweep file as written.
    pub file: SweepFile,
    /// Where it was read.
    pub path: PathBuf,
    /// The base scenario.
    pub base_path: PathBuf,
    /// SHA-256 of the sweep file's and the base scenario's text: shards of one sweep share it.
    pub sha256: String,
    /// The swept keys, in order.
    pub params: Vec<String>,
    /// The plotted metric.
    pub metric: Metric,
    /// The plot's x key.
    pub plot_x: String,
    /// Every row, in order.
    pub rows: Vec<PlannedRow>,
}

impl Plan {
    /// Reads the sweep file at `path` and fixes its rows, each row's experiment built and
    /// checked (see the module comment).
    pub fn load(path: &Path, ctx: &Context) -> Result<Self, HarnessError> {
        let text = read_text(path)?;
        let file: SweepFile = from_toml(&text, path)?;
        let p = path;
        let rule = |key: &str, r: SweepRule| HarnessError::rule(p, key, r);
        if !is_file_name(&file.name) {
            return Err(HarnessError::rule(
                p,
                "name",
                Rule::BadName {
                    name: file.name.clone(),
                },
            ));
        }
        let metric = column(&file.metric).ok_or_else(|| {
            rule(
                "metric",
                SweepRule::NotAColumn {
                    name: file.metric.clone(),
                    columns: Metric::SWEEP_COLUMNS.iter().map(|m| m.as_str().to_string()).collect(),
                },
            )
        })?;
        let base_path = p.parent().unwrap_or(Path::new(".")).join(&file.base);
        let base_text = std::fs::read_to_string(&base_path).map_err(|e| {
            rule(
                "base",
                SweepRule::Base {
                    path: base_path.clone(),
                    message: e.to_string(),
                },
            )
        })?;
        let base = Experiment::parse(base_text.clone(), &base_path, ctx, &Overrides::default())?;
        let all: Vec<String> = base.controllers.iter().map(|c| c.name.clone()).collect();
        let controllers = controllers(&file, p, &base_path, &all)?;
        let (params, variants) = variants(&file, p)?;
        let plot_x = file.plot_x.clone().unwrap_or_else(|| params[0].clone());
        if !params.contains(&plot_x) {
            return Err(rule("plot_x", SweepRule::NotSwept { name: plot_x, params }));
        }
        let rows = Rows {
            sweep: p,
            name: &file.name,
            base: &base,
            base_path: &base_path,
            all: &all,
            params: &params,
        };
        let texts = rows.texts(variants, &controllers)?;
        let rows = rows.experiments(texts, ctx)?;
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
            metric,
            plot_x,
            rows,
        })
    }
}

/// The sweep's plotted metric: a column of the table (or the old `estimate_error_pct`).
fn column(name: &str) -> Option<Metric> {
    Metric::SWEEP_COLUMNS
        .into_iter()
        .find(|m| m.as_str() == name || (name == "estimate_error_pct" && *m == Metric::EstimateErrorMaxPct))
}

/// The controllers the rows run: the file's list (each one of the base's), or all of the
/// base's (`all`).
fn controllers(file: &SweepFile, p: &Path, base_path: &Path, all: &[String]) -> Result<Vec<String>, HarnessError> {
    let Some(list) = &file.controllers else {
        return Ok(all.to_vec());
    };
    if list.is_empty() {
        return Err(HarnessError::rule(p, "controllers", SweepRule::NoControllers));
    }
    for (i, c) in list.iter().enumerate() {
        if !all.contains(c) {
            return Err(HarnessError::rule(
                p,
                format!("controllers[{i}]"),
                SweepRule::NotInBase {
                    name: c.clone(),
                    base: base_path.to_path_buf(),
                    known: all.to_vec(),
                },
            ));
        }
    }
    Ok(list.clone())
}

/// The swept keys and every row's values: the grid's combinations (keys sorted, the last
/// fastest), or `[random]`'s samples from one stream drawn in row order, so that row i's
/// values do not depend on which shard or thread runs it.
fn variants(file: &SweepFile, p: &Path) -> Result<(Vec<String>, Vec<Vec<toml::Value>>), HarnessError> {
    let rule = |key: &str, r: SweepRule| HarnessError::rule(p, key, r);
    match (&file.grid, &file.random) {
        (Some(_), Some(_)) => Err(HarnessError::rule(
            p,
            "grid",
            Rule::Exclusive {
                one: "[grid]",
                other: "[random]",
            },
        )),
        (None, None) => Err(rule("grid", SweepRule::NoTable)),
        (Some(g), None) => {
            if g.is_empty() {
                return Err(rule("grid", SweepRule::NoParameters));
            }
            for (k, vs) in g {
                if vs.is_empty() {
                    return Err(rule(&format!("grid.\"{k}\""), SweepRule::NoValues));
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
            Ok((params, variants))
        }
        (None, Some(r)) => {
            if r.samples == 0 || r.params.is_empty() {
                return Err(rule("random", SweepRule::EmptyRandom));
            }
            let dists = r
                .params
                .iter()
                .map(|(k, d)| d.check(p, &format!("random.params.\"{k}\"")))
                .collect::<Result<Vec<Dist>, _>>()?;
            let params: Vec<String> = r.params.keys().cloned().collect();
            let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
            let variants = (0..r.samples)
                .map(|_| {
                    dists
                        .iter()
                        .map(|d| match d {
                            Dist::Uniform { min, max } => toml::Value::Float(if min == max {
                                *min
                            } else {
                                rng.random_range(*min..=*max)
                            }),
                            Dist::Integers { lo, hi } => toml::Value::Integer(rng.random_range(*lo..=*hi)),
                            Dist::Choice(c) => c[rng.random_range(0..c.len())].clone(),
                        })
                        .collect()
                })
                .collect();
            Ok((params, variants))
        }
    }
}

/// What every row's scenario is made from.
struct Rows<'a> {
    sweep: &'a Path,
    name: &'a str,
    base: &'a Experiment,
    base_path: &'a Path,
    /// The base's controllers, by name.
    all: &'a [String],
    params: &'a [String],
}

/// A row before its experiment: its values, controller, description and scenario text.
type RowText = (Vec<toml::Value>, String, String, String);

impl Rows<'_> {
    /// Each row's scenario text, in row order: the base (every default filled in, so that a
    /// row can set one key of a table the base file leaves out, dead_zone.m_r of a file
    /// without [dead_zone]) with the row's values set and only the row's controller.
    fn texts(&self, variants: Vec<Vec<toml::Value>>, controllers: &[String]) -> Result<Vec<RowText>, HarnessError> {
        let rule = |key: &str, r: SweepRule| HarnessError::rule(self.sweep, key, r);
        let base_table = toml::Table::try_from(&self.base.file)
            .map_err(|e| HarnessError::in_file(self.base_path, "(top level)", Problem::Parse(e.to_string())))?;
        let mut texts = Vec::with_capacity(variants.len() * controllers.len());
        for values in variants {
            for c in controllers {
                let i = texts.len();
                let mut t = base_table.clone();
                let row_desc = self
                    .params
                    .iter()
                    .zip(&values)
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                for (k, v) in self.params.iter().zip(&values) {
                    set_path(&mut t, k, v.clone()).map_err(|e| rule(&format!("row {i} ({row_desc}) {k}"), e.into()))?;
                }
                t.insert("name".into(), toml::Value::String(format!("{}-{i}", self.name)));
                // The controller's entry as the row's values left it (a row may set
                // `controllers[0].params.k_s`), named as in the base.
                let j = self.all.iter().position(|n| n == c).expect("checked above");
                let mut entry = t
                    .get("controllers")
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.get(j))
                    .and_then(|v| v.as_table())
                    .cloned()
                    .ok_or_else(|| rule(&format!("row {i}"), SweepRule::NoEntries))?;
                entry.insert("name".into(), toml::Value::String(c.clone()));
                t.insert(
                    "controllers".into(),
                    toml::Value::Array(vec![toml::Value::Table(entry)]),
                );
                let text = toml::to_string(&t).map_err(|e| rule("grid", SweepRule::Serialise(e.to_string())))?;
                texts.push((values.clone(), c.clone(), row_desc, text));
            }
        }
        Ok(texts)
    }

    /// Each row's experiment, built and checked in parallel before any run starts; the
    /// first bad row in row order is the one reported.
    fn experiments(&self, texts: Vec<RowText>, ctx: &Context) -> Result<Vec<PlannedRow>, HarnessError> {
        let built: Vec<Result<PlannedRow, HarnessError>> = texts
            .into_par_iter()
            .enumerate()
            .map(|(i, (values, controller, row_desc, text))| {
                let e = Experiment::parse(text, self.base_path, ctx, &Overrides::default()).map_err(|e| {
                    HarnessError::in_file(
                        self.sweep,
                        format!("row {i} ({row_desc})"),
                        Problem::Nested(Box::new(e)),
                    )
                })?;
                Ok(PlannedRow {
                    values,
                    controller,
                    experiment: Arc::new(e),
                })
            })
            .collect();
        built.into_iter().collect()
    }
}
