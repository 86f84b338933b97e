//! The unmodelled effects of real hardware, each a scenario setting (`[effects]`), all off
//! by default. The controllers still see only the measurements; where an effect needs
//! physics it acts through MuJoCo: a force applied to the Y dof every physics step
//! (`qfrc_applied`, computed from that step's state), or an element of the model variant.
//!
//! | key | effect | model |
//! |-----|--------|-------|
//! | `cogging = {amplitude, pitch, harmonics, phase}` | cogging of the iron-core linear motor | `F = A·Σ_h c_h·sin(2π·h·y/pitch + φ)` (N), position-periodic, independent of current |
//! | `ripple = {fraction, pitch}` | force ripple | `F = fraction·F_motor·sin(2π·y/pitch)`: proportional to the motor force `gear·w` |
//! | `delay` | computation delay | the output computed at tick k reaches the motor at tick k + delay (at most 8) |
//! | `noise_std` | measurement noise beyond quantization | Gaussian (m) added before the 0.5 µm rounding, independent of `sensor.noise_std` (their variances add) |
//! | `velocity_window`, `velocity_cutoff_hz` | the velocity estimate | `(q_k − q_{k−N})/(N·Ts)`, then optionally a first-order low-pass (Tustin) |
//! | `f_u = {kind = "cutting", …}`, `{kind = "sine", …}` or `{kind = "step", at, before, after}` | a time-varying lumped disturbance | applied as the force `M·f_u(t)` (see [`TimeFu`]) |
//! | `friction = {shape = "atan", gain}` | dry friction of the assumed shape | the joint's frictionloss F_c moved out of MuJoCo and applied as `−F_c·(2/π)·atan(gain·ẋ)` every physics step (see [`Friction`]) |
//! | `resonance = {frequency_hz, damping_ratio}` | structural resonance | the 5 kg load mounted on the Y carriage through a spring-damper along y instead of rigidly (a slide joint with stiffness and damping in the variant) |
//!
//! The resonance keeps the Y axis's ground truth: MuJoCo's `dof_M0` of `y` still counts the
//! load (at low frequency it moves with the carriage), so θ is eq. (37) as before.
use serde::{Deserialize, Serialize};

use crate::error::SettingError;

/// Cogging force of an iron-core linear motor: `A·Σ_h c_h·sin(2π·h·y/pitch + φ)` (N).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cogging {
    /// Amplitude A (N) of the first harmonic.
    pub amplitude: f64,
    /// Spatial period (m): the magnet pitch the forcer's teeth see.
    pub pitch: f64,
    /// Relative amplitudes c_h of harmonics 1, 2, … (default `[1]`).
    #[serde(default = "one_harmonic")]
    pub harmonics: Vec<f64>,
    /// Phase φ (rad) at y = 0.
    #[serde(default)]
    pub phase: f64,
}

fn one_harmonic() -> Vec<f64> {
    vec![1.0]
}

/// Force ripple: `fraction·F_motor·sin(2π·y/pitch)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ripple {
    pub fraction: f64,
    pub pitch: f64,
}

/// A cutting-force-like profile (m/s²): engagements of `duty·period` s every `period` s from
/// `start`, each ramping up and down over `rise` s (trapezoid of height `amplitude`), with a
/// tooth-passing modulation `1 + tooth_depth·sin(2π·tooth_hz·t)` while engaged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cutting {
    pub amplitude: f64,
    pub period: f64,
    pub duty: f64,
    #[serde(default)]
    pub rise: f64,
    #[serde(default)]
    pub tooth_hz: f64,
    #[serde(default)]
    pub tooth_depth: f64,
    #[serde(default)]
    pub start: f64,
}

