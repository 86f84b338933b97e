//! # Your own controller, validated by the gantry suite
//!
//! A controller of one's own needs three things:
//!
//! 1. a type that implements [`rust_ctrl::Controller`] (`name`, `theta_names`, `step`,
//!    `reset`): here [`PidFf`];
//! 2. parameters that serde can read, so that a scenario's `params = { … }` overrides them
//!    key by key: here [`PidParams`];
//! 3. a registration under a kind name ([`register`]), after which every scenario, spec and
//!    sweep names it in `[[controllers]] kind = "pid-ff"` like a built-in kind, and every
//!    command of `gantry_suite::main_with` runs it (see `main.rs`).
//!
//! ## The controller: PID with feed-forward and friction compensation
//!
//! For the plant of the paper's eq. (1), `ẍ = E·w − B·ẋ − A·S_f(ẋ)`, with nominal `E_n`,
//! `B_n` (`k_v`) and `A_n` (`f_c`), the law a control engineer would write first:
//!
//! ```text
//! e = x − x_d,   ė = ẋ − ẋ_d,   I = ∫ e dt  (|k_i·I| ≤ i_max: anti-windup by clamping)
//! w_d = k_a·ẍ_d + k_v·ẋ_d + f_c·(2/π)·atan(ẋ_d/v_s)      feed-forward: acceleration, velocity
//!                                                         (viscous friction), Coulomb friction
//!     − k_p·e − k_i·I − k_d·ė                              feedback
//! v   = w_d / E_n
//! ```
//!
//! The friction compensation uses the desired velocity (it does not chatter with encoder
//! noise at rest). It has no dead-zone compensation: the suite's simulated dead-zone (36)
//! sits between `v` and the motor, as on the paper's gantry, and what that costs is exactly
//! what the spec beside C3 and C2 shows.
#![warn(missing_docs)]
use rust_ctrl::ParamError;
use rust_ctrl::interface::{Breakdown, Controller, Input, Output};
use rust_ctrl::registry::{BuildArgs, Registry};
use serde::{Deserialize, Serialize};

/// The kind name scenarios use.
pub const KIND: &str = "pid-ff";

/// [`PidFf`]'s parameters; the defaults are tuned for the paper's Y axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidParams {
    /// Sample period (s), given by the scenario.
    pub ts: f64,
    /// Proportional gain (1/s²).
    pub k_p: f64,
    /// Integral gain (1/s³).
    pub k_i: f64,
    /// Derivative gain (1/s).
    pub k_d: f64,
    /// Velocity feed-forward (1/s): the nominal viscous coefficient B.
    pub k_v: f64,
    /// Acceleration feed-forward (1 = full).
    pub k_a: f64,
    /// Coulomb friction compensation (m/s²): the nominal A.
    pub f_c: f64,
    /// Velocity scale of the friction compensation's smooth sign (m/s).
    pub v_s: f64,
    /// Nominal input gain E (m/s²/V).
    pub e_n: f64,
    /// Largest magnitude of the integral term (m/s²).
    pub i_max: f64,
}

impl Default for PidParams {
    fn default() -> Self {
        // Poles of s³ + k_d s² + k_p s + k_i near 130-270 rad/s, well inside Ts = 0.2 ms.
        Self {
            ts: rust_ctrl::TS_PAPER,
            k_p: 4.0e4,
            k_i: 1.0e6,
            k_d: 400.0,
            k_v: 0.8,
            k_a: 1.0,
            f_c: 0.23,
            v_s: 1.0e-3,
            e_n: 1.55,
            i_max: 2.0,
        }
    }
}

/// A PID with velocity and acceleration feed-forward and friction compensation (see the
/// crate documentation).
#[derive(Clone, Debug)]
pub struct PidFf {
    name: String,
    p: PidParams,
    integral: f64,
    /// +1: friction compensated; −1: the deliberate sign error of the example's test (the
    /// friction terms `k_v·ẋ_d + f_c·S(ẋ_d)` subtracted, with the sign they have in eq. (1)).
    friction_sign: f64,
}

