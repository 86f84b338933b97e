//! The reference `init` writes: the paper's trajectory (35), as it is where it fits the
//! stage and excites C3, else its shape scaled and sped up ([`fit`]).
//!
//! **Into the travel.** Where (35) (sampled over the run) leaves the joint's range, its
//! shape is scaled about the travel's middle so that it keeps [`MARGIN`] of the travel from
//! each end stop.
//!
//! **Excited.** C3's estimator learns only from samples where `|w_d| ≥ H` (Lemma 2's
//! monitor), and along a reference `w_d` is about what the plant (1) needs:
//! `w_d ≈ ẍ_d + B·ẋ_d + A·S_f(ẋ_d) − g_a` (m/s²). On a stage whose E is large, H grows with
//! the products E·m·b of Ω, while the paper's reference asks for the same accelerations as on
//! the paper's gantry, so C3 would hardly ever update. The share of ticks with
//! `|w_d| ≥ H` is computed from the truth; where it is below [`TARGET_SHARE`] the reference
//! runs faster (time scaled by `k`, accelerations by k²), the smallest `k` of
//! [`SPEEDS`] that reaches it. The paper's gantry under `init` has 22 %; the suite's worked
//! example (`models/stage_1axis.xml`) meets the target as it is.
//!
//! **Reach.** C3 learns each side of the dead-zone, `w = E·m·(u − b)`, only from samples
//! with `|w_d| ≥ H`. Where `w_d` reaches little past H, those samples fix the line's value
//! over a short stretch but hardly its slope, so a steeper line through a later break point
//! fits as well. On Gymnasium's double pendulum (its poles locked), a reference whose `w_d`
//! reached 1.94 H on its nearer side left C3's slopes 10 % and its intercepts 20 % off the
//! truth (a 120 s run did no better); at 5.0 H they ended within 0.5 %. The suite's worked
//! example reaches 2.14 H under (35) and the paper's gantry 2.53 H, and C3 converges on
//! both. So the reference also runs faster until `w_d` reaches [`REACH`] times H on each
//! side: a bar set between the cases measured, which they do not pin down more finely.
//!
//! **Deliverable.** The command the reference needs, `w_d` through the dead-zone's inverse
//! (`w_d/(E·m) + b`), must stay within [`COMMAND_SHARE`] of the actuator's range, so the
//! feedback keeps the rest; a faster reference that would need more is not taken, and
//! where even (35)'s own needs more, its amplitude is scaled down until it fits.
use rust_ctrl::DeadZone;
use rust_ctrl::reference::{Sine, Sinusoids, Trajectory};

use crate::plant::model::AxisTruth;

/// The share of the travel kept free at each end (10 %).
pub const MARGIN: f64 = 0.1;

/// The share of ticks at which C3 should be able to update (see the module comment).
pub const TARGET_SHARE: f64 = 0.15;

/// The encoder's velocity quantum as it moves C3's `w_d` (m/s²): `k_s·resolution/Ts`, with
/// C3's default k_s and the paper's 0.5 µm encoder.
pub fn quantum(ts: f64) -> f64 {
    rust_ctrl::DiarcParams::default().k_s * 0.5e-6 / ts
}

/// The speed-ups tried, in order: each makes (35)'s 10 s period a round number of seconds
/// (the scenario's `metric_period`).
pub const SPEEDS: [f64; 8] = [1.0, 1.25, 2.0, 2.5, 4.0, 5.0, 8.0, 10.0];

/// How far `w_d` should reach on each side, as a multiple of H (see the module comment).
pub const REACH: f64 = 2.0;

/// The share of the actuator's range the reference's command may take.
pub const COMMAND_SHARE: f64 = 0.6;

/// The reference and what it was chosen for.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    /// The trajectory to write; none: (35) as it is (the scenario's default).
    pub written: Option<Sinusoids>,
    /// The trajectory run.
    pub trajectory: Trajectory,
    /// Its amplitude's scale against (35).
    pub scale: f64,
    /// Its speed-up against (35) (its period is 10 s / `speed`).
    pub speed: f64,
    /// The share of ticks with `|w_d| ≥ H` along it.
    pub share: f64,
    /// The largest and smallest command it needs (V).
    pub command: [f64; 2],
    /// How far `w_d` reaches past H on its nearer side, as a multiple of H.
    pub reach: f64,
    /// Where it starts (m).
    pub start: f64,
}

