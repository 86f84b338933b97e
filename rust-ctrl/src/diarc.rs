//! C3: the desired-compensation DIARC with adaptive dead-zone inverse (Sections II-III).
//! The law (12), (14), (18) itself lives in `law.rs`, shared with C1/C2/C4.
//!
//! ```text
//! x̃ = x − x_d,   s = ẋ̃ + λ·x̃                                                    (12)
//! w_da1 = −(λ·ẋ̃ − ẍ_d) − φ_d·θ̂_p,   φ_d = [−ẋ_d, −S_f(ẋ_d)],  θ̂_p = [B̂, Â]          (14)
//! w_da2 = −d̂_c,   d̂̇_c = Proj(γ·s), |d̂_c| ≤ d_cM                                  (18)
//! w_ds  = −k_s·s                    (k_s = k_s1 + k_s2, constant, as in Section IV)
//! w_d   = w_da1 + w_da2 + w_ds
//! v     = D_I(w_d; θ̂)                                                            (4)-(6)
//! θ̂ = [B, A, m_r, m_r b_r, m_l, m_l b_l] by filtered LS with monitoring (30)-(31), in Ω (38)
//! ```
//!
//! Inputs: reference `(x_d, ẋ_d, ẍ_d)`, measured `(x, ẋ)`. Output: `v` (V). State: θ̂, Γ,
//! `d̂_c`, the estimator's filter, the previous `v` (for the tie rule of (5)-(6)).
//!
//! Order within a tick `k`: (1) the new position `q_k` completes the regression sample at
//! `t_{k−1}`, which updates θ̂ if the monitor allows; (2) the control law uses that θ̂;
//! (3) `d̂_c` integrates `γ·s_k` (explicit Euler), for use from the next tick on.
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::deadzone::inverse_products;
use crate::error::{ParamError, check};
use crate::estimator::{Differences, FilteredLs, LsParams, Sample};
use crate::interface::{Breakdown, Controller, Input, Output, Update};
use crate::law::Law;
use crate::projection::BoxSet;
use crate::s_f;

/// Names of C3's six estimates, in the paper's order.
pub const THETA_NAMES: [&str; 6] = ["B", "A", "m_r", "m_r*b_r", "m_l", "m_l*b_l"];

/// C3's parameters; the defaults are Section IV's values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiarcParams {
    /// Sample period Ts (s).
    pub ts: f64,
    /// λ of (12) (1/s).
    pub lambda: f64,
    /// k_s of w_ds = −k_s·s.
    pub k_s: f64,
    /// γ of (18).
    pub gamma: f64,
    /// d_cM of (18).
    pub d_cm: f64,
    /// H of Lemma 2.
    pub h: f64,
    /// θ̂(0) (= θ_N in the paper).
    pub theta0: [f64; 6],
    /// Ω (38): the lower bounds.
    pub theta_min: [f64; 6],
    /// Ω (38): the upper bounds.
    pub theta_max: [f64; 6],
    /// Diagonal of Γ(0).
    pub gamma0: [f64; 6],
    /// The estimator's settings the paper leaves open.
    pub ls: LsParams,
}

impl Default for DiarcParams {
    fn default() -> Self {
        Self {
            ts: crate::TS_PAPER,
            lambda: 200.0,
            k_s: 200.0,
            gamma: 1000.0,
            d_cm: 2.0,
            h: 0.7,
            theta0: [0.8, 0.23, 1.6, 1.8, 1.8, -1.4],
            theta_min: [0.7, 0.1, 1.2, 1.4, 1.2, -1.8],
            theta_max: [1.0, 0.4, 1.7, 1.9, 1.9, -1.2],
            gamma0: [1000.0; 6],
            ls: LsParams::default(),
        }
    }
}

/// Parameters validated once: what `Diarc::new` keeps.
#[derive(Clone, Debug, PartialEq)]
struct Validated {
    p: DiarcParams,
    omega: BoxSet<6>,
}

