//! C1, C2, C4: the DIARC of [`crate::diarc`] adapting the lumped physical parameters
//! `θ = [B, A, E, f_N]` only, with no dead-zone inverse (C1), the inverse fixed at the
//! nominal θ_N (C2), or the inverse of the true dead-zone (C4) (Section IV).
//!
//! The paper does not write out how `E` and `f_N` enter these three laws. The reading
//! chosen here treats the plant as `ẍ = E·u − B·ẋ − A·S_f(ẋ) + f_N` with `u` the motor
//! voltage the controller *believes* it applies (the output of its inverse, if any):
//!
//! ```text
//! w_da1 = −(λ·ẋ̃ − ẍ_d) + B̂·ẋ_d + Â·S_f(ẋ_d) − f̂_N              (14), with f_N added
//! w_d   = w_da1 − d̂_c − k_s·s                                    (acceleration units)
//! u     = w_d / Ê                                                (desired motor voltage, V)
//! v     = u (C1),   v = D_I,fixed(u) (C2, C4)                    (the inverse in volts)
//! ```
//!
//! and identifies `θ` from `ẍ = [−ẋ, −S_f(ẋ), u, 1]·θ` with the same filtered least squares
//! as C3, without condition monitoring (these laws assume the inverse is exact, so no
//! sample is "unsure" to them). Reason: it keeps every gain and filter of C3 (the paper's
//! "same meaning" rule), makes `Ê` a physical motor gain (the paper's Fig. 6 shows
//! Ê = 1.58 m/s²/V, so E is estimated in physical units, not as a factor near 1), and
//! gives C4 a perfect compensation exactly when `Ê = E`.
//!
//! The fixed inverses are in volts, E taken out of the paper's E-folded values: C2 uses
//! θ_N's `[1.6, 1.8, 1.8, −1.4]` divided in slope by `E_N = 1.55` (m_r = 1.032, b_r = 1.125,
//! m_l = 1.161, b_l = −0.778), C4 uses (36) itself.
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::deadzone::DeadZone;
use crate::error::{ParamError, check};
use crate::estimator::{Differences, FilteredLs, LsParams};
use crate::interface::{Breakdown, Controller, Input, Output, Update};
use crate::law::Law;
use crate::projection::BoxSet;
use crate::s_f;

/// Names of the four lumped estimates.
pub const THETA_NAMES: [&str; 4] = ["B", "A", "E", "f_N"];

/// Which dead-zone inverse precedes the motor voltage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case", tag = "kind")]
pub enum InverseMode {
    /// C1: the dead-zone is ignored.
    None,
    /// C2 / C4: a fixed inverse of this dead-zone (in volts, without E).
    Fixed {
        /// The dead-zone inverted.
        dead_zone: DeadZone,
    },
}

/// Parameters of C1/C2/C4; defaults are C1's with Section IV's values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LumpedParams {
    /// Control period Ts (s).
    pub ts: f64,
    /// λ of the sliding variable s = ė + λ·e (1/s).
    pub lambda: f64,
    /// k_s, the robust feedback gain on s.
    pub k_s: f64,
    /// γ, d̂_c's fast adaptation rate (18).
    pub gamma: f64,
    /// d_cM, d̂_c's bound (m/s²).
    pub d_cm: f64,
    /// θ̂(0) = [B, A, E, f_N], Section IV: [0.8, 0.23, 1.55, 0].
    pub theta0: [f64; 4],
    /// Bounds on [B, A, E, f_N]. B and A as in (38); f_N ∈ [−2, 2] m/s² like d̂_c's bound
    /// d_cM.
    ///
    /// E ∈ [1.2, 1.9] m/s²/V. The paper gives no bound on E for C1, C2 and C4. The reading
    /// chosen: (38)'s bounds on the E-folded slopes, m_r ∈ [1.2, 1.7] and m_l ∈ [1.2, 1.9],
    /// bound the same quantity: the gain from the command (V) to the acceleration (m/s²),
    /// which (37) writes as E·m and C1's model, having no dead-zone, writes as E. Section
    /// IV-B says the bounds of Exp. II are "chosen as similar as that of (38)", and an
    /// independent reproduction stops C1's Ê at 1.2 too. The other reading, the identified
    /// 1.55 ± 30 % (E ∈ [1.0, 2.0], a span of its own), is what the outputs test runs
    /// (`tests/it/outputs_unchanged.rs`); C1 ends on the lower bound under both, so its figure
    /// depends on the choice: `--params 'c1,c2,c4.theta_min=[0.7,0.1,1.0,-2.0]' --params
    /// 'c1,c2,c4.theta_max=[1.0,0.4,2.0,2.0]'` runs that reading (docs/src/intro.md gives Table I
    /// under both). The upper bound is never reached (C2's and C4's Ê stay near 1.55); 1.9
    /// keeps every slope of (38) inside.
    pub theta_min: [f64; 4],
    /// The upper bounds on [B, A, E, f_N] (see `theta_min`).
    pub theta_max: [f64; 4],
    /// Diagonal of Γ(0) = 1000·I₄.
    pub gamma0: [f64; 4],
    /// The filtered least squares' settings (as C3's).
    pub ls: LsParams,
    /// The dead-zone inverse: none (C1) or a fixed one (C2, C4).
    pub inverse: InverseMode,
}

