//! C5: the robust adaptive law (40) of the paper's reference \[18\], for a symmetric dead-zone
//! modelled as `D(v) = m·v + d(v)` with a bounded `d`.
//!
//! ```text
//! z₁ = x̃ = x − x_d,   z₂ = ż₁ + c₁·z₁
//! w_d = ẍ_d − c₁·ż₁ − φ·θ̂_p − c₂·z₂ − z₁ − sgn(z₂)·D̂,   φ = [−ẋ, −S_f(ẋ)]             (40)
//! v = ê·w_d
//! ê̇ = −β·w_d·z₂,   θ̂̇_p = Γ·φᵀ·z₂,   D̂̇ = μ·|z₂|
//! ```
//!
//! Section IV: c₁ = 100, c₂ = 120, μ = 1000, Γ = 10·I₂, β = 10, ê(0) = 1/1.4, D̂(0) = 0,
//! θ̂_p(0) = [0.8, 0.23], v(0) = 0 (the first tick outputs 0). The adaptation is integrated
//! by explicit Euler at Ts, after the output of the tick is formed.
//!
//! **Deviation, selectable**: read literally, `ê` is free, and in a sampled loop it drifts
//! upward until the loop goes unstable (about 10 s into trajectory (35)). The default
//! (`e_projection = true`, `[e_min, e_max] = [1/1.9, 1/1.2]`) projects ê onto the bounds
//! that (38) implies for the inverse slope `1/m` (m ∈ [1.2, 1.9], E folded in), which keeps
//! it stable; `e_projection = false` is the literal law. `D̂` is left literal: it only grows, so C5's error grows with
//! run length.
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::interface::{Breakdown, Controller, Input, Output, Update};
use crate::s_f;

/// The names of C5's estimates: B and A (θ̂_p), the inverse slope ê, the bound D̂.
pub const THETA_NAMES: [&str; 4] = ["B", "A", "e", "D"];

/// C5's parameters (Section IV's values by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobustParams {
    /// Control period Ts (s).
    pub ts: f64,
    /// c₁ of z₂ = ż₁ + c₁·z₁ (1/s).
    pub c1: f64,
    /// c₂, the feedback gain on z₂ (1/s).
    pub c2: f64,
    /// μ, D̂'s adaptation rate.
    pub mu: f64,
    /// Diagonal of Γ.
    pub gamma: [f64; 2],
    /// β, ê's adaptation rate.
    pub beta: f64,
    /// ê(0).
    pub e0: f64,
    /// D̂(0).
    pub d0: f64,
    /// θ̂_p(0) = [B, A].
    pub theta_p0: [f64; 2],
    /// Project ê onto `[e_min, e_max]` (the safeguard); `false` is the literal law (40).
    pub e_projection: bool,
    /// ê's lower bound, where projected.
    pub e_min: f64,
    /// ê's upper bound.
    pub e_max: f64,
}

impl Default for RobustParams {
    fn default() -> Self {
        Self {
            ts: crate::TS_PAPER,
            c1: 100.0,
            c2: 120.0,
            mu: 1000.0,
            gamma: [10.0, 10.0],
            beta: 10.0,
            e0: 1.0 / 1.4,
            d0: 0.0,
            theta_p0: [0.8, 0.23],
            e_projection: true,
            e_min: 1.0 / 1.9,
            e_max: 1.0 / 1.2,
        }
    }
}

/// C5: the robust adaptive law (40) (see the module comment).
#[derive(Clone, Debug)]
pub struct RobustAdaptive {
    name: String,
    p: RobustParams,
    gamma: SMatrix<f64, 2, 2>,
    e_hat: f64,
    d_hat: f64,
    theta_p: SVector<f64, 2>,
    first: bool,
}