impl DiarcParams {
    fn validate(self, prefix: &str) -> Result<Validated, ParamError> {
        let p = self;
        check::positive(&format!("{prefix}.ts"), p.ts)?;
        check::positive(&format!("{prefix}.lambda"), p.lambda)?;
        check::non_negative(&format!("{prefix}.k_s"), p.k_s)?;
        check::non_negative(&format!("{prefix}.gamma"), p.gamma)?;
        check::non_negative(&format!("{prefix}.d_cm"), p.d_cm)?;
        check::positive(&format!("{prefix}.h"), p.h)?;
        p.ls.validate(&format!("{prefix}.ls"))?;
        let omega = BoxSet::new(p.theta_min, p.theta_max, &THETA_NAMES, prefix)?;
        // Assumption 2: slopes and m_r·b_r strictly positive, m_l·b_l strictly negative, over Ω.
        for (i, field) in [
            (2usize, "theta_min[m_r]"),
            (3, "theta_min[m_r*b_r]"),
            (4, "theta_min[m_l]"),
        ] {
            check::positive(&format!("{prefix}.{field}"), p.theta_min[i])?;
        }
        check::negative(&format!("{prefix}.theta_max[m_l*b_l]"), p.theta_max[5])?;
        omega.check_inside(&p.theta0, &THETA_NAMES, &format!("{prefix}.theta0"))?;
        for (i, &g) in p.gamma0.iter().enumerate() {
            check::finite(&format!("{prefix}.gamma0[{i}]"), g)?;
            if g <= 0.0 {
                return Err(ParamError::NotPositiveDefinite {
                    field: format!("{prefix}.gamma0 (Γ(0))"),
                });
            }
        }
        Ok(Validated { p, omega })
    }

    /// Whether Lemma 2 holds for a true dead-zone `dz` (E folded in) with these bounds and
    /// H: `|w_d| ≥ H` must put `v = D_I(w_d)` outside `(b_l, b_r)` for every θ̂ in Ω, i.e.
    /// `(H + (m_r b_r)_min)/m_r,max ≥ b_r` and `(−H + (m_l b_l)_max)/m_l,max ≤ b_l`.
    ///
    /// The paper's proof (Appendix C) bounds `(m_r b_r)_max/m̂_r ≥ b_r`, which needs the true
    /// slope in the denominator; stated with the estimate it holds only under this condition.
    /// For (37) and (39) with (38) and H = 0.7 it holds (the left side exactly: −1.9/1.9 = −1).
    pub fn lemma2_holds_for(&self, dz: &crate::deadzone::DeadZone) -> bool {
        let tol = 1e-12;
        (self.h + self.theta_min[3]) / self.theta_max[2] >= dz.b_r - tol
            && (-self.h + self.theta_max[5]) / self.theta_max[4] <= dz.b_l + tol
    }

    /// Lemma 2's smallest valid H for these bounds: `max{Δ(m_r b_r), Δ(m_l b_l)}`.
    pub fn lemma2_h(&self) -> f64 {
        (self.theta_max[3] - self.theta_min[3]).max(self.theta_max[5] - self.theta_min[5])
    }
}

