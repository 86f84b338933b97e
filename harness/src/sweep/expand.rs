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

use super::file::{Dist, SweepFile};
use super::keypath::set_path;
use crate::error::{HarnessError, Problem};
use crate::experiment::{Context, Experiment, Overrides};
use crate::metrics::Metric;
use crate::output::read_text;
use crate::scenario::{from_toml, is_file_name};

/// One row: its values (in the plan's `params` order), its controller, its experiment.
#[derive(Debug)]
pub struct PlannedRow {
    pub values: Vec<toml::Value>,
    pub controller: String,
    pub experiment: Arc<Experiment>,
}

/// A sweep ready to run: every row's experiment built and checked.
#[derive(Debug)]
pub struct Plan {
    pub file: SweepFile,
    pub path: PathBuf,
    pub base_path: PathBuf,
    /// SHA-256 of the sweep file's and the base scenario's text: shards of one sweep share it.
    pub sha256: String,
    pub params: Vec<String>,
    pub metric: Metric,
    pub plot_x: String,
    pub rows: Vec<PlannedRow>,
}

impl Plan {
    pub fn load(path: &Path, ctx: &Context) -> Result<Self, HarnessError> {
        let text = read_text(path)?;
        let file: SweepFile = from_toml(&text, path)?;
        let p = path;
        let rule = |key: &str, msg: String| HarnessError::rule(p, key, msg);
        if !is_file_name(&file.name) {
            return Err(rule(
                "name",
                format!("'{}' must be non-empty letters, digits, '_' or '-'", file.name),
            ));
        }
        let columns: Vec<&str> = Metric::SWEEP_COLUMNS.iter().map(|m| m.as_str()).collect();
        let metric = Metric::SWEEP_COLUMNS
            .into_iter()
            .find(|m| {
                m.as_str() == file.metric || (file.metric == "estimate_error_pct" && *m == Metric::EstimateErrorMaxPct)
            })
            .ok_or_else(|| {
                rule(
                    "metric",
                    format!("'{}' is not one of {}", file.metric, columns.join(", ")),
                )
            })?;
        let base_path = p.parent().unwrap_or(Path::new(".")).join(&file.base);
        let base_text =
            std::fs::read_to_string(&base_path).map_err(|e| rule("base", format!("{}: {e}", base_path.display())))?;
        let base = Experiment::parse(base_text.clone(), &base_path, ctx, &Overrides::default())?;
        // The base with every default filled in, so that a row can set one key of a table
        // the base file leaves out (dead_zone.m_r of a file without [dead_zone]).
        let base_table = toml::Table::try_from(&base.file)
            .map_err(|e| HarnessError::in_file(&base_path, "(top level)", Problem::Parse(e.to_string())))?;
        let all: Vec<String> = base.controllers.iter().map(|c| c.name.clone()).collect();
        let controllers = match &file.controllers {
            None => all.clone(),
            Some(list) => {
                if list.is_empty() {
                    return Err(rule("controllers", "an empty list runs nothing".into()));
                }
                for (i, c) in list.iter().enumerate() {
                    if !all.contains(c) {
                        return Err(rule(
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
            (Some(_), Some(_)) => return Err(rule("grid", "give [grid] or [random], not both".into())),
            (None, None) => return Err(rule("grid", "a sweep needs a [grid] or a [random] table".into())),
            (Some(g), None) => {
                if g.is_empty() {
                    return Err(rule("grid", "no parameters".into()));
                }
                for (k, vs) in g {
                    if vs.is_empty() {
                        return Err(rule(&format!("grid.\"{k}\""), "an empty list of values".into()));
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
                    return Err(rule(
                        "random",
                        "needs samples >= 1 and at least one entry in params".into(),
                    ));
                }
                let dists = r
                    .params
                    .iter()
                    .map(|(k, d)| d.check(p, &format!("random.params.\"{k}\"")))
                    .collect::<Result<Vec<Dist>, _>>()?;
                let params: Vec<String> = r.params.keys().cloned().collect();
                // One stream for the whole sweep, drawn in row order: row i's values do not
                // depend on which shard or thread runs it.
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
                (params, variants)
            }
        };
        let plot_x = file.plot_x.clone().unwrap_or_else(|| params[0].clone());
        if !params.contains(&plot_x) {
            return Err(rule(
                "plot_x",
                format!("'{plot_x}' is not a swept parameter ({})", params.join(", ")),
            ));
        }
        // Each row's scenario text, in order...
        let mut texts = Vec::with_capacity(variants.len() * controllers.len());
        for values in variants {
            for c in &controllers {
                let i = texts.len();
                let mut t = base_table.clone();
                let row_desc = params
                    .iter()
                    .zip(&values)
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                for (k, v) in params.iter().zip(&values) {
                    set_path(&mut t, k, v.clone()).map_err(|e| rule(&format!("row {i} ({row_desc}) {k}"), e))?;
                }
                t.insert("name".into(), toml::Value::String(format!("{}-{i}", file.name)));
                // The controller's entry as the row's values left it (a row may set
                // `controllers[0].params.k_s`), named as in the base.
                let j = all.iter().position(|n| n == c).expect("checked above");
                let mut entry = t
                    .get("controllers")
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.get(j))
                    .and_then(|v| v.as_table())
                    .cloned()
                    .ok_or_else(|| {
                        rule(
                            &format!("row {i}"),
                            "the row's values removed the base's [[controllers]] entries".into(),
                        )
                    })?;
                entry.insert("name".into(), toml::Value::String(c.clone()));
                t.insert(
                    "controllers".into(),
                    toml::Value::Array(vec![toml::Value::Table(entry)]),
                );
                let text = toml::to_string(&t).map_err(|e| rule("grid", e.to_string()))?;
                texts.push((values.clone(), c.clone(), row_desc, text));
            }
        }
        // ... and its experiment, built and checked in parallel before any run starts; the
        // first bad row in row order is the one reported.
        let built: Vec<Result<PlannedRow, HarnessError>> = texts
            .into_par_iter()
            .enumerate()
            .map(|(i, (values, controller, row_desc, text))| {
                let e = Experiment::parse(text, &base_path, ctx, &Overrides::default()).map_err(|e| {
                    HarnessError::in_file(p, format!("row {i} ({row_desc})"), Problem::Nested(Box::new(e)))
                })?;
                Ok(PlannedRow {
                    values,
                    controller,
                    experiment: Arc::new(e),
                })
            })
            .collect();
        let rows = built.into_iter().collect::<Result<Vec<_>, _>>()?;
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
