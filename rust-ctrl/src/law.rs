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