/// Deliberate defects of C3, to show that the suite's specs catch broken controllers.
/// Set only through `Diarc::with_faults` (feature `faults`, tests only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Faults {
    /// (4) with `−(m b)^` in place of `+(m b)^`: a sign error in the dead-zone inverse.
    pub inverse_sign: bool,
    /// θ̂ not projected onto Ω.
    pub no_projection: bool,
    /// κ₊ and κ₋ exchanged in (4)-(6).
    pub kappa_swapped: bool,
    /// No adaptation at all: θ̂ and d̂_c stay at their initial values.
    pub frozen: bool,
    /// The condition monitor ignored: every sample updates the estimator.
    pub monitor_ignored: bool,
    /// The estimator's velocity regressor `−ẋ` entered as `+ẋ`.
    pub regressor_sign: bool,
    /// `bounds()` reports no Ω (with `no_projection`: a controller that hides that its
    /// estimates leave Ω; the check takes Ω from the scenario).
    pub reports_no_bounds: bool,
    /// `S_f = sign(ẋ)` in place of `(2/π)·atan(900·ẋ)`, in the regressor and the
    /// compensation `Â·S_f(ẋ_d)` of (12).
    pub sign_friction: bool,
    /// k_s halved: a weaker robust feedback `w_ds = −(k_s/2)·s`.
    pub weak_feedback: bool,
    /// Covariance limiting off (ρ_M = ∞): forgetting never stops.
    pub no_covariance_limit: bool,
    /// The condition monitor checks only the newer of the two inputs a sample spans.
    pub monitor_newer_only: bool,
    // Defects of the kind a single-token mutant is not, each moving C3's figures by less
    // than the specs' margins; `rust-ctrl/tests/differential.rs` catches them.
    /// The regression's velocity columns taken at t_k (the backward difference) where the
    /// sample is at t_{k−1} (the central difference).
    pub velocity_at_t_k: bool,
    /// Only the friction column S_f(ẋ) taken at t_k: one column at the wrong sample time.
    pub friction_column_at_t_k: bool,
    /// The filter (26)-(29) advanced twice per sample.
    pub filter_twice: bool,
    /// The newer input counted for both halves of a sample (the older one dropped).
    pub newer_input_twice: bool,
    /// (18) integrated before the law uses d̂_c (the order within a tick): w_da2 takes
    /// this tick's `γ·s` at once instead of from the next tick on.
    pub adapt_before_law: bool,
}

impl Faults {
    /// Whether a defect acts on the regressor.
    #[inline]
    fn in_regression(self) -> bool {
        self.regressor_sign || self.sign_friction || self.friction_column_at_t_k
    }

    /// Whether a defect acts on the sample itself.
    #[inline]
    fn in_sample(self) -> bool {
        self.velocity_at_t_k || self.newer_input_twice
    }

    /// Whether a defect acts on the inverse (4).
    #[inline]
    fn in_inverse(self) -> bool {
        self.inverse_sign || self.kappa_swapped
    }
}

/// sign(x) with sign(0) = 0: the `sign_friction` fault's S_f.
fn sign(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x.signum() }
}

/// C3 (see the module documentation).
#[derive(Clone, Debug)]
pub struct Diarc {
    name: String,
    faults: Faults,
    p: DiarcParams,
    diff: Differences,
    ls: FilteredLs<6>,
    law: Law,
    v_prev: f64,
}

impl Diarc {
    /// C3 named `name` (parameter errors name their fields under it, e.g. `C3.k_s`).
    pub fn new(name: &str, params: DiarcParams) -> Result<Self, ParamError> {
        let Validated { p, omega } = params.validate(name)?;
        let ls = FilteredLs::new(p.ts, p.ls, omega, SVector::from(p.theta0), SVector::from(p.gamma0));
        let law = Law::new(p.lambda, p.k_s, p.gamma, p.d_cm, p.ts);
        Ok(Self {
            name: name.into(),
            faults: Faults::default(),
            diff: Differences::new(p.ts),
            p,
            ls,
            law,
            v_prev: 0.0,
        })
    }

    /// The same controller with deliberate defects (tests of the suite only).
    #[cfg(any(test, feature = "faults"))]
    pub fn with_faults(mut self, faults: Faults) -> Self {
        if faults.no_projection {
            self.ls.disable_projection();
        }
        if faults.no_covariance_limit {
            self.ls.disable_covariance_limit();
        }
        if faults.weak_feedback {
            let p = &self.p;
            self.law = Law::new(p.lambda, 0.5 * p.k_s, p.gamma, p.d_cm, p.ts);
        }
        self.faults = faults;
        self
    }

    /// Its parameters.
    pub fn params(&self) -> &DiarcParams {
        &self.p
    }

    /// The current estimates θ̂.
    pub fn theta(&self) -> [f64; 6] {
        (*self.ls.theta()).into()
    }

