//! Reference trajectories with their derivatives.
//!
//! The paper's trajectory (35):
//!
//! ```text
//! x_d(t) = 0.21 + 0.08·sin(πt − π/2) + 0.07·sin(0.8πt − π/2) + 0.06·sin(1.2πt − π/2)   (m)
//! ```
//!
//! starts at rest at `x_d(0) = 0` and repeats every 10 s (frequencies 0.5, 0.4, 0.6 Hz).
//! A [`Sinusoids`] is `offset + Σ aᵢ·sin(ωᵢt + φᵢ)`; its derivatives are analytic.
//! A [`PointToPoint`] moves through a list of positions with minimum-jerk (quintic) moves
//! `x = x₀ + Δ·(10τ³ − 15τ⁴ + 6τ⁵)`, `τ = (t − t₀)/T_move`, each followed by a dwell: it
//! starts and ends each move at rest with zero acceleration, and never overshoots.
//! A [`Table`] replays a recorded reference (a run on the hardware, an excitation): its
//! samples, evenly spaced, interpolated linearly, with the velocity and acceleration from
//! central differences of the samples; before the first sample it holds the first, after
//! the last the last.
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::interface::Reference;

/// One term `amplitude·sin(omega·t + phase)` (m, rad/s, rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// Amplitude (m).
    pub amplitude: f64,
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Phase (rad).
    pub phase: f64,
}

/// `offset + Σ terms`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoids {
    /// The constant part (m).
    pub offset: f64,
    /// No terms: the axis holds at `offset`.
    #[serde(default)]
    pub terms: Vec<Sine>,
}

impl Sinusoids {
    /// Trajectory (35).
    pub fn paper() -> Self {
        use std::f64::consts::{FRAC_PI_2, PI};
        let t = |amplitude, omega| Sine {
            amplitude,
            omega,
            phase: -FRAC_PI_2,
        };
        Self {
            offset: 0.21,
            terms: vec![t(0.08, PI), t(0.07, 0.8 * PI), t(0.06, 1.2 * PI)],
        }
    }

    /// Every number finite, naming `<prefix>.<field>`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check::finite(&format!("{prefix}.offset"), self.offset)?;
        for (i, s) in self.terms.iter().enumerate() {
            check::finite(&format!("{prefix}.terms[{i}].amplitude"), s.amplitude)?;
            check::finite(&format!("{prefix}.terms[{i}].omega"), s.omega)?;
            check::finite(&format!("{prefix}.terms[{i}].phase"), s.phase)?;
        }
        Ok(())
    }

    /// `(x_d, ẋ_d, ẍ_d)` at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Reference {
        let mut r = Reference {
            x: self.offset,
            v: 0.0,
            a: 0.0,
        };
        for s in &self.terms {
            let (sin, cos) = (s.omega * t + s.phase).sin_cos();
            r.x += s.amplitude * sin;
            r.v += s.amplitude * s.omega * cos;
            r.a -= s.amplitude * s.omega * s.omega * sin;
        }
        r
    }

    /// Bound on |x_d − offset|.
    pub fn amplitude_bound(&self) -> f64 {
        self.terms.iter().map(|s| s.amplitude.abs()).sum()
    }

    /// The common period (s) of the terms, when their frequencies are commensurate: the
    /// smallest multiple `n·2π/|ω₁|` (n ≤ 1000) that is a whole number of every term's period
    /// to 1e-9. Trajectory (35) repeats every 10 s. `None` for incommensurate frequencies
    /// (ω = 1 and √2 never repeat) and for no moving term.
    pub fn period(&self) -> Option<f64> {
        let moving: Vec<f64> = self
            .terms
            .iter()
            .filter(|s| s.amplitude != 0.0 && s.omega != 0.0)
            .map(|s| s.omega.abs())
            .collect();
        let first = std::f64::consts::TAU / *moving.first()?;
        (1..=1000).map(|n| n as f64 * first).find(|&p| {
            moving.iter().all(|w| {
                let cycles = p * w / std::f64::consts::TAU;
                (cycles - cycles.round()).abs() <= 1e-9 * cycles.max(1.0)
            })
        })
    }
}

/// Rest-to-rest moves through `points` (m), each taking `move_time` s and followed by
/// `dwell` s at rest; before the first move it rests at `start`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointToPoint {
    /// Where it rests before the first move (m).
    pub start: f64,
    /// The points it moves through (m), in order.
    pub points: Vec<f64>,
    /// Each move's duration (s).
    pub move_time: f64,
    /// The rest after each move (s).
    #[serde(default)]
    pub dwell: f64,
    /// Repeat the cycle start → points… → start forever.
    #[serde(default)]
    pub repeat: bool,
}

