//! Running a sweep's rows: in parallel on the given pool, each row one run with its own
//! controller, a diverged run recorded in its row's status. `--shard I/N` runs rows
//! `I−1, I−1+N, …` (round robin, which spreads a sweep's slow corner over the shards).
use std::collections::BTreeMap;

use super::expand::Plan;
use super::table::{Row, Status, Table};
use crate::error::HarnessError;
use crate::measure::metrics::Metric;
use crate::run::runner::{self, RunOptions};

/// A shard `I/N` (1 ≤ I ≤ N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This part, from 1.
    pub index: usize,
    /// How many parts.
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
    /// Whether row `row` is in this shard (round robin).
    pub fn contains(&self, row: usize) -> bool {
        row % self.count == self.index - 1
    }
}

fn to_json(v: &toml::Value) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

impl Plan {
    /// The row numbers `shard` runs (all without one).
    pub fn rows_of(&self, shard: Option<Shard>) -> Vec<usize> {
        (0..self.rows.len())
            .filter(|i| shard.is_none_or(|s| s.contains(*i)))
            .collect()
    }

    /// Runs the rows of `shard` (all without one) on the pool of `opts`; `on_row` is
    /// called with each finished row, from the thread that ran it.
    pub fn run(
        &self,
        shard: Option<Shard>,
        opts: &RunOptions,
        on_row: &(dyn Fn(&Row) + Sync),
    ) -> Result<Table, HarnessError> {
        self.run_from(shard, opts, on_row, BTreeMap::new())
    }

    /// As [`Plan::run`], with the rows of `done` (finished earlier, read from a
    /// [`super::checkpoint::Checkpoint`]) taken as they are and only the others run; `on_row`
    /// sees the newly run rows. An error of `on_row` (a checkpoint that cannot be written)
    /// stops the sweep.
    pub fn run_from(
        &self,
        shard: Option<Shard>,
        opts: &RunOptions,
        on_row: &(dyn Fn(&Row) + Sync),
        mut done: BTreeMap<usize, Row>,
    ) -> Result<Table, HarnessError> {
        let mine = self.rows_of(shard);
        done.retain(|i, _| mine.contains(i));
        let todo: Vec<usize> = mine.into_iter().filter(|i| !done.contains_key(i)).collect();
        let inner = opts.nested();
        let rows = runner::map(opts, &todo, |&i| {
            let r = self.run_row(i, &inner)?;
            on_row(&r);
            Ok(r)
        })
        .into_iter()
        .collect::<Result<Vec<Row>, HarnessError>>()?;
        done.extend(rows.into_iter().map(|r| (r.row, r)));
        Ok(self.table(done.into_values().collect(), shard))
    }

    fn run_row(&self, i: usize, opts: &RunOptions) -> Result<Row, HarnessError> {
        let planned = &self.rows[i];
        let params = self
            .params
            .iter()
            .zip(&planned.values)
            .map(|(k, v)| (k.clone(), to_json(v)))
            .collect();
        let mut row = Row {
            row: i,
            controller: planned.controller.clone(),
            params,
            status: Status::Ok,
            metrics: BTreeMap::new(),
            truth_outside_omega: vec![],
        };
        match runner::run_one(&planned.experiment, 0, opts) {
            Ok(o) => {
                row.metrics = Metric::SWEEP_COLUMNS
                    .iter()
                    .map(|m| (m.to_string(), o.metric(*m)))
                    .collect();
                row.truth_outside_omega = o.plan().truth_outside_omega.clone();
            }
            Err(e @ HarnessError::Interrupted { .. }) => return Err(e),
            // A worker stopped by the signal: the row is not done (`--resume` reruns it).
            Err(HarnessError::RunFailed(f)) if f.status.by_signal() => {
                return Err(HarnessError::Interrupted {
                    step: f.step.unwrap_or(0),
                    t: f.t.unwrap_or(0.0),
                });
            }
            Err(e) => {
                row.status = Status::Failed(e.to_string());
                row.metrics = Metric::SWEEP_COLUMNS.iter().map(|m| (m.to_string(), None)).collect();
            }
        }
        Ok(row)
    }

    /// The table of `rows`. Its paths are canonical (absolute, links resolved), so that a
    /// sweep named `scenarios/sweeps/x.toml` in one shard and `/abs/…/x.toml` in another (or
    /// unsplit) writes the same sweep.json.
    fn table(&self, rows: Vec<Row>, shard: Option<Shard>) -> Table {
        let id = super::checkpoint::PlanId::of(self);
        let canonical = |p: &std::path::Path| {
            std::fs::canonicalize(p)
                .unwrap_or_else(|_| p.to_path_buf())
                .display()
                .to_string()
        };
        Table {
            sweep: self.file.name.clone(),
            sweep_file: canonical(&self.path),
            base: canonical(&self.base_path),
            sweep_sha256: self.sha256.clone(),
            models_sha256: id.models_sha256,
            suite_version: id.suite_version,
            params: self.params.clone(),
            metric: self.metric.to_string(),
            plot_x: self.plot_x.clone(),
            rows_total: self.rows.len(),
            shard: shard.map(|s| format!("{}/{}", s.index, s.count)),
            rows,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