    /// The regressor's defects: the sign of −ẋ, sign(ẋ) in place of S_f(ẋ), or S_f at t_k.
    #[cold]
    fn faulty_regression(phi: &mut SVector<f64, 6>, sample: &Sample, f: Faults, ts: f64) {
        if f.regressor_sign {
            phi[0] = -phi[0];
        }
        if f.sign_friction {
            phi[1] = -sign(sample.xdot);
        }
        if f.friction_column_at_t_k {
            // The backward difference (q_k − q_{k−1})/Ts = central + Ts·ẍ/2.
            phi[1] = -s_f(sample.xdot + 0.5 * ts * sample.xddot);
        }
    }

    /// The sample's defects: its velocity at t_k, or the newer input twice.
    #[cold]
    fn faulty_sample(sample: &mut Sample, f: Faults, ts: f64) {
        if f.velocity_at_t_k {
            sample.xdot += 0.5 * ts * sample.xddot;
        }
        if f.newer_input_twice {
            sample.u[1] = sample.u[0];
        }
    }

    /// `sign_friction` in (12): Â·sign(ẋ_d) in place of Â·S_f(ẋ_d).
    #[cold]
    fn faulty_compensation(terms: &mut crate::law::Terms, a_hat: f64, v_d: f64) {
        let delta = a_hat * (sign(v_d) - crate::s_f(v_d));
        terms.w_da1 += delta;
        terms.w_d += delta;
    }

    #[cold]
    fn faulty_inverse(th: &SVector<f64, 6>, w_d: f64, v_prev: f64, f: Faults) -> f64 {
        let sign = if f.inverse_sign { -1.0 } else { 1.0 };
        let plus = crate::deadzone::kappa_plus(w_d, v_prev, th[3] / th[2], th[5] / th[4]) != f.kappa_swapped;
        if plus {
            (w_d + sign * th[3]) / th[2]
        } else {
            (w_d + sign * th[5]) / th[4]
        }
    }

    /// The zero-padded 6-parameter regression of one sample (see [`crate::estimator`]).
    #[inline]
    fn regression(s: &Sample) -> (SVector<f64, 6>, Update) {
        let mut phi = SVector::<f64, 6>::zeros();
        phi[0] = -s.xdot;
        phi[1] = -s_f(s.xdot);
        let mut sides = 0u8;
        for &u in &s.u {
            let col = if u >= 0.0 {
                sides |= 1;
                2
            } else {
                sides |= 2;
                4
            };
            phi[col] += 0.5 * u;
            phi[col + 1] -= 0.5;
        }
        let update = match sides {
            1 => Update::Right,
            2 => Update::Left,
            _ => Update::Both,
        };
        (phi, update)
    }
}