/// A time-varying lumped disturbance f_u(t) (m/s²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeFu {
    Cutting(Cutting),
    /// `before` until `at` (s), `after` from then on: a load put down or picked up, a
    /// cutting force that starts (a plant that changes mid-run).
    Step {
        at: f64,
        before: f64,
        after: f64,
    },
    /// `constant + amplitude·sin(omega·t + phase)`.
    Sine {
        #[serde(default)]
        constant: f64,
        amplitude: f64,
        omega: f64,
        #[serde(default)]
        phase: f64,
    },
}

impl TimeFu {
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            TimeFu::Sine {
                constant,
                amplitude,
                omega,
                phase,
            } => constant + amplitude * (omega * t + phase).sin(),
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

/// The scenario's `[disturbance]`: a lumped `f_u(t) = constant + amplitude·sin(omega·t + phase)`
/// (m/s²) beyond MuJoCo's own friction, applied as the generalized force `M·f_u` on the Y
/// axis. (The same law as `effects.f_u = { kind = "sine", … }`; the two add.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbance {
    pub constant: f64,
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

impl Disturbance {
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.constant + self.amplitude * (self.omega * t + self.phase).sin()
    }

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

/// The structural resonance: the load on a spring-damper along y, with its natural frequency
/// on a locked carriage `√(k/m)/2π` and damping ratio `c/(2√(k·m))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resonance {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
}

/// The Y axis's dry friction in another shape than MuJoCo's: MuJoCo's `frictionloss` is a
/// constraint that acts like `F_c·sign(ẋ)` while sliding and holds the carriage at rest up
/// to F_c. With `friction` set, the joint's frictionloss F_c is taken out of MuJoCo (set to
/// 0 in the run's model) and applied instead, every physics step, as a force of this shape.
/// The truth keeps A = F_c/M, the Coulomb level the paper's `A·S_f(ẋ)` scales.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Friction {
    /// `F = −F_c·(2/π)·atan(gain·ẋ)`: with gain 900 s/m, the shape S_f the paper's
    /// controllers assume, which differs from sign(ẋ) below about 5 mm/s (0.86 there,
    /// 0.5 at 1.1 mm/s). A plant that has it makes the assumed shape testable.
    Atan { gain: f64 },
}

impl Friction {
    /// The friction force (N) on the joint at velocity `xdot` (m/s) for a Coulomb level `f_c` (N).
    #[inline]
    pub fn force(&self, f_c: f64, xdot: f64) -> f64 {
        match *self {
            Friction::Atan { gain } => -f_c * std::f64::consts::FRAC_2_PI * (gain * xdot).atan(),
        }
    }
}

/// Every effect; the default is none of them (the ideal plant).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Effects {
    pub cogging: Option<Cogging>,
    pub ripple: Option<Ripple>,
    /// Control periods between measurement and output (0 = none).
    pub delay: usize,
    /// Extra position noise (m, standard deviation) before quantization.
    pub noise_std: f64,
    /// Velocity from a difference over this many periods (default 1: the backward difference).
    pub velocity_window: Option<usize>,
    /// First-order low-pass of the velocity estimate (Hz).
    pub velocity_cutoff_hz: Option<f64>,
    pub f_u: Option<TimeFu>,
    pub resonance: Option<Resonance>,
    /// The dry friction's shape, in place of MuJoCo's (see [`Friction`]).
    pub friction: Option<Friction>,
}

/// Most periods of computation delay a scenario may ask for.
pub use rust_ctrl::tick::MAX_DELAY;

impl Effects {
    pub fn is_none(&self) -> bool {
        *self == Effects::default()
    }

    /// Whether a force is applied to the Y dof from its position, its velocity or the motor
    /// force, so it must be computed every physics step.
    pub fn has_per_step_force(&self) -> bool {
        self.cogging.is_some() || self.ripple.is_some() || self.friction.is_some()
    }

