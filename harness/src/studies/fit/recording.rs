//! A recording of a stage, read and checked: a CSV with a header, or an MCAP log the suite
//! wrote (`q` its encoder, `v` its controller's output). Each row is one control period of
//! the base scenario: a recording must be evenly sampled at Ts, without gaps, numbers in
//! every row, at least one segment long, and its positions inside the axis's travel (a
//! recording in mm read as m leaves it). Each of these is refused naming the file, the row
//! or the column, and the fix.
use std::path::{Path, PathBuf};

use super::file::{RecordingEntry, unit_factor};
use crate::error::HarnessError;

/// One recording, in SI units, one row per control period.
#[derive(Clone, Debug)]
pub struct Recording {
    /// Its name in the outputs: the file's stem.
    pub name: String,
    /// Where it was read.
    pub path: PathBuf,
    /// The scenario's tick of its first row (its time, offset, over Ts).
    pub first_tick: usize,
    /// The period its rows were checked against (s): the base's Ts.
    pub ts: f64,
    /// The command (V) of each row.
    pub commands: Vec<f64>,
    /// The encoder's position (m) of each row.
    pub positions: Vec<f64>,
}

/// Why a recording is refused; each says what to do.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RecordingRule {
    /// A column the fit file names is not in the recording.
    #[error("no column '{column}' for {role} (the file has: {have}); map it with columns.{role} = \"…\"")]
    MissingColumn {
        /// The column's name.
        column: String,
        /// What it is for (`t`, `command`, `position`).
        role: &'static str,
        /// The columns there are.
        have: String,
    },
    /// A cell that is not a finite number.
    #[error(
        "row {row}, column '{column}': '{text}' is not a finite number; remove or fill the row (the fit needs every period)"
    )]
    NotANumber {
        /// The file's line (1: the header).
        row: usize,
        /// The column.
        column: String,
        /// What the cell holds.
        text: String,
    },
    /// A period other than the scenario's Ts.
    #[error(
        "row {row}: t = {t} s after {prev} s is not one period Ts = {ts} s later; resample the recording at Ts or set the base's control.ts to its period"
    )]
    NotEven {
        /// The file's line.
        row: usize,
        /// Its time (s).
        t: f64,
        /// The row before's (s).
        prev: f64,
        /// The scenario's period (s).
        ts: f64,
    },
    /// A gap of more than one period.
    #[error(
        "a gap of {gap} s (from t = {prev} s) before row {row}; split the recording where it has gaps, one file each"
    )]
    Gap {
        /// The file's line after the gap.
        row: usize,
        /// The gap (s).
        gap: f64,
        /// The time before it (s).
        prev: f64,
    },
    /// Fewer rows than one segment and its pre-roll.
    #[error(
        "{rows} rows, but one segment of {segment} s with its pre-roll needs {needed}; record longer or shorten [replay] segment"
    )]
    TooShort {
        /// Rows read.
        rows: usize,
        /// Rows needed.
        needed: usize,
        /// The segment (s).
        segment: f64,
    },
    /// A position outside the travel.
    #[error(
        "row {row}: position {x} m is outside the travel [{lo}, {hi}] m of the base's Y axis; are the units right (units.position = \"{unit}\")?"
    )]
    OutsideTravel {
        /// The file's line.
        row: usize,
        /// The position (m).
        x: f64,
        /// The travel's lower end (m).
        lo: f64,
        /// Its upper end (m).
        hi: f64,
        /// The unit the file was read in.
        unit: String,
    },
    /// A unit the fit does not know.
    #[error("'{unit}' is not a unit of {what}: one of {known}")]
    Unit {
        /// The column's role.
        what: &'static str,
        /// The unit given.
        unit: String,
        /// The units known.
        known: &'static str,
    },
    /// The time offset puts the first row before t = 0 or off the tick grid.
    #[error("the first row's time {t} s (with the offset) must be a tick k·Ts ≥ 0 of Ts = {ts} s")]
    Offset {
        /// The first row's time (s).
        t: f64,
        /// The period (s).
        ts: f64,
    },
    /// A file neither CSV nor MCAP.
    #[error("{0}")]
    Format(String),
}

/// What a recording must fit: the scenario's period, the rows one segment needs, the
/// travel of Y (m).
#[derive(Clone, Copy, Debug)]
pub struct Needs {
    /// Ts (s).
    pub ts: f64,
    /// Rows of one segment with its pre-roll.
    pub rows: usize,
    /// The segment (s), for the message.
    pub segment: f64,
    /// Y's travel (m).
    pub travel: [f64; 2],
}

