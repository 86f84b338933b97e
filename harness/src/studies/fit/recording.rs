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
    /// Positions that move orders of magnitude more or less than the commands drive the
    /// base's axis: a unit declared wrong (metres declared as mm move 1000× too little).
    #[error(
        "the positions move {ratio} than the commands drive the base's Y axis (ẍ + Bẋ + A·S_f(ẋ) − g_a against E·D(v), \
         each averaged over 20 ms): read as {declared} they look like {likely}; set units.position = \"{likely}\" \
         (or, if they are in {declared}, check the base's model and dead-zone)"
    )]
    Scale {
        /// How far off, said as "1000× less" or "1000× more".
        ratio: String,
        /// The unit declared.
        declared: String,
        /// The unit that makes the two agree.
        likely: &'static str,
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
    /// The base's Y axis as (1) has it, for the check that positions and commands agree in
    /// scale.
    pub axis: AxisModel,
}

/// The base's Y axis: `ẍ = −B·ẋ − A·S_f(ẋ) + E·D(v) + g_a`.
#[derive(Clone, Copy, Debug)]
pub struct AxisModel {
    /// B (1/s).
    pub b: f64,
    /// A (m/s²).
    pub a: f64,
    /// E (m/s²/V).
    pub e: f64,
    /// g_a (m/s²).
    pub g: f64,
    /// The dead-zone D (V).
    pub dead_zone: rust_ctrl::DeadZone,
}

/// How many times the commands' drive exceeds the positions' motion: RMS of `E·D(v)` against
/// RMS of `ẍ + B·ẋ + A·S_f(ẋ) − g_a`, each averaged over windows of 2·`half` periods (so that
/// the encoder's steps do not count); `None` when the commands hardly leave the dead-zone.
pub fn drive_over_motion(positions: &[f64], commands: &[f64], ts: f64, axis: &AxisModel, half: usize) -> Option<f64> {
    let n = positions.len();
    let h = half.max(1);
    if n < 4 * h + 2 {
        return None;
    }
    let span = 2.0 * h as f64 * ts;
    let drive: Vec<f64> = commands.iter().map(|&v| axis.e * axis.dead_zone.apply(v)).collect();
    // Prefix sums: a window's mean drive in O(1).
    let mut sum = vec![0.0; n + 1];
    for (i, d) in drive.iter().enumerate() {
        sum[i + 1] = sum[i] + d;
    }
    let (mut rhs2, mut lhs2, mut m) = (0.0, 0.0, 0usize);
    let mut k = 2 * h;
    while k + 2 * h < n {
        let v = (positions[k + h] - positions[k - h]) / span;
        let acc = (positions[k + 2 * h] - 2.0 * positions[k] + positions[k - 2 * h]) / (span * span);
        let lhs = acc + axis.b * v + axis.a * rust_ctrl::s_f(v) - axis.g;
        // The drive over the window the second difference weighs (±2h), shifted by one
        // period: the command of tick k acts over the period after it.
        let (a, b) = ((k - 2 * h).saturating_sub(1), (k + 2 * h).saturating_sub(1));
        let rhs = (sum[b] - sum[a]) / (b - a) as f64;
        rhs2 += rhs * rhs;
        lhs2 += lhs * lhs;
        m += 1;
        k += h;
    }
    if m == 0 {
        return None;
    }
    let (rhs, lhs) = ((rhs2 / m as f64).sqrt(), (lhs2 / m as f64).sqrt());
    // Commands inside the dead-zone (or a stage at rest): nothing to judge the scale by.
    (rhs > 0.05 * axis.a.max(1e-3) && lhs > 0.0).then_some(rhs / lhs)
}

/// Positions whose scale disagrees with the commands by more than this factor are refused,
/// when another unit brings them within [`UNIT_AGREES`]. The example stage's recordings give
/// 1.21 (PD along the excitation) and 1.28; the same in metres declared as mm, 66 (friction,
/// a bounded term, keeps it from the full 1000).
const SCALE_FACTOR: f64 = 10.0;

/// How near 1 another unit must bring the ratio to be named as the likely one.
const UNIT_AGREES: f64 = 3.0;

