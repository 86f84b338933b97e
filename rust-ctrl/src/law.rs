//! The desired-compensation DIARC law shared by C3 and C1/C2/C4, eqs. (12), (14), (18):
//!
//! ```text
//! x̃ = x − x_d,   s = ẋ̃ + λ·x̃
//! w_da1 = −(λ·ẋ̃ − ẍ_d) + B̂·ẋ_d + Â·S_f(ẋ_d) − f̂_N      (f̂_N = 0 for C3, whose θ has none)
//! w_da2 = −d̂_c,   w_ds = −k_s·s,   w_d = w_da1 + w_da2 + w_ds
//! d̂_c ← Proj(d̂_c + Ts·γ·s),  |d̂_c| ≤ d_cM                                    (18)
//! ```
//!
//! The regressor φ_d = [−ẋ_d, −S_f(ẋ_d)] uses the desired trajectory only (the "desired
//! compensation"), so measurement noise enters through `s` alone.
use crate::interface::{Input, Reference};
use crate::projection::dc_step;
use crate::s_f;

/// Gains of the law and the fast-adaptation state `d̂_c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Law {
    pub lambda: f64,
    pub k_s: f64,
    pub gamma: f64,
    pub d_cm: f64,
    pub ts: f64,
    pub d_c: f64,
}

/// The terms of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Terms {
    pub s: f64,
    pub w_da1: f64,
    pub w_da2: f64,
    pub w_ds: f64,
    pub w_d: f64,
}

impl Law {
    pub fn new(lambda: f64, k_s: f64, gamma: f64, d_cm: f64, ts: f64) -> Self {
        Self {
            lambda,
            k_s,
            gamma,
            d_cm,
            ts,
            d_c: 0.0,
        }
    }

    /// The law's terms with estimates `b`, `a` and the nominal force `f_n`.
    #[inline]
    pub fn terms(&self, input: &Input, b: f64, a: f64, f_n: f64) -> Terms {
        let r: &Reference = &input.reference;
        let e = input.measured.x - r.x;
        let edot = input.measured.v - r.v;
        let s = edot + self.lambda * e;
        let w_da1 = -(self.lambda * edot - r.a) + b * r.v + a * s_f(r.v) - f_n;
        let w_da2 = -self.d_c;
        let w_ds = -self.k_s * s;
        Terms {
            s,
            w_da1,
            w_da2,
            w_ds,
            w_d: w_da1 + w_da2 + w_ds,
        }
    }

    /// Fast adaptation (18) with this tick's `s` (explicit Euler: used from the next tick).
    #[inline]
    pub fn adapt(&mut self, s: f64) {
        self.d_c = dc_step(self.d_c, self.gamma, s, self.ts, self.d_cm);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::input_at as input;
    use approx::assert_relative_eq;

    #[test]
    fn the_terms_are_eqs_12_and_14_term_by_term() {
        let law = Law::new(200.0, 50.0, 1000.0, 2.0, 2e-4);
        let r = Reference {
            x: 0.1,
            v: 0.3,
            a: -0.5,
        };
        // x̃ = 2 µm, ẋ̃ = −1 mm/s.
        let (x, v) = (0.1 + 2e-6, 0.3 - 1e-3);
        let t = law.terms(&input(x, v, r), 0.8, 0.23, 0.05);
        let (e, edot) = (x - r.x, v - r.v);
        let s = edot + 200.0 * e;
        assert_relative_eq!(s, -1e-3 + 200.0 * 2e-6, epsilon = 1e-12);
        assert_relative_eq!(t.s, s, epsilon = 1e-15);
        let w_da1 = -(200.0 * edot - (-0.5)) + 0.8 * 0.3 + 0.23 * s_f(0.3) - 0.05;
        assert_relative_eq!(t.w_da1, w_da1, epsilon = 1e-12);
        assert_eq!(t.w_da2, 0.0);
        assert_relative_eq!(t.w_ds, -50.0 * s, epsilon = 1e-15);
        assert_relative_eq!(t.w_d, t.w_da1 + t.w_da2 + t.w_ds, epsilon = 1e-15);
    }

    #[test]
    fn on_the_reference_the_law_is_the_desired_compensation_alone() {
        let law = Law::new(200.0, 200.0, 1000.0, 2.0, 2e-4);
        let r = Reference {
            x: 0.2,
            v: -0.1,
            a: 0.7,
        };
        let t = law.terms(&input(0.2, -0.1, r), 0.8, 0.23, 0.0);
        assert_eq!((t.s, t.w_ds), (0.0, 0.0));
        assert_relative_eq!(t.w_d, 0.7 - 0.8 * 0.1 + 0.23 * s_f(-0.1), epsilon = 1e-15);
    }

    #[test]
    fn fast_adaptation_integrates_gamma_s_and_stays_within_d_cm() {
        let mut law = Law::new(200.0, 200.0, 1000.0, 2.0, 2e-4);
        law.adapt(0.5);
        assert_relative_eq!(law.d_c, 2e-4 * 1000.0 * 0.5, epsilon = 1e-15);
        assert_relative_eq!(
            law.terms(&input(0.0, 0.0, Reference::default()), 0.0, 0.0, 0.0).w_da2,
            -0.1,
            epsilon = 1e-15
        );
        for _ in 0..1000 {
            law.adapt(10.0);
        }
        assert!(law.d_c <= 2.0 && law.d_c > 1.99, "{}", law.d_c);
        for _ in 0..2000 {
            law.adapt(-10.0);
        }
        assert!(law.d_c >= -2.0 && law.d_c < -1.99, "{}", law.d_c);
    }
}