impl PointToPoint {
    /// Every number finite, the move time positive and the dwell not negative, naming `<prefix>.<field>`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check::finite(&format!("{prefix}.start"), self.start)?;
        for (i, &p) in self.points.iter().enumerate() {
            check::finite(&format!("{prefix}.points[{i}]"), p)?;
        }
        check::positive(&format!("{prefix}.move_time"), self.move_time)?;
        check::non_negative(&format!("{prefix}.dwell"), self.dwell)?;
        Ok(())
    }

    /// Duration of one pass (all moves and dwells; with `repeat`, including the move back).
    pub fn period(&self) -> f64 {
        let moves = self.points.len() + usize::from(self.repeat);
        moves as f64 * (self.move_time + self.dwell)
    }

    /// The reference (x, ẋ, ẍ) at time `t`: a minimum-jerk move, or rest.
    #[inline]
    pub fn at(&self, t: f64) -> Reference {
        let n = self.points.len();
        if n == 0 || t <= 0.0 {
            return Reference {
                x: self.start,
                v: 0.0,
                a: 0.0,
            };
        }
        let seg = self.move_time + self.dwell;
        let mut t = t;
        if self.repeat {
            t %= self.period();
        }
        let i = (t / seg).floor() as usize;
        let moves = n + usize::from(self.repeat);
        if i >= moves {
            return Reference {
                x: if self.repeat { self.start } else { self.points[n - 1] },
                v: 0.0,
                a: 0.0,
            };
        }
        let from = if i == 0 { self.start } else { self.points[i - 1] };
        let to = if i < n { self.points[i] } else { self.start };
        let tau_t = t - i as f64 * seg;
        if tau_t >= self.move_time {
            return Reference { x: to, v: 0.0, a: 0.0 };
        }
        let (d, tm) = (to - from, self.move_time);
        let u = tau_t / tm;
        let (u2, u3) = (u * u, u * u * u);
        Reference {
            x: from + d * (10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2),
            v: d / tm * (30.0 * u2 - 60.0 * u3 + 30.0 * u3 * u),
            a: d / (tm * tm) * (60.0 * u - 180.0 * u2 + 120.0 * u3),
        }
    }

    /// `(min, max)` of the positions it visits.
    pub fn range(&self) -> (f64, f64) {
        self.points
            .iter()
            .fold((self.start, self.start), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }
}

/// The columns of a table reference's file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableColumns {
    /// The time column (s).
    #[serde(default = "col_t")]
    pub t: String,
    /// The position column (m).
    #[serde(default = "col_x")]
    pub position: String,
}

fn col_t() -> String {
    "t".into()
}
fn col_x() -> String {
    "x_d".into()
}

impl Default for TableColumns {
    fn default() -> Self {
        Self {
            t: col_t(),
            position: col_x(),
        }
    }
}

/// A recorded reference (see the module comment): the file as the scenario names it, and
/// its samples once the scenario's loader has read them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// The CSV (relative to the scenario file).
    pub file: String,
    /// Its columns.
    #[serde(default)]
    pub columns: TableColumns,
    /// The samples, which the scenario loader reads (none: the reference holds at 0).
    #[serde(skip)]
    pub samples: Option<Arc<TableSamples>>,
}

