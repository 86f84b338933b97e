//! A sweep's rows kept on disk as they finish, so that an interrupted sweep (Ctrl-C, SIGTERM
//! from `scancel`, a time limit, a preemption) resumes where it stopped: `sweep --resume`.
//!
//! The folder `OUT/rows/` holds `plan.json` (what the rows belong to: the sweep's hash, its
//! row count, the model files' hashes and the suite's version) and one `row-NNNNNN.json` per
//! finished row, each written atomically the moment its run ends. Resuming reads the rows
//! whose plan matches and runs the others; a row read back is the row that was written (JSON
//! keeps every f64 exactly), so the resumed table equals the uninterrupted one byte for byte.
//! A plan that differs (an edited sweep, base scenario or model, another suite version) is an
//! error naming `plan.json`: nothing is mixed.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::SweepRule;
use super::expand::Plan;
use super::table::Row;
use crate::error::{HarnessError, Rule};
use crate::render::output::{read_text, to_json, write_atomic};

/// What a sweep's checkpointed rows belong to.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanId {
    /// The sweep's name.
    pub sweep: String,
    /// The sweep file's and base scenario's hash (as sweep.json's `sweep_sha256`).
    pub sweep_sha256: String,
    /// The plan's rows.
    pub rows_total: usize,
    /// SHA-256 over the model files the rows run (each row's, sorted, without repeats).
    pub models_sha256: String,
    /// The suite's version.
    pub suite_version: String,
}

impl PlanId {
    /// The identity of `plan`.
    pub fn of(plan: &Plan) -> Self {
        let mut models: Vec<&str> = plan.rows.iter().map(|r| r.experiment.model_sha256.as_str()).collect();
        models.sort_unstable();
        models.dedup();
        let mut h = Sha256::new();
        for m in models {
            h.update(m.as_bytes());
            h.update(b"\n");
        }
        Self {
            sweep: plan.file.name.clone(),
            sweep_sha256: plan.sha256.clone(),
            rows_total: plan.rows.len(),
            models_sha256: h.finalize().iter().map(|b| format!("{b:02x}")).collect(),
            suite_version: crate::SUITE_VERSION.to_string(),
        }
    }
}

/// The rows folder of a sweep's output folder.
#[derive(Debug)]
pub struct Checkpoint {
    dir: PathBuf,
}

impl Checkpoint {
    /// `out/rows/` for `plan`: a fresh one (any earlier rows removed), or with `resume` the
    /// existing one, whose `plan.json` must be `plan`'s.
    pub fn open(out: &Path, plan: &Plan, resume: bool) -> Result<Self, HarnessError> {
        let dir = out.join("rows");
        let id = PlanId::of(plan);
        let plan_file = dir.join("plan.json");
        let write_err = |path: &Path, err: std::io::Error| HarnessError::Write {
            path: path.to_path_buf(),
            err,
        };
        if resume && plan_file.is_file() {
            let text = read_text(&plan_file)?;
            let old: PlanId = serde_json::from_str(&text).map_err(|e| {
                HarnessError::rule(
                    &plan_file,
                    "(json)",
                    Rule::NotJson {
                        what: "a sweep's plan",
                        message: e.to_string(),
                    },
                )
            })?;
            if old != id {
                return Err(HarnessError::rule(
                    &plan_file,
                    "plan",
                    SweepRule::OtherPlan {
                        kept: Box::new(old),
                        this: Box::new(id),
                    },
                ));
            }
            return Ok(Self { dir });
        }
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| write_err(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| write_err(&dir, e))?;
        write_atomic(&plan_file, to_json(&plan_file, &id)?.as_bytes())?;
        Ok(Self { dir })
    }

    fn row_file(&self, i: usize) -> PathBuf {
        self.dir.join(format!("row-{i:06}.json"))
    }

    /// Keeps a finished row (atomically: a row file that exists is whole).
    pub fn save(&self, row: &Row) -> Result<(), HarnessError> {
        let path = self.row_file(row.row);
        write_atomic(&path, to_json(&path, row)?.as_bytes())
    }

    /// The rows kept so far, by row number (a file that does not read as a row is an error
    /// naming it).
    pub fn done(&self) -> Result<BTreeMap<usize, Row>, HarnessError> {
        let mut rows = BTreeMap::new();
        let entries = std::fs::read_dir(&self.dir).map_err(|err| HarnessError::Read {
            path: self.dir.clone(),
            err,
        })?;
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if !(name.starts_with("row-") && name.ends_with(".json")) {
                continue;
            }
            let path = e.path();
            let row: Row = serde_json::from_str(&read_text(&path)?).map_err(|err| {
                HarnessError::rule(
                    &path,
                    "(json)",
                    Rule::NotJson {
                        what: "a sweep row",
                        message: err.to_string(),
                    },
                )
            })?;
            rows.insert(row.row, row);
        }
        Ok(rows)
    }
}
