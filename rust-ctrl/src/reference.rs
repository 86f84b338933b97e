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
use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::interface::Reference;

/// One term `amplitude·sin(omega·t + phase)` (m, rad/s, rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

/// `offset + Σ terms`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoids {
    pub offset: f64,
    pub terms: Vec<Sine>,
}

impl Sinusoids {
    /// Trajectory (35).
    pub fn paper() -> Self {
        use std::f64::consts::{FRAC_PI_2, PI};
        let t = |amplitude, omega| Sine { amplitude, omega, phase: -FRAC_PI_2 };
        Self { offset: 0.21, terms: vec![t(0.08, PI), t(0.07, 0.8 * PI), t(0.06, 1.2 * PI)] }
    }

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
        let mut r = Reference { x: self.offset, v: 0.0, a: 0.0 };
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
