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
        // `Faults` is a unit struct without the `faults` feature: one line for both builds.
        #[allow(clippy::default_constructed_unit_structs)]
        let faults = Faults::default();
        Ok(Self {
            name: name.into(),
            faults,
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
            faults.sample(&mut sample, self.p.ts);
            let (mut phi, side) = Self::regression(&sample);
            faults.regression(&mut phi, &sample, self.p.ts);
            let older_sure = sample.sure[1] || faults.monitor_newer_only();
            let sure = faults.monitor_ignored() || (sample.sure[0] && older_sure && self.ls.speed_ok(sample.xdot));
            #[cfg(any(test, feature = "faults"))]
            if faults.filter_twice {
                self.ls.filter_only(&phi, sample.xddot, sure);
            }
            if !faults.frozen() && self.ls.push(&phi, sample.xddot, sure) {
                update = side;
            }
        }
        let th = *self.ls.theta();

        // (2) The control law (12), (14) and the inverse (4)-(6).
        let mut terms = self.law.terms(input, th[0], th[1], 0.0);
        #[cfg_attr(not(any(test, feature = "faults")), allow(unused_mut))]
        let mut adapt = !faults.frozen();
        #[cfg(any(test, feature = "faults"))]
        if faults.adapt_before_law {
            self.law.adapt(terms.s);
            terms = self.law.terms(input, th[0], th[1], 0.0);
            adapt = false;
        }
        faults.compensation(&mut terms, th[1], input.reference.v);
        let w_d = terms.w_d;
        let v = faults
            .inverse(&th, w_d, self.v_prev)
            .unwrap_or_else(|| inverse_products(th[2], th[3], th[4], th[5], w_d, self.v_prev));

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
        if self.faults.reports_no_bounds() {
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

mod faults;
#[cfg(any(test, feature = "faults"))]
pub use faults::Faults;
#[cfg(not(any(test, feature = "faults")))]
use faults::Faults;

#[cfg(test)]
mod tests;