impl Default for LumpedParams {
    fn default() -> Self {
        Self {
            ts: crate::TS_PAPER,
            lambda: 200.0,
            k_s: 200.0,
            gamma: 1000.0,
            d_cm: 2.0,
            theta0: [0.8, 0.23, 1.55, 0.0],
            theta_min: [0.7, 0.1, 1.2, -2.0],
            theta_max: [1.0, 0.4, 1.9, 2.0],
            gamma0: [1000.0; 4],
            ls: LsParams::default(),
            inverse: InverseMode::None,
        }
    }
}

impl LumpedParams {
    /// E_N, the identified motor gain that C2's nominal inverse divides out.
    pub const E_NOMINAL: f64 = 1.55;

    /// C1: DIARC ignoring the dead-zone.
    pub fn c1() -> Self {
        Self::default()
    }

    /// C2: inverse fixed at the nominal E-folded products `[m_r, m_r b_r, m_l, m_l b_l]`.
    pub fn c2(nominal_products: [f64; 4]) -> Self {
        let dz = DeadZone::from_products(nominal_products).scaled(1.0 / Self::E_NOMINAL);
        Self {
            inverse: InverseMode::Fixed { dead_zone: dz },
            ..Self::default()
        }
    }

    /// C4: inverse of the true dead-zone (volts, without E).
    pub fn c4(true_dead_zone: DeadZone) -> Self {
        Self {
            inverse: InverseMode::Fixed {
                dead_zone: true_dead_zone,
            },
            ..Self::default()
        }
    }

    fn validate(&self, prefix: &str) -> Result<BoxSet<4>, ParamError> {
        check::positive(&format!("{prefix}.ts"), self.ts)?;
        check::positive(&format!("{prefix}.lambda"), self.lambda)?;
        check::non_negative(&format!("{prefix}.k_s"), self.k_s)?;
        check::non_negative(&format!("{prefix}.gamma"), self.gamma)?;
        check::non_negative(&format!("{prefix}.d_cm"), self.d_cm)?;
        self.ls.validate(&format!("{prefix}.ls"))?;
        let omega = BoxSet::new(self.theta_min, self.theta_max, &THETA_NAMES, prefix)?;
        check::positive(&format!("{prefix}.theta_min[E]"), self.theta_min[2])?;
        omega.check_inside(&self.theta0, &THETA_NAMES, &format!("{prefix}.theta0"))?;
        for (i, &g) in self.gamma0.iter().enumerate() {
            check::finite(&format!("{prefix}.gamma0[{i}]"), g)?;
            if g <= 0.0 {
                return Err(ParamError::NotPositiveDefinite {
                    field: format!("{prefix}.gamma0 (Γ(0))"),
                });
            }
        }
        if let InverseMode::Fixed { dead_zone } = &self.inverse {
            dead_zone.validate(&format!("{prefix}.inverse.dead_zone"))?;
        }
        Ok(omega)
    }
}

/// C1 / C2 / C4 (see the module documentation).
#[derive(Clone, Debug)]
pub struct LumpedDiarc {
    name: String,
    p: LumpedParams,
    diff: Differences,
    ls: FilteredLs<4>,
    law: Law,
    v_prev: f64,
}

