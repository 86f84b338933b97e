//! Columns of a CSV with a header, by name: what a table reference
//! (`trajectory = { kind = "table", file, columns }`) and a fit's recordings are read from.
//! Blank lines and lines starting with `#` are skipped; every cell read must be a finite
//! number, and an error names the file's line (1: the header) and the column.
use std::path::Path;
use std::sync::Arc;

use rust_ctrl::reference::{Table, TableSamples, Trajectory};

use crate::error::HarnessError;

/// Why a CSV cannot be read into the columns asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CsvError {
    /// No header.
    #[error("an empty file: a CSV needs a header and rows")]
    Empty,
    /// A column the caller names is not in the header.
    #[error("no column '{column}' (the file has: {have})")]
    MissingColumn {
        /// The name asked for.
        column: String,
        /// The header's names.
        have: String,
    },
    /// A cell that is not a finite number.
    #[error("row {row}, column '{column}': '{text}' is not a finite number")]
    NotANumber {
        /// The file's line.
        row: usize,
        /// The column.
        column: String,
        /// The cell.
        text: String,
    },
    /// A table's samples refused (too few, uneven).
    #[error("{0}")]
    Samples(String),
}

/// The rows of `text`'s columns `names`, each with its line in the file.
pub fn read_columns(text: &str, names: &[&str]) -> Result<Vec<(usize, Vec<f64>)>, CsvError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().ok_or(CsvError::Empty)?;
    let have: Vec<&str> = header.split(',').map(|c| c.trim().trim_matches('"')).collect();
    let index = names
        .iter()
        .map(|n| {
            have.iter().position(|h| h == n).ok_or_else(|| CsvError::MissingColumn {
                column: n.to_string(),
                have: have.join(", "),
            })
        })
        .collect::<Result<Vec<usize>, _>>()?;
    let mut out = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let row = index
            .iter()
            .zip(names)
            .map(|(&c, n)| {
                let text = cells.get(c).copied().unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| CsvError::NotANumber {
                        row: i + 1,
                        column: n.to_string(),
                        text: text.into(),
                    })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        out.push((i + 1, row));
    }
    Ok(out)
}

/// Reads the samples of `traj` if it is a table (its file relative to the scenario at
/// `path`); errors name the scenario's `key` (`trajectory`, `x_axis.trajectory`).
pub(crate) fn load(traj: &mut Trajectory, path: &Path, key: &str) -> Result<(), HarnessError> {
    let Trajectory::Table(Table { file, columns, samples }) = traj else {
        return Ok(());
    };
    let csv = path.parent().unwrap_or(Path::new(".")).join(&*file);
    let text = std::fs::read_to_string(&csv).map_err(|err| HarnessError::Read { path: csv.clone(), err })?;
    let bad = |e: CsvError| HarnessError::rule(path, format!("{key}.file ({})", csv.display()), e);
    let rows = read_columns(&text, &[&columns.t, &columns.position]).map_err(bad)?;
    let t: Vec<f64> = rows.iter().map(|r| r.1[0]).collect();
    let x: Vec<f64> = rows.iter().map(|r| r.1[1]).collect();
    let s = TableSamples::new(&t, &x).map_err(|e| bad(CsvError::Samples(e.to_string())))?;
    *samples = Some(Arc::new(s));
    Ok(())
}