/// A table's samples with their derivatives, evenly spaced.
#[derive(Clone, Debug, PartialEq)]
pub struct TableSamples {
    t0: f64,
    dt: f64,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl TableSamples {
    /// From times `t` (evenly spaced, increasing, at least 3) and positions `x`; the
    /// error names the row (0-based) that breaks the spacing.
    pub fn new(t: &[f64], x: &[f64]) -> Result<Self, ParamError> {
        let n = t.len().min(x.len());
        if n < 3 {
            return Err(ParamError::OutsideBounds {
                field: "trajectory.file: rows".into(),
                value: n as f64,
                min: 3.0,
                max: f64::INFINITY,
            });
        }
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        for (i, w) in t.windows(2).enumerate().take(n - 1) {
            let d = w[1] - w[0];
            if !(dt > 0.0 && (d - dt).abs() <= 1e-3 * dt) {
                return Err(ParamError::OutsideBounds {
                    field: format!("trajectory.file: the time step before row {}", i + 1),
                    value: d,
                    min: dt * (1.0 - 1e-3),
                    max: dt * (1.0 + 1e-3),
                });
            }
        }
        let x = x[..n].to_vec();
        let mut v = vec![0.0; n];
        let mut a = vec![0.0; n];
        for i in 1..n - 1 {
            v[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
            a[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (dt * dt);
        }
        Ok(Self { t0: t[0], dt, x, v, a })
    }

    /// The reference at `t`, interpolated.
    #[inline]
    pub fn at(&self, t: f64) -> Reference {
        let n = self.x.len();
        let u = (t - self.t0) / self.dt;
        if u <= 0.0 {
            return Reference {
                x: self.x[0],
                v: 0.0,
                a: 0.0,
            };
        }
        if u >= (n - 1) as f64 {
            return Reference {
                x: self.x[n - 1],
                v: 0.0,
                a: 0.0,
            };
        }
        let i = u as usize;
        let f = u - i as f64;
        let lerp = |s: &[f64]| s[i] + f * (s[i + 1] - s[i]);
        Reference {
            x: lerp(&self.x),
            v: lerp(&self.v),
            a: lerp(&self.a),
        }
    }

    /// `(min, max)` of the positions.
    pub fn range(&self) -> (f64, f64) {
        self.x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
    }
}

/// Any reference the suite can follow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trajectory {
    /// A sum of sines about an offset (trajectory (35) is one).
    Sinusoids(Sinusoids),
    /// Rest-to-rest moves.
    PointToPoint(PointToPoint),
    /// A recorded reference, interpolated.
    Table(Table),
}

impl Trajectory {
    /// Trajectory (35).
    pub fn paper() -> Self {
        Self::Sinusoids(Sinusoids::paper())
    }

    /// Holding still at `x` (a sinusoid sum without terms).
    pub fn hold(x: f64) -> Self {
        Self::Sinusoids(Sinusoids {
            offset: x,
            terms: vec![],
        })
    }

    /// The reference (x, ẋ, ẍ) at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Reference {
        match self {
            Self::Sinusoids(s) => s.at(t),
            Self::PointToPoint(p) => p.at(t),
            Self::Table(tb) => tb.samples.as_ref().map_or(Reference::default(), |s| s.at(t)),
        }
    }

    /// Every number checked, naming `<prefix>.<field>`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        match self {
            Self::Sinusoids(s) => s.validate(prefix),
            Self::PointToPoint(p) => p.validate(prefix),
            Self::Table(t) => match &t.samples {
                Some(s) => {
                    s.x.iter()
                        .enumerate()
                        .try_for_each(|(i, &x)| check::finite(&format!("{prefix}.file row {i}"), x).map(|_| ()))
                }
                None => Err(ParamError::OutsideBounds {
                    field: format!("{prefix}.file"),
                    value: 0.0,
                    min: 3.0,
                    max: f64::INFINITY,
                }),
            },
        }
    }

    /// `(min, max)` bounds of `x_d` over all time.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Self::Sinusoids(s) => (s.offset - s.amplitude_bound(), s.offset + s.amplitude_bound()),
            Self::PointToPoint(p) => p.range(),
            Self::Table(t) => t.samples.as_ref().map_or((0.0, 0.0), |s| s.range()),
        }
    }

    /// `(min, max)` of `x_d` over the samples a run of `steps` ticks of `ts` commands,
    /// `t = k·ts` for `k = 0..=steps`: the real range a travel check needs. A sum of
    /// sinusoids rarely reaches the sum of its amplitudes ([`Trajectory::range`]); a
    /// point-to-point profile's range is its points, exactly.
    ///
    /// Beyond [`Trajectory::SAMPLED_TICKS`] ticks (14 min at 0.2 ms) a sum of sinusoids is
    /// sampled over one common period instead ([`Sinusoids::period`]: the same range but for
    /// the rounding of the sample instants, 1e-15 m for trajectory (35)), or where its frequencies never repeat, bounded by the sum of
    /// its amplitudes, which such a sum comes arbitrarily close to over a long enough run.
    /// So the check costs at most that many samples (0.1 s), whatever the duration.
    pub fn sampled_range(&self, ts: f64, steps: usize) -> (f64, f64) {
        let sample = |s: &Sinusoids, steps: usize| {
            (0..=steps).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), k| {
                let x = s.at(k as f64 * ts).x;
                (lo.min(x), hi.max(x))
            })
        };
        match self {
            Self::Sinusoids(s) if steps <= Self::SAMPLED_TICKS => sample(s, steps),
            Self::Sinusoids(s) => match s.period().map(|p| (p / ts).ceil()) {
                Some(n) if n <= Self::SAMPLED_TICKS as f64 => sample(s, n as usize),
                _ => self.range(),
            },
            Self::PointToPoint(_) | Self::Table(_) => self.range(),
        }
    }

    /// The most samples [`Trajectory::sampled_range`] takes (2^22).
    pub const SAMPLED_TICKS: usize = 1 << 22;
}

#[cfg(test)]
mod tests;