impl LumpedDiarc {
    /// The controller named `name` (parameter errors name their fields under it), its
    /// parameters checked.
    pub fn new(name: &str, params: LumpedParams) -> Result<Self, ParamError> {
        let omega = params.validate(name)?;
        let ls = FilteredLs::new(
            params.ts,
            params.ls,
            omega,
            SVector::from(params.theta0),
            SVector::from(params.gamma0),
        );
        let law = Law::new(params.lambda, params.k_s, params.gamma, params.d_cm, params.ts);
        Ok(Self {
            name: name.into(),
            diff: Differences::new(params.ts),
            p: params,
            ls,
            law,
            v_prev: 0.0,
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &LumpedParams {
        &self.p
    }
}

impl Controller for LumpedDiarc {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &THETA_NAMES
    }

    fn step(&mut self, input: &Input) -> Output {
        let p = &self.p;
        let mut update = Update::None;
        if let Some(sample) = self.diff.push_position(input.measured.x) {
            let u_mean = 0.5 * (sample.u[0] + sample.u[1]);
            let phi = SVector::<f64, 4>::new(-sample.xdot, -s_f(sample.xdot), u_mean, 1.0);
            let sure = self.ls.speed_ok(sample.xdot);
            if self.ls.push(&phi, sample.xddot, sure) {
                update = Update::Lumped;
            }
        }
        let th = *self.ls.theta();

        let terms = self.law.terms(input, th[0], th[1], th[3]);
        let w_d = terms.w_d;
        let u = w_d / th[2];
        let v = match &p.inverse {
            InverseMode::None => u,
            InverseMode::Fixed { dead_zone } => dead_zone.inverse(u, self.v_prev),
        };

        let d_c_used = self.law.d_c;
        self.law.adapt(terms.s);
        self.diff.push_input(u, true);
        self.v_prev = v;

        let mut theta = [0.0; 6];
        theta[..4].copy_from_slice(th.as_slice());
        Output {
            v,
            breakdown: Breakdown {
                w_da1: terms.w_da1,
                w_da2: terms.w_da2,
                w_ds: terms.w_ds,
                w_d,
                s: terms.s,
                theta,
                n_theta: 4,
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
        Some((&self.p.theta_min, &self.p.theta_max))
    }

    fn monitors_updates(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What C1/C2/C4 report about themselves is what they were given, and `reset` returns
    /// them to their start.
    #[test]
    fn what_the_lumped_law_reports_is_what_it_was_given() {
        assert_eq!(LumpedParams::c1(), LumpedParams::default());
        assert_eq!(LumpedParams::c1().inverse, InverseMode::None);
        let mut p = LumpedParams::c1();
        p.theta_min[0] = 0.55;
        p.theta_max[3] = 1.5;
        let mut c = LumpedDiarc::new("C1", p.clone()).unwrap();
        assert_eq!(c.params(), &p);
        assert_eq!(c.theta_names(), &["B", "A", "E", "f_N"]);
        assert_eq!(c.bounds(), Some((&p.theta_min[..], &p.theta_max[..])));
        // A few ticks away from the reference move d̂_c and the estimates; reset undoes it.
        let start = c.step(&crate::interface::input_at(0.0, 0.0, Default::default()));
        for k in 0..400 {
            let r = crate::interface::Reference { x: 0.0, v: 0.0, a: 3.0 };
            c.step(&crate::interface::input_at(1e-5 * k as f64, 1e-3, r));
        }
        c.reset();
        assert_eq!(c.step(&crate::interface::input_at(0.0, 0.0, Default::default())), start);
    }

    #[test]
    fn c2_nominal_inverse_in_volts() {
        let p = LumpedParams::c2([1.6, 1.8, 1.8, -1.4]);
        let InverseMode::Fixed { dead_zone } = p.inverse else {
            panic!("C2 has an inverse")
        };
        assert!((dead_zone.m_r - 1.6 / 1.55).abs() < 1e-12);
        assert!((dead_zone.b_r - 1.125).abs() < 1e-12);
        assert!((dead_zone.b_l + 1.4 / 1.8).abs() < 1e-12);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let mut p = LumpedParams::c1();
        p.theta0[2] = 2.5;
        assert!(
            matches!(LumpedDiarc::new("C1", p).unwrap_err(), ParamError::OutsideBounds { field, .. } if field == "C1.theta0[E]")
        );
        let mut p = LumpedParams::c4(DeadZone {
            m_r: 0.9,
            b_r: -1.2,
            m_l: 1.0,
            b_l: -1.0,
        });
        p.ts = 2e-4;
        assert!(
            matches!(LumpedDiarc::new("C4", p).unwrap_err(), ParamError::NotPositive { field, .. } if field == "C4.inverse.dead_zone.b_r")
        );
        let p = LumpedParams {
            gamma0: [1.0, 1.0, -1.0, 1.0],
            ..LumpedParams::c1()
        };
        assert!(matches!(
            LumpedDiarc::new("C1", p).unwrap_err(),
            ParamError::NotPositiveDefinite { .. }
        ));
    }
}
