//! Dead-zone model `D` (2) and its inverse `D_I` (4)-(6).
//!
//! ```text
//!            ⎧ m_r·v − m_r·b_r   v ≥ b_r
//! w = D(v) = ⎨ 0                 b_l < v < b_r                                      (2)
//!            ⎩ m_l·v − m_l·b_l   v ≤ b_l
//!
//! v = D_I(w_d) = κ₊·(w_d + (m_r b_r)^)/m̂_r + κ₋·(w_d + (m_l b_l)^)/m̂_l              (4)
//! κ₊ = 1 if w_d > 0, or w_d = 0 and |v(t₋) − b̂_l| ≥ |v(t₋) − b̂_r|;  κ₋ = 1 − κ₊     (5)-(6)
//! ```
//!
//! Signs (Assumption 1): `m_r, m_l, b_r > 0`, `b_l < 0`. The parameters are stored as the
//! products of the paper's θ (`m_r`, `m_r·b_r`, `m_l`, `m_l·b_l`) because those are what the
//! estimator identifies; break points are derived. With the true parameters
//! `D(D_I(w)) = w` for every `w`.
use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};

/// A dead-zone (2), in the parameterisation `[m_r, m_r·b_r, m_l, m_l·b_l]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeadZone {
    /// Right slope `m_r` (> 0).
    pub m_r: f64,
    /// Right break point `b_r` (> 0), V.
    pub b_r: f64,
    /// Left slope `m_l` (> 0).
    pub m_l: f64,
    /// Left break point `b_l` (< 0), V.
    pub b_l: f64,
}

impl DeadZone {
    /// Validates the signs of Assumption 1.
    pub fn new(m_r: f64, b_r: f64, m_l: f64, b_l: f64) -> Result<Self, ParamError> {
        let dz = Self { m_r, b_r, m_l, b_l };
        dz.validate("dead_zone")?;
        Ok(dz)
    }

    /// Checks the signs of Assumption 1, naming fields under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check::positive(&format!("{prefix}.m_r"), self.m_r)?;
        check::positive(&format!("{prefix}.b_r"), self.b_r)?;
        check::positive(&format!("{prefix}.m_l"), self.m_l)?;
        check::negative(&format!("{prefix}.b_l"), self.b_l)?;
        Ok(())
    }

    /// From the paper's dead-zone part of θ, `[m_r, m_r·b_r, m_l, m_l·b_l]`.
    pub fn from_products(p: [f64; 4]) -> Self {
        Self {
            m_r: p[0],
            b_r: p[1] / p[0],
            m_l: p[2],
            b_l: p[3] / p[2],
        }
    }

    /// The paper's dead-zone part of θ, `[m_r, m_r·b_r, m_l, m_l·b_l]`.
    pub fn products(&self) -> [f64; 4] {
        [self.m_r, self.m_r * self.b_r, self.m_l, self.m_l * self.b_l]
    }

    /// The same dead-zone with its slopes multiplied by a gain (the paper folds `E` in: (36)→(37)).
    pub fn scaled(&self, gain: f64) -> Self {
        Self {
            m_r: self.m_r * gain,
            b_r: self.b_r,
            m_l: self.m_l * gain,
            b_l: self.b_l,
        }
    }

    /// Eq. (36): the unknown, unequal-slope dead-zone of Experiment I (without E).
    pub const EXP1: Self = Self {
        m_r: 0.9,
        b_r: 1.2,
        m_l: 1.0,
        b_l: -1.0,
    };
    /// Eq. (39) divided by E = 1.55: the equal-slope dead-zone of Experiment II.
    pub const EXP2: Self = Self {
        m_r: 0.9,
        b_r: 1.2,
        m_l: 0.9,
        b_l: -1.0,
    };

    /// `w = D(v)`, eq. (2).
    #[inline]
    pub fn apply(&self, v: f64) -> f64 {
        if v >= self.b_r {
            self.m_r * (v - self.b_r)
        } else if v <= self.b_l {
            self.m_l * (v - self.b_l)
        } else {
            0.0
        }
    }

    /// `v = D_I(w_d)`, eqs. (4)-(6); `v_prev` is `v(t₋)`, used only for the tie at `w_d = 0`.
    #[inline]
    pub fn inverse(&self, w_d: f64, v_prev: f64) -> f64 {
        inverse_products(
            self.m_r,
            self.m_r * self.b_r,
            self.m_l,
            self.m_l * self.b_l,
            w_d,
            v_prev,
        )
    }
}

