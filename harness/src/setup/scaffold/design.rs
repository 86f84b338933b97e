//! The numbers `init` writes for C3, C2 and C1 (the module comment of [`super`] argues
//! each): Ω from the truths over the payload range, θ(0) off the truth as the paper's θ_N is
//! off (37), H from Lemma 2, and C1's and C2's lumped start, Ω and fixed inverse.
use rust_ctrl::DeadZone;

use super::write::round;
use super::{MARGIN, NOMINAL_RATIOS};
use crate::measure::truth::Lemma2;
use crate::plant::model::AxisTruth;

/// What the scenario's controllers are given.
#[derive(Clone, Debug)]
pub(super) struct Design {
    /// C3's Ω.
    pub lo: [f64; 6],
    pub hi: [f64; 6],
    /// C3's θ(0).
    pub theta0: [f64; 6],
    /// Lemma 2 for that Ω (with H = 1, for its bounds) and C3's H.
    pub lemma: Lemma2,
    pub h: f64,
    /// C1's and C2's [B, A, E, f_N]: start, Ω.
    pub l0: [f64; 4],
    pub l_lo: [f64; 4],
    pub l_hi: [f64; 4],
    /// C2's fixed inverse: θ(0)'s dead-zone, in volts.
    pub nominal: DeadZone,
}

impl Design {
    /// Opens Ω for the estimates the reference cannot identify (`which`: B, A) to
    /// `[0, max(hi, room)]` (see [`super::reference::room`]), C1's and C2's alike.
    pub(super) fn widen(&mut self, which: [bool; 2], room: [f64; 2]) {
        for i in 0..2 {
            if which[i] {
                let hi = round(self.hi[i].max(room[i]));
                (self.lo[i], self.hi[i]) = (0.0, hi);
                (self.l_lo[i], self.l_hi[i]) = (0.0, hi);
            }
        }
    }

    /// The design for the dead-zone `dz` on an axis whose truth is `t0` bare, `t1` with the
    /// largest payload and `mid` with half of it.
    pub(super) fn new(dz: &DeadZone, t0: &AxisTruth, t1: &AxisTruth, mid: &AxisTruth) -> Self {
        let th0 = t0.theta(dz);
        let th1 = t1.theta(dz);
        let mid = mid.theta(dz);
        let mut lo = [0.0f64; 6];
        let mut hi = [0.0f64; 6];
        for i in 0..6 {
            let (a, b) = (th0[i].min(th1[i]), th0[i].max(th1[i]));
            let m = MARGIN * th0[i].abs().max(th1[i].abs());
            lo[i] = round(a - m);
            hi[i] = round(b + m);
        }
        // Assumption 2's signs, and B, A ≥ 0.
        lo[0] = lo[0].max(0.0);
        lo[1] = lo[1].max(0.0);
        for i in [2, 3, 4] {
            lo[i] = lo[i].max(round(0.5 * th0[i].min(th1[i])));
        }
        hi[5] = hi[5].min(round(0.5 * th0[5].max(th1[5])));
        let mut theta0 = [0.0; 6];
        for i in 0..6 {
            theta0[i] = round((mid[i] * NOMINAL_RATIOS[i]).clamp(lo[i], hi[i]));
        }
        let names: Vec<String> = rust_ctrl::diarc::THETA_NAMES.iter().map(|s| s.to_string()).collect();
        let bounds = Some((lo.to_vec(), hi.to_vec()));
        let lemma = Lemma2::of(&names, dz, &bounds, Some(1.0)).expect("C3's names and bounds");
        let h = (lemma.bound * 1.05 * 100.0).ceil() / 100.0;
        // C1/C2: [B, A, E, f_N] identified on the unloaded axis; Ω as C3's for B and A, E over
        // the payload range with the paper's ±30 %, f_N around gravity's ±d_cM.
        let l0 = [round(t0.b), round(t0.a), round(t0.e), round(t0.gravity)];
        let e_lo = round(0.7 * t0.e.min(t1.e));
        let e_hi = round(1.3 * t0.e.max(t1.e));
        let l_lo = [lo[0], lo[1], e_lo, round(t0.gravity.min(t1.gravity) - 2.0)];
        let l_hi = [hi[0], hi[1], e_hi, round(t0.gravity.max(t1.gravity) + 2.0)];
        let nominal = DeadZone::from_products([theta0[2], theta0[3] + t0.gravity, theta0[4], theta0[5] + t0.gravity])
            .scaled(1.0 / t0.e);
        Self {
            lo,
            hi,
            theta0,
            lemma,
            h,
            l0,
            l_lo,
            l_hi,
            nominal,
        }
    }
}
