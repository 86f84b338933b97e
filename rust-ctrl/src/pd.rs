//! A PD law with acceleration feedforward, for holding an axis still and for plumbing tests:
//!
//! ```text
//! v = (k_ff·ẍ_d − k_p·x̃ − k_d·ẋ̃) / e_n,   x̃ = x − x_d
//! ```
//!
//! with `e_n` the nominal input gain (m/s²/V). No dead-zone compensation, no adaptation.
use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::interface::{Breakdown, Controller, Input, Output};

/// The PD's gains (a critically damped pair at 100 rad/s by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdParams {
    /// Proportional gain (1/s²).
    pub k_p: f64,
    /// Derivative gain (1/s).
    pub k_d: f64,
    /// Feedforward gain on ẍ_d (1 = full).
    pub k_ff: f64,
    /// Nominal input gain e_n (m/s²/V).
    pub e_n: f64,
}

impl Default for PdParams {
    fn default() -> Self {
        // A critically damped pair at 100 rad/s.
        Self {
            k_p: 1e4,
            k_d: 200.0,
            k_ff: 1.0,
            e_n: 1.55,
        }
    }
}

/// PD with feed-forward: `v = (k_ff·ẍ_d − k_p·x̃ − k_d·ẋ̃)/e_n`.
#[derive(Clone, Debug)]
pub struct Pd {
    name: String,
    p: PdParams,
}

impl Pd {
    /// The PD named `name`, its gains checked.
    pub fn new(name: &str, p: PdParams) -> Result<Self, ParamError> {
        check::non_negative(&format!("{name}.k_p"), p.k_p)?;
        check::non_negative(&format!("{name}.k_d"), p.k_d)?;
        check::finite(&format!("{name}.k_ff"), p.k_ff)?;
        check::positive(&format!("{name}.e_n"), p.e_n)?;
        Ok(Self { name: name.into(), p })
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &[]
    }

    fn step(&mut self, input: &Input) -> Output {
        let r = &input.reference;
        let e = input.measured.x - r.x;
        let edot = input.measured.v - r.v;
        let w_d = self.p.k_ff * r.a - self.p.k_p * e - self.p.k_d * edot;
        Output {
            v: w_d / self.p.e_n,
            breakdown: Breakdown {
                w_da1: self.p.k_ff * r.a,
                w_ds: w_d - self.p.k_ff * r.a,
                w_d,
                s: edot,
                ..Default::default()
            },
        }
    }

    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::{Measurement, Reference};

    #[test]
    fn the_command_is_the_law_over_the_nominal_gain() {
        let p = PdParams {
            k_p: 1e4,
            k_d: 200.0,
            // Not 1: with k_ff = 1 and a = 0.5, `w_d − k_ff + a` would equal `w_d − k_ff·a`.
            k_ff: 0.8,
            e_n: 2.0,
        };
        let mut pd = Pd::new("PD", p).unwrap();
        let input = Input {
            t: 0.0,
            reference: Reference { x: 0.1, v: 0.2, a: 0.5 },
            measured: Measurement { x: 0.1 + 1e-5, v: 0.19 },
        };
        let out = pd.step(&input);
        let w_d = 0.4 - 1e4 * 1e-5 - 200.0 * (0.19 - 0.2);
        assert!((out.v - w_d / 2.0).abs() < 1e-12, "{}", out.v);
        assert!((out.breakdown.w_d - w_d).abs() < 1e-12);
        assert!((out.breakdown.w_da1 - 0.4).abs() < 1e-12, "the feedforward k_ff·a");
        assert!((out.breakdown.w_ds - (w_d - 0.4)).abs() < 1e-12, "the feedback");
        assert!(
            (out.breakdown.s - (0.19 - 0.2)).abs() < 1e-12,
            "s is the velocity error"
        );
        assert_eq!(out.breakdown.theta(), &[] as &[f64]);
        // No state: the same input gives the same output.
        assert_eq!(pd.step(&input), out);
    }

    #[test]
    fn bad_gains_are_named() {
        let bad = |p: PdParams| Pd::new("X", p).unwrap_err().to_string();
        assert!(
            bad(PdParams {
                k_p: -1.0,
                ..PdParams::default()
            })
            .contains("X.k_p")
        );
        assert!(
            bad(PdParams {
                e_n: 0.0,
                ..PdParams::default()
            })
            .contains("X.e_n")
        );
        assert!(
            bad(PdParams {
                k_ff: f64::NAN,
                ..PdParams::default()
            })
            .contains("X.k_ff")
        );
    }
}
