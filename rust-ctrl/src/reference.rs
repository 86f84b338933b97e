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
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_trajectory_starts_at_rest_at_zero_and_has_period_10s() {
        let tr = Sinusoids::paper();
        let r0 = tr.at(0.0);
        assert_relative_eq!(r0.x, 0.0, epsilon = 1e-15);
        assert_relative_eq!(r0.v, 0.0, epsilon = 1e-15);
        for t in [0.3, 1.7, 4.2] {
            let (a, b) = (tr.at(t), tr.at(t + 10.0));
            assert_relative_eq!(a.x, b.x, epsilon = 1e-12);
            assert_relative_eq!(a.v, b.v, epsilon = 1e-12);
        }
    }

    #[test]
    fn a_long_run_samples_one_period_or_takes_the_bound() {
        let paper = Trajectory::Sinusoids(Sinusoids::paper());
        let Trajectory::Sinusoids(s) = &paper else {
            unreachable!()
        };
        assert!((s.period().unwrap() - 10.0).abs() < 1e-12);
        let ts = 2e-4;
        // 20 s (sampled tick by tick) and 4e5 s (one period: 50 000 samples) agree.
        let short = paper.sampled_range(ts, 100_000);
        let long = paper.sampled_range(ts, 2_000_000_000);
        assert_relative_eq!(short.0, long.0, epsilon = 1e-12);
        assert_relative_eq!(short.1, long.1, epsilon = 1e-12);
        assert!(short.0 > paper.range().0 - 1e-12 && short.1 < paper.range().1 + 1e-12);
        let odd = Trajectory::Sinusoids(Sinusoids {
            offset: 0.1,
            terms: vec![
                Sine {
                    amplitude: 0.05,
                    omega: 1.0,
                    phase: 0.0,
                },
                Sine {
                    amplitude: 0.03,
                    omega: std::f64::consts::SQRT_2,
                    phase: 0.0,
                },
            ],
        });
        let Trajectory::Sinusoids(o) = &odd else { unreachable!() };
        assert_eq!(o.period(), None);
        assert_eq!(odd.sampled_range(ts, 2_000_000_000), odd.range());
        // Within the sampled ticks the range is the samples', inside the bound.
        let r = odd.sampled_range(ts, 10_000);
        assert!(r.1 < odd.range().1 && r.0 > odd.range().0);
        assert_eq!(
            Sinusoids {
                offset: 1.0,
                terms: vec![]
            }
            .period(),
            None
        );
    }

    fn pair(omega2: f64, phase2: f64) -> Sinusoids {
        Sinusoids {
            offset: 0.0,
            terms: vec![
                Sine {
                    amplitude: 1.0,
                    omega: 1.0,
                    phase: 0.0,
                },
                Sine {
                    amplitude: 1.0,
                    omega: omega2,
                    phase: phase2,
                },
            ],
        }
    }

    /// The common period is a multiple of the first term's period 2π/ω₁ (not of ω₁ itself),
    /// every term a whole number of cycles in it to 1e-9 of those cycles.
    #[test]
    fn the_common_period_is_whole_cycles_of_every_term_to_1e9() {
        use std::f64::consts::TAU;
        // ω = 1 and 2: 2π. ω = 1 and 4/3 written to ten digits: 3 cycles of the first, the
        // second's 3.999999999 cycles whole to 1e-9 × 4.
        assert_relative_eq!(pair(2.0, 0.0).period().unwrap(), TAU, epsilon = 1e-12);
        assert_relative_eq!(pair(1.333_333_333, 0.0).period().unwrap(), 3.0 * TAU, epsilon = 1e-9);
        // ω₂ = 1 + 1/(2π) makes 1.159… cycles in 2π: a remainder of 1 rad, not a whole cycle.
        assert_eq!(pair(1.0 + 1.0 / TAU, 0.0).period(), None);
    }

    /// A common period longer than the sampled ticks is not sampled: the range is the bound,
    /// the sum of the amplitudes, though the sum sin θ + cos 2θ never reaches it (its maximum
    /// is 1.125 at sin θ = 1/4).
    #[test]
    fn a_period_beyond_the_sampled_ticks_takes_the_bound() {
        let ts = 2e-4;
        let slow = pair(2.0, std::f64::consts::FRAC_PI_2);
        let mut s = slow.clone();
        for t in &mut s.terms {
            t.omega *= std::f64::consts::TAU / 1000.0; // a 1000 s period: 5·10⁶ ticks
        }
        let tr = Trajectory::Sinusoids(s);
        assert_eq!(tr.sampled_range(ts, 10_000_000), tr.range());
        assert_eq!(tr.range().1, 2.0);
    }

    /// The minimum-jerk profile at known instants, the segment bookkeeping (which move, the
    /// move back with `repeat`, the wrap, the end), and the period.
    #[test]
    fn point_to_point_follows_the_minimum_jerk_formula_segment_by_segment() {
        let p = PointToPoint {
            start: 0.1,
            points: vec![0.3, 0.2],
            move_time: 0.5,
            dwell: 0.25,
            repeat: true,
        };
        assert_eq!(p.period(), 3.0 * 0.75);
        assert_eq!(
            PointToPoint {
                repeat: false,
                ..p.clone()
            }
            .period(),
            2.0 * 0.75
        );
        // Second move (0.3 → 0.2) at u = 0.25 of its 0.5 s: s(u) = 10u³ − 15u⁴ + 6u⁵.
        let (u, d, tm) = (0.25f64, -0.1, 0.5);
        let r = p.at(0.75 + u * tm);
        assert_relative_eq!(
            r.x,
            0.3 + d * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5)),
            epsilon = 1e-15
        );
        assert_relative_eq!(
            r.v,
            d / tm * (30.0 * u * u - 60.0 * u.powi(3) + 30.0 * u.powi(4)),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            r.a,
            d / (tm * tm) * (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3)),
            epsilon = 1e-12
        );
        // Mid-move: half-way, peak speed 1.875·d/tm, no acceleration.
        let mid = p.at(0.25);
        assert_relative_eq!(mid.x, 0.2, epsilon = 1e-15);
        assert_relative_eq!(mid.v, 1.875 * 0.2 / 0.5, epsilon = 1e-14);
        assert_relative_eq!(mid.a, 0.0, epsilon = 1e-12);
        // The move back to `start`, its dwell, and the wrap into the next pass.
        assert_relative_eq!(p.at(1.5 + 0.25).x, 0.15, epsilon = 1e-15);
        assert_eq!(p.at(1.5 + 0.6).x, 0.1);
        let (a, b) = (p.at(0.4), p.at(0.4 + 2.25));
        assert_relative_eq!(a.x, b.x, epsilon = 1e-14);
        assert_relative_eq!(a.v, b.v, epsilon = 1e-12);
        assert_eq!(p.at(0.5).x, 0.3, "at the end of a move it rests at the point");
        assert_eq!(p.at(-1.0).x, 0.1);
        let once = PointToPoint {
            repeat: false,
            ..p.clone()
        };
        assert_eq!(once.at(10.0), Reference { x: 0.2, v: 0.0, a: 0.0 });
        assert_eq!(
            PointToPoint {
                points: vec![],
                ..p.clone()
            }
            .at(1.0)
            .x,
            0.1
        );
        // Through the enum, and its range.
        let t = Trajectory::PointToPoint(p.clone());
        assert_eq!(t.at(0.9), p.at(0.9));
        assert_eq!(t.range(), (0.1, 0.3));
        assert_eq!(t.sampled_range(2e-4, 10), (0.1, 0.3));
        // Bad settings are named.
        let bad = |q: PointToPoint| Trajectory::PointToPoint(q).validate("tr").unwrap_err().to_string();
        assert!(
            bad(PointToPoint {
                move_time: 0.0,
                ..p.clone()
            })
            .contains("tr.move_time")
        );
        assert!(
            bad(PointToPoint {
                dwell: -1.0,
                ..p.clone()
            })
            .contains("tr.dwell")
        );
        assert!(
            bad(PointToPoint {
                points: vec![0.1, f64::NAN],
                ..p.clone()
            })
            .contains("tr.points[1]")
        );
        assert!(
            bad(PointToPoint {
                start: f64::INFINITY,
                ..p
            })
            .contains("tr.start")
        );
    }

    /// A sum of sinusoids: its bound, range and sampled range, its period from the moving
    /// terms only, and its settings named when bad.
    #[test]
    fn sinusoids_bound_range_period_and_validation() {
        let sine = |amplitude, omega| Sine {
            amplitude,
            omega,
            phase: 0.0,
        };
        let s = Sinusoids {
            offset: 0.5,
            terms: vec![sine(0.1, std::f64::consts::TAU / 3.0), sine(-0.05, 0.0), sine(0.0, 1.0)],
        };
        assert_relative_eq!(s.amplitude_bound(), 0.15, epsilon = 1e-15);
        assert_relative_eq!(Sinusoids::paper().amplitude_bound(), 0.21, epsilon = 1e-15);
        // A 3 s period: the zero-amplitude term at ω = 1 and the still term do not count.
        assert_relative_eq!(s.period().unwrap(), 3.0, epsilon = 1e-12);
        let t = Trajectory::Sinusoids(s.clone());
        assert_eq!(t.range(), (0.35, 0.65));
        // 3 s at 0.25 s per sample: x = 0.5 + 0.1·sin(2πk/12), extremes at k = 3 and 9.
        let (lo, hi) = t.sampled_range(0.25, 12);
        assert_relative_eq!(hi, 0.6, epsilon = 1e-12);
        assert_relative_eq!(lo, 0.4, epsilon = 1e-12);
        assert_eq!(t.at(0.7), s.at(0.7));
        let bad = |s: Sinusoids| Trajectory::Sinusoids(s).validate("tr").unwrap_err().to_string();
        assert!(
            bad(Sinusoids {
                offset: f64::NAN,
                ..s.clone()
            })
            .contains("tr.offset")
        );
        for (i, key) in ["amplitude", "omega", "phase"].iter().enumerate() {
            let mut q = s.clone();
            let term = &mut q.terms[1];
            match i {
                0 => term.amplitude = f64::NAN,
                1 => term.omega = f64::NAN,
                _ => term.phase = f64::NAN,
            }
            assert!(bad(q).contains(&format!("tr.terms[1].{key}")), "{key}");
        }
    }

    #[test]
    fn point_to_point_rests_at_its_points_and_has_consistent_derivatives() {
        let p = PointToPoint {
            start: 0.0,
            points: vec![0.2, 0.05],
            move_time: 1.0,
            dwell: 0.5,
            repeat: false,
        };
        assert_eq!(p.at(1.2).x, 0.2);
        assert_eq!(p.at(1.2).v, 0.0);
        assert_relative_eq!(p.at(2.5).x, 0.05, epsilon = 1e-15);
        assert_relative_eq!(p.at(0.5).x, 0.1, epsilon = 1e-12);
        let h = 1e-6;
        for t in [0.3, 1.7, 2.1] {
            let r = p.at(t);
            assert_relative_eq!(r.v, (p.at(t + h).x - p.at(t - h).x) / (2.0 * h), epsilon = 1e-6);
            assert_relative_eq!(r.a, (p.at(t + h).v - p.at(t - h).v) / (2.0 * h), epsilon = 1e-5);
        }
        assert_eq!(p.range(), (0.0, 0.2));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let tr = Sinusoids::paper();
        let h = 1e-6;
        for t in [0.1, 2.5, 7.3] {
            let r = tr.at(t);
            assert_relative_eq!(r.v, (tr.at(t + h).x - tr.at(t - h).x) / (2.0 * h), epsilon = 1e-6);
            assert_relative_eq!(r.a, (tr.at(t + h).v - tr.at(t - h).v) / (2.0 * h), epsilon = 1e-6);
        }
    }
}
