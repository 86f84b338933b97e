//! The lumped disturbance f_u(t) (m/s²) a scenario applies to the Y axis as the force
//! `M·f_u(t)`: a cutting force, a step (a plant that changes mid-run) or a sine
//! (`effects.f_u`), and the scenario's `[disturbance]`, a sine as well.
use serde::{Deserialize, Serialize};

use crate::error::SettingError;

/// A cutting-force-like profile (m/s²): engagements of `duty·period` s every `period` s from
/// `start`, each ramping up and down over `rise` s (trapezoid of height `amplitude`), with a
/// tooth-passing modulation `1 + tooth_depth·sin(2π·tooth_hz·t)` while engaged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cutting {
    /// The engagement's height (m/s²).
    pub amplitude: f64,
    /// The time from one engagement to the next (s).
    pub period: f64,
    /// The engaged fraction of `period`.
    pub duty: f64,
    /// The ramp up and down of each engagement (s).
    #[serde(default)]
    pub rise: f64,
    /// The tooth-passing frequency while engaged (Hz).
    #[serde(default)]
    pub tooth_hz: f64,
    /// The tooth modulation's depth (fraction).
    #[serde(default)]
    pub tooth_depth: f64,
    /// The first engagement's start (s).
    #[serde(default)]
    pub start: f64,
}

/// A time-varying lumped disturbance f_u(t) (m/s²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeFu {
    /// Engagements of a cutting tool (see [`Cutting`]).
    Cutting(Cutting),
    /// `before` until `at` (s), `after` from then on: a load put down or picked up, a
    /// cutting force that starts (a plant that changes mid-run).
    Step {
        /// The switching time (s).
        at: f64,
        /// f_u before it (m/s²).
        before: f64,
        /// f_u from it on (m/s²).
        after: f64,
    },
    /// `constant + amplitude·sin(omega·t + phase)`.
    Sine(Sine),
}

impl TimeFu {
    /// f_u at time `t` (m/s²).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            TimeFu::Sine(s) => s.at(t),
            TimeFu::Step { at, before, after } => {
                if t < at {
                    before
                } else {
                    after
                }
            }
            TimeFu::Cutting(c) => {
                if t < c.start {
                    return 0.0;
                }
                let on = c.duty * c.period;
                let tau = (t - c.start) % c.period;
                if tau >= on {
                    return 0.0;
                }
                let ramp = if c.rise > 0.0 {
                    (tau / c.rise).min((on - tau) / c.rise).min(1.0)
                } else {
                    1.0
                };
                let tooth = 1.0 + c.tooth_depth * (std::f64::consts::TAU * c.tooth_hz * t).sin();
                c.amplitude * ramp * tooth
            }
        }
    }
}

/// A sinusoidal lumped disturbance `f_u(t) = constant + amplitude·sin(omega·t + phase)`
/// (m/s²), applied as the generalized force `M·f_u` on the Y axis: `effects.f_u = { kind =
/// "sine", … }`, and the scenario's `[disturbance]` table (the two add). Every key defaults
/// to 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sine {
    /// The constant part (m/s²).
    pub constant: f64,
    /// The sine's amplitude (m/s²).
    pub amplitude: f64,
    /// Its angular frequency (rad/s).
    pub omega: f64,
    /// Its phase (rad) at t = 0.
    pub phase: f64,
}

/// The scenario's `[disturbance]`: a [`Sine`] beyond MuJoCo's own friction.
pub type Disturbance = Sine;

impl Sine {
    /// f_u at time `t` (m/s²).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.constant + self.amplitude * (self.omega * t + self.phase).sin()
    }

    /// Whether it is 0 at every time.
    pub fn is_zero(&self) -> bool {
        self.constant == 0.0 && self.amplitude == 0.0
    }

    /// Every term finite, naming `disturbance.<key>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        for (k, v) in [
            ("constant", self.constant),
            ("amplitude", self.amplitude),
            ("omega", self.omega),
            ("phase", self.phase),
        ] {
            if !v.is_finite() {
                return Err(SettingError::new(
                    format!("disturbance.{k}"),
                    v,
                    "must be a finite number",
                ));
            }
        }
        Ok(())
    }
}