impl PidFf {
    /// Validates the parameters (errors name the field under `name`: `PID.k_p`).
    pub fn new(name: &str, p: PidParams) -> Result<Self, ParamError> {
        let positive = |field: &str, value: f64| {
            if !value.is_finite() {
                Err(ParamError::NonFinite {
                    field: format!("{name}.{field}"),
                    value,
                })
            } else if value <= 0.0 {
                Err(ParamError::NotPositive {
                    field: format!("{name}.{field}"),
                    value,
                })
            } else {
                Ok(())
            }
        };
        let non_negative = |field: &str, value: f64| {
            if !value.is_finite() {
                Err(ParamError::NonFinite {
                    field: format!("{name}.{field}"),
                    value,
                })
            } else if value < 0.0 {
                Err(ParamError::Negative {
                    field: format!("{name}.{field}"),
                    value,
                })
            } else {
                Ok(())
            }
        };
        positive("ts", p.ts)?;
        positive("e_n", p.e_n)?;
        positive("v_s", p.v_s)?;
        for (f, v) in [
            ("k_p", p.k_p),
            ("k_i", p.k_i),
            ("k_d", p.k_d),
            ("k_v", p.k_v),
            ("k_a", p.k_a),
            ("f_c", p.f_c),
            ("i_max", p.i_max),
        ] {
            non_negative(f, v)?;
        }
        Ok(Self {
            name: name.into(),
            p,
            integral: 0.0,
            friction_sign: 1.0,
        })
    }

    /// The same controller with the sign of its friction compensation (viscous and Coulomb)
    /// flipped, as if copied from the plant's eq. (1): the deliberate defect the example's
    /// test shows the spec catches. Not for use.
    #[doc(hidden)]
    pub fn with_friction_sign_error(mut self) -> Self {
        self.friction_sign = -1.0;
        self
    }
}

impl Controller for PidFf {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &[]
    }

    fn step(&mut self, input: &Input) -> Output {
        let (r, m, p) = (&input.reference, &input.measured, &self.p);
        let e = m.x - r.x;
        let edot = m.v - r.v;
        // What eq. (1) subtracts, B·ẋ + A·S_f(ẋ), added back at the desired velocity.
        let friction = p.k_v * r.v + p.f_c * std::f64::consts::FRAC_2_PI * (r.v / p.v_s).atan();
        let feed_forward = p.k_a * r.a + self.friction_sign * friction;
        let integral = (p.k_i * self.integral).clamp(-p.i_max, p.i_max);
        let feedback = -p.k_p * e - integral - p.k_d * edot;
        // Integrate after the output (explicit Euler), and only while the term is not clamped.
        let next = self.integral + e * p.ts;
        if (p.k_i * next).abs() <= p.i_max {
            self.integral = next;
        }
        let w_d = feed_forward + feedback;
        Output {
            v: w_d / p.e_n,
            breakdown: Breakdown {
                w_da1: feed_forward,
                w_da2: -integral,
                w_ds: -p.k_p * e - p.k_d * edot,
                w_d,
                s: edot,
                ..Breakdown::default()
            },
        }
    }

    fn reset(&mut self) {
        self.integral = 0.0;
    }
}

// ANCHOR: register
/// Builds a [`PidFf`] from a scenario's entry: the defaults overlaid with its `params`.
pub fn build(a: &BuildArgs) -> Result<PidFf, rust_ctrl::BuildError> {
    let p = a.overlay(PidParams {
        ts: a.ts,
        ..PidParams::default()
    })?;
    Ok(PidFf::new(a.name, p)?)
}

/// Registers [`KIND`] (display name "PID") beside the registry's other kinds.
pub fn register(registry: &mut Registry) {
    registry.register(KIND, "PID", build).expect("pid-ff is a new kind");
}
// ANCHOR_END: register