impl RobustAdaptive {
    /// C5 named `name` (parameter errors name their fields under it, e.g. `C5.mu`).
    pub fn new(name: &str, params: RobustParams) -> Result<Self, ParamError> {
        let n = name;
        check::positive(&format!("{n}.ts"), params.ts)?;
        check::positive(&format!("{n}.c1"), params.c1)?;
        check::positive(&format!("{n}.c2"), params.c2)?;
        check::non_negative(&format!("{n}.mu"), params.mu)?;
        check::non_negative(&format!("{n}.beta"), params.beta)?;
        check::finite(&format!("{n}.e0"), params.e0)?;
        check::non_negative(&format!("{n}.d0"), params.d0)?;
        crate::error::check::all_finite(&format!("{n}.theta_p0"), &params.theta_p0)?;
        for (i, &g) in params.gamma.iter().enumerate() {
            check::finite(&format!("{n}.gamma[{i}]"), g)?;
            if g <= 0.0 {
                return Err(ParamError::NotPositiveDefinite {
                    field: format!("{n}.gamma (Γ)"),
                });
            }
        }
        if params.e_projection {
            let (lo, hi) = (params.e_min, params.e_max);
            check::positive(&format!("{n}.e_min"), lo)?;
            check::finite(&format!("{n}.e_max"), hi)?;
            if lo > hi {
                return Err(ParamError::BoundsOrder {
                    field: format!("{n}.e"),
                    min: lo,
                    max: hi,
                });
            }
            if params.e0 < lo || params.e0 > hi {
                return Err(ParamError::OutsideBounds {
                    field: format!("{n}.e0"),
                    value: params.e0,
                    min: lo,
                    max: hi,
                });
            }
        }
        let gamma = SMatrix::from_diagonal(&SVector::from(params.gamma));
        let mut c = Self {
            name: n.into(),
            p: params,
            gamma,
            e_hat: 0.0,
            d_hat: 0.0,
            theta_p: SVector::zeros(),
            first: true,
        };
        c.reset();
        Ok(c)
    }
}