/// `κ₊(w_d)` of eq. (5) for estimated break points `b̂_r`, `b̂_l`.
#[inline]
pub fn kappa_plus(w_d: f64, v_prev: f64, b_r: f64, b_l: f64) -> bool {
    w_d > 0.0 || (w_d == 0.0 && (v_prev - b_l).abs() >= (v_prev - b_r).abs())
}

/// The inverse (4) from the estimated products `m̂_r`, `(m_r b_r)^`, `m̂_l`, `(m_l b_l)^`.
#[inline]
pub fn inverse_products(m_r: f64, mb_r: f64, m_l: f64, mb_l: f64, w_d: f64, v_prev: f64) -> f64 {
    if kappa_plus(w_d, v_prev, mb_r / m_r, mb_l / m_l) {
        (w_d + mb_r) / m_r
    } else {
        (w_d + mb_l) / m_l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tie rule of (5) at w_d = 0, with break points that only the right arithmetic
    /// gives (b̂_r = 1.08/0.9 = 1.2, b̂_l = −1.08/1.2 = −0.9), and the products with
    /// b_l ≠ −1 (with b_l = −1, m_l·b_l and m_l/b_l agree, so a mutant swapping them would
    /// survive).
    #[test]
    fn the_tie_rule_picks_the_nearer_break_point() {
        // v_prev = 0.12 is nearer b̂_l (1.02 away) than b̂_r (1.08): κ₋, v = b̂_l.
        assert_eq!(inverse_products(0.9, 1.08, 1.2, -1.08, 0.0, 0.12), -1.08 / 1.2);
        // v_prev = 0.2 is nearer b̂_r (1.0) than b̂_l (1.1): κ₊, v = b̂_r.
        assert_eq!(inverse_products(0.9, 1.08, 1.2, -1.08, 0.0, 0.2), 1.08 / 0.9);
        assert!(!kappa_plus(0.0, 0.12, 1.2, -0.9) && kappa_plus(0.0, 0.2, 1.2, -0.9));
        let dz = DeadZone {
            m_r: 0.9,
            b_r: 1.2,
            m_l: 1.2,
            b_l: -0.9,
        };
        assert_eq!(dz.products(), [0.9, 0.9 * 1.2, 1.2, 1.2 * -0.9]);
    }
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn exp1_folded_with_e_is_eq_37() {
        let p = DeadZone::EXP1.scaled(1.55).products();
        let want = [1.395, 1.674, 1.55, -1.55];
        for i in 0..4 {
            assert_relative_eq!(p[i], want[i], max_relative = 1e-12);
        }
    }

    #[test]
    fn dead_band_gives_zero_and_slopes_outside() {
        let dz = DeadZone::EXP1;
        assert_eq!(dz.apply(0.0), 0.0);
        assert_eq!(dz.apply(1.19), 0.0);
        assert_eq!(dz.apply(-0.99), 0.0);
        assert_relative_eq!(dz.apply(2.2), 0.9, max_relative = 1e-12);
        assert_relative_eq!(dz.apply(-2.0), -1.0, max_relative = 1e-12);
    }

    #[test]
    fn tie_at_zero_follows_previous_v() {
        let dz = DeadZone::EXP1;
        // v(t₋) near b_r: stays on the right break point; near b_l: on the left one.
        assert_relative_eq!(dz.inverse(0.0, 1.0), 1.2, max_relative = 1e-12);
        assert_relative_eq!(dz.inverse(0.0, -0.8), -1.0, max_relative = 1e-12);
        // Equidistant: κ₊ wins (≥ in (5)).
        assert_relative_eq!(dz.inverse(0.0, 0.1), 1.2, max_relative = 1e-12);
    }

    #[test]
    fn new_rejects_wrong_signs() {
        assert!(matches!(
            DeadZone::new(0.9, 1.2, 1.0, 1.0),
            Err(ParamError::NotNegative { .. })
        ));
        assert!(matches!(
            DeadZone::new(-0.9, 1.2, 1.0, -1.0),
            Err(ParamError::NotPositive { .. })
        ));
        assert!(matches!(
            DeadZone::new(0.9, f64::NAN, 1.0, -1.0),
            Err(ParamError::NonFinite { .. })
        ));
    }

    proptest! {
        #[test]
        fn d_of_inverse_is_identity(
            m_r in 0.1f64..5.0, b_r in 0.01f64..3.0, m_l in 0.1f64..5.0, b_l in -3.0f64..-0.01,
            w in -20.0f64..20.0, v_prev in -5.0f64..5.0,
        ) {
            let dz = DeadZone { m_r, b_r, m_l, b_l };
            let v = dz.inverse(w, v_prev);
            prop_assert!((dz.apply(v) - w).abs() <= 1e-9 * (1.0 + w.abs()));
        }
    }
}
