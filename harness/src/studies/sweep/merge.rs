//! `merge`: the parts of a sharded sweep (each a shard's sweep.json, or its folder) joined
//! into the table of the unsplit sweep, byte for byte; it refuses parts of different sweeps
//! (or versions of one), parts made with other model files or another suite version, a row
//! given twice, and missing rows, naming them and the shards to rerun.
use std::collections::BTreeMap;
use std::path::PathBuf;

use super::SweepRule;
use super::table::{Row, Table};
use crate::error::{HarnessError, Rule, SettingError};
use crate::render::output::read_text;

/// Joins the parts of one sweep (each a shard's sweep.json) into the unsplit sweep's table.
pub fn merge(parts: &[PathBuf]) -> Result<Table, HarnessError> {
    let mut tables = vec![];
    for p in parts {
        let file = if p.is_dir() { p.join("sweep.json") } else { p.clone() };
        let rows = p.join("rows");
        if p.is_dir() && !file.exists() && rows.join("plan.json").is_file() {
            // A part whose run was cut short (scancel, a time limit): its finished rows are
            // kept; say how to complete it.
            let kept = std::fs::read_dir(&rows)
                .map(|r| {
                    r.flatten()
                        .filter(|e| e.file_name().to_string_lossy().starts_with("row-"))
                        .count()
                })
                .unwrap_or(0);
            return Err(HarnessError::rule(
                p,
                "sweep.json",
                SweepRule::Unfinished {
                    kept,
                    rows: rows.clone(),
                    part: p.to_path_buf(),
                },
            ));
        }
        let text = read_text(&file)?;
        let t: Table = serde_json::from_str(&text).map_err(|e| {
            HarnessError::rule(
                &file,
                "(json)",
                Rule::NotJson {
                    what: "a sweep table",
                    message: e.to_string(),
                },
            )
        })?;
        tables.push((file, t));
    }
    let Some((first_path, first)) = tables.first() else {
        return Err(SettingError::new("merge", "no parts", "give the shards' sweep.json files or folders").into());
    };
    let mut rows: BTreeMap<usize, Row> = BTreeMap::new();
    for (path, t) in &tables {
        if t.sweep_sha256 != first.sweep_sha256 || t.rows_total != first.rows_total || t.params != first.params {
            return Err(HarnessError::rule(
                path,
                "sweep_sha256",
                SweepRule::OtherSweep {
                    first: first_path.clone(),
                },
            ));
        }
        for (key, mine, theirs, what) in [
            (
                "models_sha256",
                &t.models_sha256,
                &first.models_sha256,
                "other model files",
            ),
            (
                "suite_version",
                &t.suite_version,
                &first.suite_version,
                "another suite version",
            ),
        ] {
            if mine != theirs {
                return Err(HarnessError::rule(
                    path,
                    key,
                    SweepRule::OtherMaking {
                        what,
                        mine: mine.clone(),
                        first: first_path.clone(),
                        theirs: theirs.clone(),
                    },
                ));
            }
        }
        for r in &t.rows {
            if rows.insert(r.row, r.clone()).is_some() {
                return Err(HarnessError::rule(path, "rows", SweepRule::RowTwice { row: r.row }));
            }
        }
    }
    check_complete(&tables, &rows, first.rows_total)?;
    Ok(Table {
        shard: None,
        rows: rows.into_values().collect(),
        ..first.clone()
    })
}

/// Refuses a merge with missing rows (`rows_total` of them in the sweep), naming them and,
/// where the parts say how many shards there were, the shards to rerun.
fn check_complete(
    tables: &[(PathBuf, Table)],
    rows: &BTreeMap<usize, Row>,
    rows_total: usize,
) -> Result<(), HarnessError> {
    let missing: Vec<usize> = (0..rows_total).filter(|i| !rows.contains_key(i)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let shown: Vec<String> = missing.iter().take(8).map(|i| i.to_string()).collect();
    // The shards that own the missing rows (round robin: row r is in shard r mod N + 1),
    // where the parts say how many there were.
    let count = tables
        .iter()
        .find_map(|(_, t)| t.shard.as_deref()?.parse::<super::run::Shard>().ok())
        .map(|s| s.count);
    let rerun = count.map_or_else(String::new, |n| {
        let mut shards: Vec<usize> = missing.iter().map(|r| r % n + 1).collect();
        shards.dedup();
        shards.sort_unstable();
        shards.dedup();
        let list: Vec<String> = shards.iter().map(|i| format!("{i}/{n}")).collect();
        format!(
            "; rerun shard {} (with --resume into its folder, if it was cut short)",
            list.join(", ")
        )
    });
    Err(SettingError::new(
        "merge",
        format!("{} of {} rows missing", missing.len(), rows_total),
        format!(
            "no part has rows {}{}{rerun}",
            shown.join(", "),
            if missing.len() > 8 { ", …" } else { "" }
        ),
    )
    .into())
}