    /// The cogging, ripple and friction-shape force (N) at position `y` and velocity `ydot`,
    /// with motor force `f_motor` (N) and the Coulomb level `f_c` (N) a friction shape applies.
    #[inline]
    pub fn force(&self, y: f64, ydot: f64, f_motor: f64, f_c: f64) -> f64 {
        let mut f = self.friction.map_or(0.0, |fr| fr.force(f_c, ydot));
        if let Some(c) = &self.cogging {
            let k = std::f64::consts::TAU * y / c.pitch;
            for (h, ch) in c.harmonics.iter().enumerate() {
                f += c.amplitude * ch * ((h + 1) as f64 * k + c.phase).sin();
            }
        }
        if let Some(r) = &self.ripple {
            f += r.fraction * f_motor * (std::f64::consts::TAU * y / r.pitch).sin();
        }
        f
    }

    /// Range checks, naming `effects.<key>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        let bad = |k: &str, v: String, why: &str| Err(SettingError::new(format!("effects.{k}"), v, why));
        let finite = |k: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                bad(k, v.to_string(), "must be a finite number")
            }
        };
        let positive = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(k, v.to_string(), "must be a positive number")
            }
        };
        if let Some(c) = &self.cogging {
            finite("cogging.amplitude", c.amplitude)?;
            positive("cogging.pitch", c.pitch)?;
            finite("cogging.phase", c.phase)?;
            if c.harmonics.is_empty() || c.harmonics.len() > 16 || !c.harmonics.iter().all(|h| h.is_finite()) {
                return bad(
                    "cogging.harmonics",
                    format!("{:?}", c.harmonics),
                    "must be 1 to 16 finite relative amplitudes",
                );
            }
        }
        if let Some(r) = &self.ripple {
            if !(r.fraction.is_finite() && r.fraction.abs() < 1.0) {
                return bad(
                    "ripple.fraction",
                    r.fraction.to_string(),
                    "must be a fraction of the motor force below 1",
                );
            }
            positive("ripple.pitch", r.pitch)?;
        }
        if let Some(Friction::Atan { gain }) = self.friction {
            positive("friction.gain", gain)?;
        }
        if self.delay > MAX_DELAY {
            return bad("delay", self.delay.to_string(), "at most 8 control periods");
        }
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return bad("noise_std", self.noise_std.to_string(), "must be >= 0 (m)");
        }
        if let Some(w) = self.velocity_window
            && (w == 0 || w > 1000)
        {
            return bad("velocity_window", w.to_string(), "must be 1 to 1000 periods");
        }
        if let Some(f) = self.velocity_cutoff_hz {
            positive("velocity_cutoff_hz", f)?;
        }
        match self.f_u {
            Some(TimeFu::Cutting(c)) => {
                finite("f_u.amplitude", c.amplitude)?;
                positive("f_u.period", c.period)?;
                if !(c.duty > 0.0 && c.duty <= 1.0) {
                    return bad("f_u.duty", c.duty.to_string(), "must be in (0, 1]");
                }
                if !(c.rise.is_finite() && c.rise >= 0.0 && 2.0 * c.rise <= c.duty * c.period) {
                    return bad(
                        "f_u.rise",
                        c.rise.to_string(),
                        "must be >= 0 and fit twice in one engagement (duty·period)",
                    );
                }
                finite("f_u.tooth_hz", c.tooth_hz)?;
                finite("f_u.tooth_depth", c.tooth_depth)?;
                finite("f_u.start", c.start)?;
            }
            Some(TimeFu::Sine {
                constant,
                amplitude,
                omega,
                phase,
            }) => {
                for (k, v) in [
                    ("f_u.constant", constant),
                    ("f_u.amplitude", amplitude),
                    ("f_u.omega", omega),
                    ("f_u.phase", phase),
                ] {
                    finite(k, v)?;
                }
            }
            Some(TimeFu::Step { at, before, after }) => {
                for (k, v) in [("f_u.at", at), ("f_u.before", before), ("f_u.after", after)] {
                    finite(k, v)?;
                }
            }
            None => {}
        }
        if let Some(r) = &self.resonance {
            positive("resonance.frequency_hz", r.frequency_hz)?;
            if !(r.damping_ratio.is_finite() && r.damping_ratio >= 0.0) {
                return bad("resonance.damping_ratio", r.damping_ratio.to_string(), "must be >= 0");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cogging_and_ripple_follow_their_formulas() {
        let e = Effects {
            cogging: Some(Cogging {
                amplitude: 2.0,
                pitch: 0.03,
                harmonics: vec![1.0, 0.3],
                phase: 0.0,
            }),
            ripple: Some(Ripple {
                fraction: 0.02,
                pitch: 0.01,
            }),
            ..Effects::default()
        };
        let y = 0.0075; // a quarter of the cogging pitch
        let want = 2.0 * (1.0 + 0.3 * std::f64::consts::PI.sin()) + 0.02 * 50.0 * (std::f64::consts::TAU * 0.75).sin();
        assert!((e.force(y, 0.1, 50.0, 4.6) - want).abs() < 1e-12);
        // Periodic in the pitch (the ripple's pitch divides it).
        assert!((e.force(y + 0.03, 0.1, 50.0, 4.6) - e.force(y, 0.1, 50.0, 4.6)).abs() < 1e-9);
        assert!(e.has_per_step_force() && e.validate().is_ok());
        // A friction shape adds its velocity-dependent force, from the Coulomb level given.
        let fr = Effects {
            friction: Some(Friction::Atan { gain: 900.0 }),
            ..e.clone()
        };
        let atan = -4.6 * std::f64::consts::FRAC_2_PI * (900.0f64 * 1e-3).atan();
        assert!((fr.force(y, 1e-3, 50.0, 4.6) - (want + atan)).abs() < 1e-12);
    }

    #[test]
    fn a_step_changes_at_its_instant() {
        let s = TimeFu::Step {
            at: 2.0,
            before: 0.5,
            after: -1.0,
        };
        assert_eq!((s.at(0.0), s.at(1.9999), s.at(2.0), s.at(50.0)), (0.5, 0.5, -1.0, -1.0));
        let fx = Effects {
            f_u: Some(TimeFu::Step {
                at: f64::NAN,
                before: 0.0,
                after: 1.0,
            }),
            ..Effects::default()
        };
        assert!(fx.validate().unwrap_err().to_string().contains("f_u.at"));
    }

    #[test]
    fn the_cutting_profile_ramps_engages_and_rests() {
        let c = TimeFu::Cutting(Cutting {
            amplitude: 0.5,
            period: 2.0,
            duty: 0.5,
            rise: 0.1,
            tooth_hz: 0.0,
            tooth_depth: 0.0,
            start: 0.0,
        });
        assert_eq!(c.at(0.0), 0.0);
        assert!((c.at(0.05) - 0.25).abs() < 1e-12);
        assert_eq!(c.at(0.5), 0.5);
        assert!((c.at(0.95) - 0.25).abs() < 1e-12);
        assert_eq!(c.at(1.5), 0.0);
        assert_eq!(c.at(2.5), 0.5);
    }

    #[test]
    fn bad_effects_name_their_key() {
        let e = Effects {
            delay: 9,
            ..Effects::default()
        };
        assert!(e.validate().unwrap_err().to_string().contains("effects.delay"));
        let e = Effects {
            ripple: Some(Ripple {
                fraction: 1.5,
                pitch: 0.01,
            }),
            ..Effects::default()
        };
        assert!(
            e.validate()
                .unwrap_err()
                .to_string()
                .contains("effects.ripple.fraction")
        );
        let e = Effects {
            resonance: Some(Resonance {
                frequency_hz: -1.0,
                damping_ratio: 0.02,
            }),
            ..Effects::default()
        };
        assert!(
            e.validate()
                .unwrap_err()
                .to_string()
                .contains("effects.resonance.frequency_hz")
        );
    }
}