/// What a candidate reference asks of the plant over one period.
#[derive(Clone, Copy, Debug)]
struct Asked {
    /// The share of ticks with `|w_d| ≥ H` plus the quantum.
    share: f64,
    /// The smallest and largest command (V).
    command: [f64; 2],
    /// The least of `max w_d` and `−min w_d`, over H.
    reach: f64,
}

/// What a candidate reference asks of the plant over one period (`ts` sampling).
fn ask(s: &Sinusoids, truth: &AxisTruth, dz: &DeadZone, h: f64, period: f64, ts: f64) -> Asked {
    let n = (period / ts).round().max(1.0) as usize;
    let (em_r, em_l) = (truth.e * dz.m_r, truth.e * dz.m_l);
    let (mut sure, mut lo, mut hi, mut wlo, mut whi) = (0usize, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let traj = Trajectory::Sinusoids(s.clone());
    for i in 0..n {
        let r = traj.at(i as f64 * ts);
        let w = r.a + truth.b * r.v + truth.a * rust_ctrl::s_f(r.v) - truth.gravity;
        if w.abs() >= h + quantum(ts) {
            sure += 1;
        }
        let v = if w > 0.0 {
            w / em_r + dz.b_r
        } else if w < 0.0 {
            w / em_l + dz.b_l
        } else {
            0.0
        };
        (lo, hi, wlo, whi) = (lo.min(v), hi.max(v), wlo.min(w), whi.max(w));
    }
    Asked {
        share: sure as f64 / n as f64,
        command: [lo, hi],
        reach: if h > 0.0 { whi.min(-wlo) / h } else { f64::INFINITY },
    }
}

/// (35) scaled by `scale` about `center` and sped up by `speed`.
fn shaped(scale: f64, center: f64, speed: f64) -> Sinusoids {
    let p = Sinusoids::paper();
    Sinusoids {
        offset: center + scale * (p.offset - 0.21),
        terms: p
            .terms
            .iter()
            .map(|t| Sine {
                amplitude: scale * t.amplitude,
                omega: speed * t.omega,
                phase: t.phase,
            })
            .collect(),
    }
}

/// The reference for an axis of `travel` (m; none: unlimited) and truth `truth` behind the
/// dead-zone `dz`, whose estimator's threshold is `h` (m/s²) and whose actuator clips to
/// `limit` (V; none: nothing clips), run at `ts` for `duration` s (see the module comment).
pub fn fit(
    travel: Option<[f64; 2]>,
    truth: &AxisTruth,
    dz: &DeadZone,
    h: f64,
    limit: Option<[f64; 2]>,
    ts: f64,
    duration: f64,
) -> Fitted {
    let paper = Sinusoids::paper();
    let steps = (duration / ts).round() as usize;
    let (pmin, pmax) = Trajectory::Sinusoids(paper.clone()).sampled_range(ts, steps);
    let fits = travel.is_none_or(|[a, b]| pmin >= a && pmax <= b);
    let (mut scale, center) = match travel {
        Some([a, b]) if !fits => (((b - a) * (0.5 - MARGIN)) / 0.21, 0.5 * (a + b)),
        _ => (1.0, 0.21),
    };
    let within = |c: [f64; 2]| limit.is_none_or(|[lo, hi]| c[1] <= COMMAND_SHARE * hi && c[0] >= COMMAND_SHARE * lo);
    // Where even (35)'s pace needs more than the actuator gives: a smaller amplitude.
    for _ in 0..20 {
        if within(ask(&shaped(scale, center, 1.0), truth, dz, h, 10.0, ts).command) {
            break;
        }
        scale *= 0.8;
    }
    let mut best = None;
    for speed in SPEEDS {
        let s = shaped(scale, center, speed);
        let asked = ask(&s, truth, dz, h, 10.0 / speed, ts);
        if speed > 1.0 && !within(asked.command) {
            break;
        }
        best = Some((speed, s, asked));
        if asked.share >= TARGET_SHARE && asked.reach >= REACH {
            break;
        }
    }
    let (speed, s, asked) = best.expect("speed 1 is always taken");
    let unchanged = fits && speed == 1.0 && scale == 1.0;
    let trajectory = Trajectory::Sinusoids(s.clone());
    let start = trajectory.at(0.0).x;
    Fitted {
        written: (!unchanged).then_some(s),
        trajectory,
        scale,
        speed,
        share: asked.share,
        command: asked.command,
        reach: asked.reach,
        start,
    }
}

/// The least share of `w_d` (RMS over one period) an estimate's term must carry along the
/// reference to be identified: B's viscous term `B·ẋ_d`, A's friction term `A·S_f(ẋ_d)`.
/// Below it (a model with a trace of damping, a frictionless one) the estimate is left out
/// of the estimates bar: no reference on that stage could tell it apart from zero.
pub const IDENTIFIABLE: f64 = 0.02;

/// The RMS over one period (`period`, sampled at `ts`) of what `trajectory` asks of an
/// axis of truth `truth`: `w_d`, `ẋ_d`, `S_f(ẋ_d)`, the viscous term `B·ẋ_d` and the
/// friction term `A·S_f(ẋ_d)`.
fn rms_terms(trajectory: &Trajectory, truth: &AxisTruth, period: f64, ts: f64) -> [f64; 5] {
    let n = (period / ts).round().max(1.0) as usize;
    let mut sums = [0.0; 5];
    for i in 0..n {
        let r = trajectory.at(i as f64 * ts);
        let sf = rust_ctrl::s_f(r.v);
        let (bv, af) = (truth.b * r.v, truth.a * sf);
        let w = r.a + bv + af - truth.gravity;
        for (s, x) in sums.iter_mut().zip([w, r.v, sf, bv, af]) {
            *s += x * x;
        }
    }
    sums.map(|s| (s / n as f64).sqrt())
}

/// Whether B and A are identifiable along `trajectory` (period `period`, sampled at `ts`) on
/// an axis of truth `truth` (see [`IDENTIFIABLE`]).
pub fn identifiable(trajectory: &Trajectory, truth: &AxisTruth, period: f64, ts: f64) -> [bool; 2] {
    let [w, _, _, bv, af] = rms_terms(trajectory, truth, period, ts);
    let share = |x: f64| if w > 0.0 { x / w } else { 0.0 };
    [share(bv) >= IDENTIFIABLE, share(af) >= IDENTIFIABLE]
}

/// The upper bounds of Ω for B and A at which each one's term would carry a tenth of
/// `w_d` along `trajectory`: the room an estimate that cannot be identified gets, so that it
/// floats instead of being pinned to a box of a truth's width. A box that pins B or A near
/// a truth of (nearly) zero leaves the estimator's correlations to push the dead-zone's
/// intercepts off instead (by 10 % on dm_control's cart-pole with its pole locked; 0.4-2 %
/// with this room).
pub fn room(trajectory: &Trajectory, truth: &AxisTruth, period: f64, ts: f64) -> [f64; 2] {
    let [w, v, sf, _, _] = rms_terms(trajectory, truth, period, ts);
    let cap = |x: f64| if x > 0.0 { 0.1 * w / x } else { 0.0 };
    [cap(v), cap(sf)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(e: f64) -> AxisTruth {
        AxisTruth {
            mass: 10.0,
            b: 1.2,
            a: 0.35,
            e,
            gravity: 0.0,
        }
    }

    #[test]
    fn the_papers_reference_stays_where_it_fits_and_excites() {
        let f = fit(
            Some([-0.05, 0.47]),
            &truth(2.0),
            &DeadZone::EXP1,
            1.14,
            None,
            2e-4,
            40.0,
        );
        assert_eq!(f.written, None);
        assert!(f.share >= TARGET_SHARE, "{f:?}");
        assert_eq!((f.scale, f.speed, f.start), (1.0, 1.0, 0.0));
    }

    #[test]
    fn a_short_travel_and_a_large_e_get_a_scaled_faster_reference_inside_the_margins() {
        let f = fit(
            Some([0.0, 0.3]),
            &truth(4.0),
            &DeadZone::EXP1,
            2.27,
            Some([-10.0, 10.0]),
            2e-4,
            40.0,
        );
        let s = f.written.clone().unwrap();
        assert!(f.speed > 1.0 && f.share >= TARGET_SHARE, "{f:?}");
        let (lo, hi) = f.trajectory.sampled_range(2e-4, 200_000);
        assert!(lo >= 0.03 - 1e-9 && hi <= 0.27 + 1e-9, "[{lo}, {hi}]");
        assert!((f.start - (s.offset - s.terms.iter().map(|t| t.amplitude).sum::<f64>())).abs() < 1e-12);
        assert!(f.command[1] <= 6.0 && f.command[0] >= -6.0, "{f:?}");
    }
}