/// The position unit that makes `rec` (read in `declared`) agree with its commands, if
/// another unit does: its positions rescaled to each unit, the one whose drive over motion
/// is nearest 1, if within [`UNIT_AGREES`].
fn likely_unit(rec: &Recording, declared: &str, axis: &AxisModel, half: usize) -> Option<&'static str> {
    let f = unit_factor("position", declared).ok()?;
    ["m", "mm", "um", "nm"]
        .into_iter()
        .filter(|u| *u != declared)
        .filter_map(|u| {
            let c = unit_factor("position", u).ok()? / f;
            let x: Vec<f64> = rec.positions.iter().map(|x| x * c).collect();
            let r = drive_over_motion(&x, &rec.commands, rec.ts, axis, half)?;
            Some((u, r.log10().abs()))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .filter(|(_, off)| *off < UNIT_AGREES.log10())
        .map(|(u, _)| u)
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
    scale_agrees(&rec, &entry.units.position, &needs.axis).map_err(bad)?;
    if rec.commands.len() < needs.rows {
        return Err(bad(RecordingRule::TooShort {
            rows: rec.commands.len(),
            needed: needs.rows,
            segment: needs.segment,
        }));
    }
    Ok(rec)
}

/// Refuses `rec` (its positions read in `declared`) where they move orders of magnitude more
/// or less than its commands drive `axis`, and another unit would make them agree.
fn scale_agrees(rec: &Recording, declared: &str, axis: &AxisModel) -> Result<(), RecordingRule> {
    let ts = rec.ts;
    let half = ((0.01 / ts).round() as usize).max(1);
    if let Some(ratio) = drive_over_motion(&rec.positions, &rec.commands, ts, axis, half)
        && !(1.0 / SCALE_FACTOR..=SCALE_FACTOR).contains(&ratio)
    {
        let declared = declared.to_string();
        if let Some(likely) = likely_unit(rec, &declared, axis, half) {
            let ratio = if ratio > 1.0 {
                format!("{ratio:.0}× less")
            } else {
                format!("{:.0}× more", 1.0 / ratio)
            };
            return Err(RecordingRule::Scale {
                ratio,
                declared,
                likely,
            });
        }
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's axis driven open loop by a sine command (semi-implicit Euler at Ts).
    fn simulated(axis: &AxisModel, ts: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut x, mut v) = (0.0, 0.0);
        let (mut xs, mut us) = (vec![], vec![]);
        for k in 0..n {
            let u = 3.0 * (2.0 * std::f64::consts::PI * 2.0 * k as f64 * ts).sin();
            xs.push(x);
            us.push(u);
            let a = -axis.b * v - axis.a * rust_ctrl::s_f(v) + axis.e * axis.dead_zone.apply(u) + axis.g;
            v += a * ts;
            x += v * ts;
        }
        (xs, us)
    }

    #[test]
    fn positions_in_another_unit_than_declared_part_from_their_commands() {
        let axis = AxisModel {
            b: 0.8,
            a: 0.23,
            e: 1.0,
            g: 0.0,
            dead_zone: rust_ctrl::DeadZone::EXP1,
        };
        let ts = 2e-4;
        let (x, u) = simulated(&axis, ts, 20_000);
        let r = drive_over_motion(&x, &u, ts, &axis, 50).unwrap();
        assert!((0.8..1.25).contains(&r), "in their own unit: {r}");
        // Metres read as mm: a thousandth of the motion for the same drive.
        let milli: Vec<f64> = x.iter().map(|x| x * 1e-3).collect();
        let r = drive_over_motion(&milli, &u, ts, &axis, 50).unwrap();
        assert!(r > SCALE_FACTOR, "metres as mm: {r}");
        let rec = Recording {
            name: "r".into(),
            path: "r.csv".into(),
            first_tick: 0,
            ts,
            commands: u.clone(),
            positions: milli,
        };
        assert_eq!(likely_unit(&rec, "mm", &axis, 50), Some("m"));
        // Commands that never leave the dead-zone say nothing of the scale.
        let quiet = vec![0.5; u.len()];
        assert_eq!(drive_over_motion(&x, &quiet, ts, &axis, 50), None);
    }
}