impl Controller for Diarc {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &THETA_NAMES
    }

    fn step(&mut self, input: &Input) -> Output {
        // (1) Estimation with the sample completed by this position.
        let mut update = Update::None;
        let faults = self.faults;
        if let Some(mut sample) = self.diff.push_position(input.measured.x) {
            if faults.in_sample() {
                Self::faulty_sample(&mut sample, faults, self.p.ts);
            }
            let (mut phi, side) = Self::regression(&sample);
            if faults.in_regression() {
                Self::faulty_regression(&mut phi, &sample, faults, self.p.ts);
            }
            let older_sure = sample.sure[1] || faults.monitor_newer_only;
            let sure = faults.monitor_ignored || (sample.sure[0] && older_sure && self.ls.speed_ok(sample.xdot));
            #[cfg(any(test, feature = "faults"))]
            if faults.filter_twice {
                self.ls.filter_only(&phi, sample.xddot, sure);
            }
            if !faults.frozen && self.ls.push(&phi, sample.xddot, sure) {
                update = side;
            }
        }
        let th = *self.ls.theta();

        // (2) The control law (12), (14) and the inverse (4)-(6).
        let mut terms = self.law.terms(input, th[0], th[1], 0.0);
        #[cfg_attr(not(any(test, feature = "faults")), allow(unused_mut))]
        let mut adapt = !faults.frozen;
        #[cfg(any(test, feature = "faults"))]
        if faults.adapt_before_law {
            self.law.adapt(terms.s);
            terms = self.law.terms(input, th[0], th[1], 0.0);
            adapt = false;
        }
        if faults.sign_friction {
            Self::faulty_compensation(&mut terms, th[1], input.reference.v);
        }
        let w_d = terms.w_d;
        let v = if faults.in_inverse() {
            Self::faulty_inverse(&th, w_d, self.v_prev, faults)
        } else {
            inverse_products(th[2], th[3], th[4], th[5], w_d, self.v_prev)
        };

        // (3) Fast adaptation (18), and the history the next tick needs.
        let d_c_used = self.law.d_c;
        if adapt {
            self.law.adapt(terms.s);
        }
        self.diff.push_input(v, w_d.abs() >= self.p.h);
        self.v_prev = v;

        Output {
            v,
            breakdown: Breakdown {
                w_da1: terms.w_da1,
                w_da2: terms.w_da2,
                w_ds: terms.w_ds,
                w_d,
                s: terms.s,
                theta: th.into(),
                n_theta: 6,
                d_c: d_c_used,
                update,
                cov_bound: self.ls.cov_bound(),
            },
        }
    }

    fn reset(&mut self) {
        self.diff.reset();
        self.ls.reset();
        self.law.d_c = 0.0;
        self.v_prev = 0.0;
    }

    fn bounds(&self) -> Option<(&[f64], &[f64])> {
        if self.faults.reports_no_bounds {
            return None;
        }
        Some((&self.p.theta_min, &self.p.theta_max))
    }

    fn lemma2_h(&self) -> Option<f64> {
        Some(self.p.h)
    }

    fn monitors_updates(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deadzone::DeadZone;
    use proptest::prelude::*;

    #[test]
    fn paper_h_satisfies_lemma_2_for_its_bounds() {
        // H = max{1.9 − 1.4, −1.2 − (−1.8)} = 0.6 ≤ 0.7.
        let p = DiarcParams::default();
        assert!((p.lemma2_h() - 0.6).abs() < 1e-12);
        assert!(p.h >= p.lemma2_h());
    }

    /// What C3 reports about itself (the names, Ω, H, θ̂(0), its parameters) is what it was
    /// given. The suite no longer trusts `bounds()` for its bars (Ω comes from the scenario),
    /// but it still compares the two and warns, so a wrong report must be caught here.
    #[test]
    fn what_c3_reports_about_itself_is_what_it_was_given() {
        let mut p = DiarcParams {
            h: 0.9,
            theta0: [0.85, 0.2, 1.5, 1.7, 1.6, -1.5],
            ..DiarcParams::default()
        };
        p.theta_min[0] = 0.6;
        p.theta_max[5] = -1.1;
        let c = Diarc::new("C3", p.clone()).unwrap();
        assert_eq!(c.theta_names(), &["B", "A", "m_r", "m_r*b_r", "m_l", "m_l*b_l"]);
        assert_eq!(c.bounds(), Some((&p.theta_min[..], &p.theta_max[..])));
        assert_eq!(c.lemma2_h(), Some(0.9));
        assert_eq!(c.theta(), p.theta0);
        assert_eq!(c.params(), &p);
    }

    /// Lemma 2's condition at its edges: `(H + (m_r b_r)_min)/m_r,max ≥ b_r` and
    /// `(−H + (m_l b_l)_max)/m_l,max ≤ b_l`, each side failing alone, and the 1e-12 tolerance.
    #[test]
    fn lemma_2_condition_holds_to_its_edges_and_fails_past_them() {
        let p = DiarcParams::default();
        let right = (p.h + p.theta_min[3]) / p.theta_max[2]; // 2.1/1.7 = 1.2353
        let left = (-p.h + p.theta_max[5]) / p.theta_max[4]; // −1.9/1.9 = −1
        let dz = |b_r: f64, b_l: f64| DeadZone::new(1.0, b_r, 1.0, b_l).unwrap();
        assert!(p.lemma2_holds_for(&dz(1.2, -1.0)));
        assert!(p.lemma2_holds_for(&dz(right + 0.5e-12, left)), "within the tolerance");
        assert!(
            !p.lemma2_holds_for(&dz(right + 1e-3, -1.0)),
            "the right side alone fails"
        );
        assert!(!p.lemma2_holds_for(&dz(1.2, left - 1e-3)), "the left side alone fails");
        assert!(p.lemma2_holds_for(&dz(1.2, left + 0.2)));
    }

    /// Drives C3 at rest on its reference (x = x_d = 0, so s = 0 and w_d = ẍ_d exactly) with
    /// the commands `a[k]` as ẍ_d, and returns which regression each tick updated. Each
    /// sample completed at tick k spans the inputs of ticks k−1 and k−2.
    fn update_kinds(c: &mut Diarc, a: &[f64]) -> Vec<Update> {
        a.iter()
            .enumerate()
            .map(|(k, &a)| {
                let input = Input {
                    t: k as f64 * c.p.ts,
                    reference: crate::interface::Reference { x: 0.0, v: 0.0, a },
                    measured: Default::default(),
                };
                let out = c.step(&input);
                assert_eq!(out.breakdown.w_d, a, "w_d = ẍ_d at rest on the reference");
                out.breakdown.update
            })
            .collect()
    }

    /// Which ticks updated the estimates (see [`update_kinds`]).
    fn updates_for(c: &mut Diarc, a: &[f64]) -> Vec<bool> {
        update_kinds(c, a).into_iter().map(|u| u != Update::None).collect()
    }

    /// Lemma 2's monitor: a sample updates only when |w_d| ≥ H at *both* inputs it spans.
    /// The filtered unsure weight starts at 1 (no data yet) and falls below `unsure_tol` =
    /// 0.1 after ln(10)/(Ts/τ_f) ≈ 115 sure samples; from then on one unsure input
    /// (|w_d| = 0.3 < H = 0.7) at tick 200 blocks the sample of tick 201 (its newer input
    /// unsure) and of tick 202 (its older input unsure), and no other: one unsure sample
    /// adds only 0.02 to the filtered weight. Commands that straddle the break points
    /// change side with w_d's sign, and the sample whose inputs lie on both sides updates
    /// both regressions.
    #[test]
    fn the_monitor_needs_both_inputs_of_a_sample_sure() {
        let mut c = Diarc::new("C3", DiarcParams::default()).unwrap();
        let mut a = vec![1.0; 260];
        a[200] = 0.3;
        let up = updates_for(&mut c, &a);
        let first = up.iter().position(|&u| u).unwrap();
        assert!(
            (110..=120).contains(&first),
            "the unsure weight decays from 1: first update at {first}"
        );
        for (k, &u) in up.iter().enumerate().skip(first) {
            assert_eq!(u, k != 201 && k != 202, "tick {k}");
        }
        // Both sides: w_d = +1 until tick 199, then −1 (v from above b̂_r to below b̂_l).
        let mut c = Diarc::new("C3", DiarcParams::default()).unwrap();
        let a: Vec<f64> = (0..210).map(|k| if k < 200 { 1.0 } else { -1.0 }).collect();
        let kinds = update_kinds(&mut c, &a);
        assert_eq!(kinds[200], Update::Right);
        assert_eq!(
            kinds[201],
            Update::Both,
            "the sample spanning inputs 199 and 200 straddles"
        );
        assert_eq!(kinds[202], Update::Left);
        #[cfg(feature = "faults")]
        {
            // The defect that checks only the newer input updates at tick 202 too.
            let mut c = Diarc::new("C3", DiarcParams::default()).unwrap().with_faults(Faults {
                monitor_newer_only: true,
                ..Faults::default()
            });
            let mut a = vec![1.0; 260];
            a[200] = 0.3;
            let up = updates_for(&mut c, &a);
            assert!(!up[201] && up[202]);
        }
    }

    fn bad(f: impl FnOnce(&mut DiarcParams)) -> ParamError {
        let mut p = DiarcParams::default();
        f(&mut p);
        Diarc::new("C3", p).unwrap_err()
    }

    #[test]
    fn invalid_parameters_are_named() {
        assert!(matches!(bad(|p| p.theta_min[0] = 1.5), ParamError::BoundsOrder { field, .. } if field == "C3.B"));
        assert!(
            matches!(bad(|p| p.theta0[2] = 1.8), ParamError::OutsideBounds { field, .. } if field == "C3.theta0[m_r]")
        );
        assert!(
            matches!(bad(|p| { p.theta_min[2] = -0.1; }), ParamError::NotPositive { field, .. } if field == "C3.theta_min[m_r]")
        );
        assert!(
            matches!(bad(|p| { p.theta_min[3] = 0.0; }), ParamError::NotPositive { field, .. } if field == "C3.theta_min[m_r*b_r]")
        );
        assert!(
            matches!(bad(|p| { p.theta_max[5] = 0.1; }), ParamError::NotNegative { field, .. } if field == "C3.theta_max[m_l*b_l]")
        );
        assert!(matches!(
            bad(|p| p.gamma0[3] = 0.0),
            ParamError::NotPositiveDefinite { .. }
        ));
        assert!(matches!(bad(|p| p.ls.alpha = -0.1), ParamError::Negative { field, .. } if field == "C3.ls.alpha"));
        assert!(matches!(bad(|p| p.h = 0.0), ParamError::NotPositive { field, .. } if field == "C3.h"));
        assert!(matches!(bad(|p| p.ts = 0.0), ParamError::NotPositive { field, .. } if field == "C3.ts"));
        assert!(
            matches!(bad(|p| p.lambda = f64::INFINITY), ParamError::NonFinite { field, .. } if field == "C3.lambda")
        );
        assert!(matches!(
            bad(|p| p.theta_max[1] = f64::NAN),
            ParamError::NonFinite { .. }
        ));
    }

    #[test]
    fn params_load_from_toml_with_paper_defaults() {
        let p: DiarcParams = toml::from_str("k_s = 150.0\n[ls]\ntau_f = 0.02\n").unwrap();
        assert_eq!(p.k_s, 150.0);
        assert_eq!(p.lambda, 200.0);
        assert_eq!(p.ls.tau_f, 0.02);
        assert!(toml::from_str::<DiarcParams>("k_z = 1.0").is_err());
    }

    proptest! {
        /// Lemma 2: |w_d| ≥ H puts v outside the true dead band for every θ̂ in Ω, for the
        /// experiments' true dead-zones (37) and (39).
        #[test]
        fn lemma_2_holds_over_omega(
            est in proptest::array::uniform4(0.0f64..=1.0),
            w_mag in 0.7f64..20.0, right in any::<bool>(), exp2 in any::<bool>(),
        ) {
            let p = DiarcParams::default();
            let mut e = [0.0; 4];
            for i in 0..4 {
                e[i] = p.theta_min[i + 2] + est[i] * (p.theta_max[i + 2] - p.theta_min[i + 2]);
            }
            let t = if exp2 { DeadZone::EXP2 } else { DeadZone::EXP1 }.scaled(1.55);
            prop_assert!(p.lemma2_holds_for(&t));
            let w_d = if right { w_mag } else { -w_mag };
            let v = inverse_products(e[0], e[1], e[2], e[3], w_d, 0.0);
            // The left case of (37) is tight: (−0.7 − 1.2)/1.9 = −1 = b_l exactly.
            prop_assert!(v >= t.b_r - 1e-12 || v <= t.b_l + 1e-12, "v = {} inside ({}, {})", v, t.b_l, t.b_r);
        }
    }

    #[test]
    fn lemma_2_needs_the_true_break_points_inside_its_margin() {
        // The proof of Lemma 2 divides by m̂ where b = (m b)/m has the true slope; for a true
        // dead-zone with a slope much smaller than m̂ it fails, and the check says so.
        let p = DiarcParams::default();
        let wide = DeadZone::from_products([1.2, 1.9, 1.2, -1.8]);
        assert!(!p.lemma2_holds_for(&wide));
        let v = inverse_products(1.7, 1.4, 1.9, -1.2, 0.7, 0.0);
        assert!(v < wide.b_r);
    }
}