impl Controller for RobustAdaptive {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &THETA_NAMES
    }

    fn step(&mut self, input: &Input) -> Output {
        let p = &self.p;
        let r = &input.reference;
        let (x, xdot) = (input.measured.x, input.measured.v);
        let z1 = x - r.x;
        let z1dot = xdot - r.v;
        let z2 = z1dot + p.c1 * z1;
        let phi = SVector::<f64, 2>::new(-xdot, -s_f(xdot));
        let sgn = if z2 > 0.0 {
            1.0
        } else if z2 < 0.0 {
            -1.0
        } else {
            0.0
        };
        let w_da1 = r.a - p.c1 * z1dot - phi.dot(&self.theta_p);
        let w_ds = -p.c2 * z2 - z1;
        let w_da2 = -sgn * self.d_hat;
        let w_d = w_da1 + w_ds + w_da2;
        let v = if self.first { 0.0 } else { self.e_hat * w_d };
        self.first = false;

        let (e_used, d_used, th_used) = (self.e_hat, self.d_hat, self.theta_p);
        self.e_hat += p.ts * (-p.beta * w_d * z2);
        if p.e_projection {
            self.e_hat = self.e_hat.clamp(p.e_min, p.e_max);
        }
        self.theta_p += self.gamma * phi * (z2 * p.ts);
        self.d_hat += p.ts * p.mu * z2.abs();

        Output {
            v,
            breakdown: Breakdown {
                w_da1,
                w_da2,
                w_ds,
                w_d,
                s: z2,
                theta: [th_used[0], th_used[1], e_used, d_used, 0.0, 0.0],
                n_theta: 4,
                d_c: d_used,
                update: Update::None,
                cov_bound: 0.0,
            },
        }
    }

    fn reset(&mut self) {
        self.e_hat = self.p.e0;
        self.d_hat = self.p.d0;
        self.theta_p = SVector::from(self.p.theta_p0);
        self.first = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::{Reference, input_at as input};
    use approx::assert_relative_eq;

    #[test]
    fn the_first_tick_outputs_zero_and_then_v_is_e_hat_times_w_d() {
        let mut c = RobustAdaptive::new("C5", RobustParams::default()).unwrap();
        let r = Reference { x: 0.1, v: 0.2, a: 0.3 };
        assert_eq!(c.step(&input(0.1, 0.2, r)).v, 0.0);
        let e_hat = c.step(&input(0.1, 0.2, r)).breakdown.theta[2];
        let out = c.step(&input(0.1 + 1e-6, 0.2, r));
        assert_relative_eq!(out.v, out.breakdown.theta[2] * out.breakdown.w_d, epsilon = 1e-15);
        assert!(e_hat > 0.0);
    }

    /// The robust term −sign(z₂)·D̂ of (40) on each side of z₂ = 0 and at 0, once D̂ has
    /// grown (D̂' = μ|z₂|), and the names of the estimates.
    #[test]
    fn the_switching_term_follows_the_sign_of_z2() {
        let mut c = RobustAdaptive::new("C5", RobustParams::default()).unwrap();
        assert_eq!(c.theta_names(), &["B", "A", "e", "D"]);
        let r = Reference { x: 0.1, v: 0.0, a: 0.0 };
        for _ in 0..50 {
            c.step(&input(0.1 + 1e-4, 0.0, r));
        }
        let term = |c: &mut RobustAdaptive, x: f64| {
            let b = c.step(&input(x, 0.0, r)).breakdown;
            (b.w_da2, b.theta[3])
        };
        let (w, d) = term(&mut c, 0.1 + 1e-6);
        assert!(d > 0.0);
        assert_eq!(w, -d, "z₂ > 0");
        let (w, d) = term(&mut c, 0.1 - 1e-6);
        assert_eq!(w, d, "z₂ < 0");
        let (w, _) = term(&mut c, 0.1);
        assert_eq!(w, 0.0, "z₂ = 0");
    }

    #[test]
    fn the_terms_are_law_40() {
        let p = RobustParams::default();
        let mut c = RobustAdaptive::new("C5", p.clone()).unwrap();
        let r = Reference { x: 0.1, v: 0.2, a: 0.3 };
        let (x, xdot) = (0.1 + 2e-6, 0.2 - 1e-3);
        let b = c.step(&input(x, xdot, r)).breakdown;
        let (z1, z1dot) = (x - r.x, xdot - r.v);
        let z2 = z1dot + p.c1 * z1;
        let w_da1 = r.a - p.c1 * z1dot - (-xdot * p.theta_p0[0] - s_f(xdot) * p.theta_p0[1]);
        assert_relative_eq!(b.s, z2, epsilon = 1e-15);
        assert_relative_eq!(b.w_da1, w_da1, epsilon = 1e-12);
        assert_relative_eq!(b.w_ds, -p.c2 * z2 - z1, epsilon = 1e-12);
        assert_eq!(b.w_da2, 0.0); // D̂(0) = 0
        assert_relative_eq!(b.w_d, b.w_da1 + b.w_ds + b.w_da2, epsilon = 1e-15);
        // D̂ only grows: μ·|z₂|·Ts per tick.
        let d1 = c.step(&input(x, xdot, r)).breakdown.d_c;
        assert_relative_eq!(d1, p.ts * p.mu * z2.abs(), epsilon = 1e-15);
    }

    /// The adaptation of (40), one explicit Euler step at Ts after the output: the next
    /// tick reports ê + Ts·(−β·w_d·z₂) and θ̂_p + Γ·φᵀ·z₂·Ts.
    #[test]
    fn the_estimates_adapt_by_one_euler_step_of_law_40() {
        let p = RobustParams {
            gamma: [10.0, 30.0],
            ..RobustParams::default()
        };
        let mut c = RobustAdaptive::new("C5", p.clone()).unwrap();
        let r = Reference { x: 0.1, v: 0.2, a: 0.3 };
        let (x, xdot) = (0.1 + 2e-6, 0.2 - 1e-3);
        let b = c.step(&input(x, xdot, r)).breakdown;
        let z2 = b.s;
        let next = c.step(&input(x, xdot, r)).breakdown.theta;
        assert_relative_eq!(next[2], p.e0 + p.ts * (-p.beta * b.w_d * z2), epsilon = 1e-15);
        let phi = [-xdot, -s_f(xdot)];
        for i in 0..2 {
            assert_relative_eq!(
                next[i],
                p.theta_p0[i] + p.gamma[i] * phi[i] * z2 * p.ts,
                epsilon = 1e-15
            );
        }
        assert!(next[2] != p.e0 && next[0] != p.theta_p0[0] && next[1] != p.theta_p0[1]);
    }

    #[test]
    fn the_projection_keeps_e_hat_in_its_bounds_and_reset_restores_the_start() {
        let mut c = RobustAdaptive::new("C5", RobustParams::default()).unwrap();
        let r = Reference { x: 0.0, v: 0.0, a: 0.0 };
        for k in 0..5000 {
            // A large, persistent error drives ê hard.
            let b = c.step(&input(1e-3 * (k as f64).sin(), 0.5, r)).breakdown;
            assert!(
                (1.0 / 1.9 - 1e-12..=1.0 / 1.2 + 1e-12).contains(&b.theta[2]),
                "ê = {}",
                b.theta[2]
            );
        }
        c.reset();
        let b = c.step(&input(0.0, 0.0, r));
        assert_eq!(b.v, 0.0);
        assert_relative_eq!(b.breakdown.theta[2], 1.0 / 1.4, epsilon = 1e-15);
        assert_eq!(b.breakdown.theta[..2], [0.8, 0.23]);
    }

    #[test]
    fn bad_parameters_are_named_under_the_name() {
        let e = RobustAdaptive::new(
            "Mine",
            RobustParams {
                e0: 2.0,
                ..RobustParams::default()
            },
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("Mine.e0"), "{e}");
        let e = RobustAdaptive::new(
            "C5",
            RobustParams {
                gamma: [1.0, 0.0],
                ..RobustParams::default()
            },
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("C5.gamma"), "{e}");
    }
}