/// Reads `entry` (its file relative to `dir`) and checks it against `needs`; errors name
/// `fit_file`'s `key` (`recordings[0]`) and the recording.
pub fn read(entry: &RecordingEntry, dir: &Path, key: &str, needs: &Needs) -> Result<Recording, HarnessError> {
    let path = dir.join(&entry.file);
    let bad = |r: RecordingRule| HarnessError::rule(&path, key.to_string(), r);
    let mut factor = [1.0; 3];
    for (i, (what, unit)) in [
        ("t", &entry.units.t),
        ("command", &entry.units.command),
        ("position", &entry.units.position),
    ]
    .into_iter()
    .enumerate()
    {
        factor[i] = unit_factor(what, unit).map_err(|known| {
            bad(RecordingRule::Unit {
                what,
                unit: unit.clone(),
                known,
            })
        })?;
    }
    let columns = [
        ("t", entry.columns.t.as_str()),
        ("command", entry.columns.command.as_str()),
        ("position", entry.columns.position.as_str()),
    ];
    let is_mcap = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
    // (file line, [t, v, x]) in the file's units.
    let rows = if is_mcap {
        mcap_rows(&path, &columns).map_err(|e| match e {
            Read::Rule(r) => bad(r),
            Read::Harness(h) => h,
        })?
    } else {
        let text = std::fs::read_to_string(&path).map_err(|err| HarnessError::Read {
            path: path.clone(),
            err,
        })?;
        csv_rows(&text, &columns).map_err(bad)?
    };
    let offset = entry
        .time_offset
        .unwrap_or_else(|| rows.first().map_or(0.0, |r| -r.1[0] * factor[0]));
    let mut rec = Recording {
        name: path
            .file_stem()
            .map_or("recording".into(), |s| s.to_string_lossy().into_owned()),
        path: path.clone(),
        first_tick: 0,
        ts: needs.ts,
        commands: Vec::with_capacity(rows.len()),
        positions: Vec::with_capacity(rows.len()),
    };
    let ts = needs.ts;
    let mut prev: Option<(usize, f64)> = None;
    for (line, [t, v, x]) in rows {
        let t = t * factor[0] + offset;
        let (v, x) = (v * factor[1], x * factor[2]);
        match prev {
            None => {
                let k = (t / ts).round();
                if !(k >= 0.0 && (t - k * ts).abs() <= 0.01 * ts) {
                    return Err(bad(RecordingRule::Offset { t, ts }));
                }
                rec.first_tick = k as usize;
            }
            Some((_, p)) => {
                let dt = t - p;
                let n = rec.commands.len() as f64;
                let drift = t - (rec.first_tick as f64 + n) * ts;
                if dt > 1.5 * ts {
                    return Err(bad(RecordingRule::Gap {
                        row: line,
                        gap: dt,
                        prev: p,
                    }));
                }
                if (dt - ts).abs() > 0.01 * ts || drift.abs() > 0.5 * ts {
                    return Err(bad(RecordingRule::NotEven {
                        row: line,
                        t,
                        prev: p,
                        ts,
                    }));
                }
            }
        }
        if !(x >= needs.travel[0] && x <= needs.travel[1]) {
            return Err(bad(RecordingRule::OutsideTravel {
                row: line,
                x,
                lo: needs.travel[0],
                hi: needs.travel[1],
                unit: entry.units.position.clone(),
            }));
        }
        prev = Some((line, t));
        rec.commands.push(v);
        rec.positions.push(x);
    }
    if rec.commands.len() < needs.rows {
        return Err(bad(RecordingRule::TooShort {
            rows: rec.commands.len(),
            needed: needs.rows,
            segment: needs.segment,
        }));
    }
    Ok(rec)
}

/// A CSV's rows: (line, [t, command, position]), every cell a finite number.
fn csv_rows(text: &str, columns: &[(&'static str, &str); 3]) -> Result<Vec<(usize, [f64; 3])>, RecordingRule> {
    use crate::setup::table::{CsvError, read_columns};
    let names = [columns[0].1, columns[1].1, columns[2].1];
    let rows = read_columns(text, &names).map_err(|e| match e {
        CsvError::MissingColumn { column, have } => RecordingRule::MissingColumn {
            role: columns.iter().find(|c| c.1 == column).map_or("t", |c| c.0),
            column,
            have,
        },
        CsvError::NotANumber { row, column, text } => RecordingRule::NotANumber { row, column, text },
        other => RecordingRule::Format(other.to_string()),
    })?;
    Ok(rows.into_iter().map(|(l, r)| (l, [r[0], r[1], r[2]])).collect())
}

enum Read {
    Rule(RecordingRule),
    Harness(HarnessError),
}

/// An MCAP log's ticks as rows (line: the tick's index + 1).
fn mcap_rows(path: &Path, columns: &[(&'static str, &str); 3]) -> Result<Vec<(usize, [f64; 3])>, Read> {
    let log = crate::run::mcaplog::read::read_log(path).map_err(Read::Harness)?;
    const FIELDS: [&str; 7] = ["t", "v", "w", "q", "x", "qv", "xdot"];
    let mut pick = [0usize; 3];
    for (i, (role, column)) in columns.iter().enumerate() {
        pick[i] = FIELDS.iter().position(|f| f == column).ok_or_else(|| {
            Read::Rule(RecordingRule::MissingColumn {
                column: column.to_string(),
                role,
                have: FIELDS.join(", "),
            })
        })?;
    }
    Ok(log
        .ticks
        .iter()
        .enumerate()
        .map(|(i, (_, t))| {
            let f = [t.t, t.v, t.w, t.q, t.x, t.qv, t.xdot];
            (i + 1, [f[pick[0]], f[pick[1]], f[pick[2]]])
        })
        .collect())
}
