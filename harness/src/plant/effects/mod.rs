//! The unmodelled effects of real hardware, each a scenario setting (`[effects]`), all off
//! by default. The controllers still see only the measurements; where an effect needs
//! physics it acts through MuJoCo: a force applied to the Y dof every physics step
//! (`qfrc_applied`, computed from that step's state), or an element of the model variant.
//!
//! The keys, what each models and how it acts are tabled once, in the book's reference
//! (`docs/src/reference/effects.md`, "Hardware effects"); [`Effects::KEYS`] lists them, and
//! `tests/it/docs.rs` checks that the table has a row for each.
//!
//! The resonance keeps the Y axis's ground truth: MuJoCo's `dof_M0` of `y` still counts the
//! load (at low frequency it moves with the carriage), so θ is eq. (37) as before.
use serde::{Deserialize, Serialize};

use crate::error::SettingError;

pub mod disturbance;
pub mod drive;
pub mod friction;

pub use disturbance::{Cutting, Disturbance, Sine, TimeFu};
pub use drive::{Amplifier, AmplifierState, Dac, ForceConstant};
pub use friction::{Friction, FrictionForce, LuGre};

/// A position-periodic quantity `A·Σ_h c_h·sin(2π·h·y/pitch + φ)`: the cogging force of an
/// iron-core linear motor (N, `pitch` the magnet pitch the forcer's teeth see) and the
/// encoder's sub-division error (m, `pitch` the signal period of the grating).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// Amplitude A of the first harmonic.
    pub amplitude: f64,
    /// Spatial period (m).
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

/// `effects.<key>` must be a finite number: the check every effect's settings share.
pub(crate) fn check_finite(key: &str, v: f64) -> Result<(), SettingError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SettingError::new(
            format!("effects.{key}"),
            v.to_string(),
            "must be a finite number",
        ))
    }
}

/// `effects.<key>` must be a positive (finite) number.
pub(crate) fn check_positive(key: &str, v: f64) -> Result<(), SettingError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SettingError::new(
            format!("effects.{key}"),
            v.to_string(),
            "must be a positive number",
        ))
    }
}

/// The cogging force (N) of `effects.cogging`.
pub type Cogging = Periodic;
/// The encoder's sub-division error (m) of `effects.interpolation`.
pub type Interpolation = Periodic;

impl Periodic {
    /// Adds the value at `y` to `acc`, harmonic by harmonic.
    #[inline]
    pub fn add_to(&self, acc: &mut f64, y: f64) {
        let k = std::f64::consts::TAU * y / self.pitch;
        for (h, ch) in self.harmonics.iter().enumerate() {
            *acc += self.amplitude * ch * ((h + 1) as f64 * k + self.phase).sin();
        }
    }

    /// Range checks, naming `effects.<key>.<field>`.
    fn validate(&self, key: &str) -> Result<(), SettingError> {
        check_finite(&format!("{key}.amplitude"), self.amplitude)?;
        check_positive(&format!("{key}.pitch"), self.pitch)?;
        check_finite(&format!("{key}.phase"), self.phase)?;
        if self.harmonics.is_empty() || self.harmonics.len() > 16 || !self.harmonics.iter().all(|h| h.is_finite()) {
            return Err(SettingError::new(
                format!("effects.{key}.harmonics"),
                format!("{:?}", self.harmonics),
                "must be 1 to 16 finite relative amplitudes",
            ));
        }
        Ok(())
    }
}

/// Force ripple: `fraction·F_motor·sin(2π·y/pitch)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ripple {
    /// The ripple's amplitude as a fraction of the motor force.
    pub fraction: f64,
    /// Its spatial period (m).
    pub pitch: f64,
}

/// The structural resonance: the load on a spring-damper along y, with its natural frequency
/// on a locked carriage `√(k/m)/2π` and damping ratio `c/(2√(k·m))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resonance {
    /// The natural frequency on a locked carriage (Hz).
    pub frequency_hz: f64,
    /// The damping ratio.
    pub damping_ratio: f64,
}

/// Declares [`Effects`] from its one list of fields, each with the label of the ablation's
/// row that holds it alone (fields with the same label share a row, in the order of their
/// first field). [`Effects::each_alone`] is derived from the list, so a new effect is a
/// line here (and its physics), and the ablation shows it without being edited.
macro_rules! effects {
    ($( $(#[$doc:meta])* $field:ident: $ty:ty => $label:expr; )*) => {
        /// Every effect; the default is none of them (the ideal plant).
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct Effects {
            $( $(#[$doc])* pub $field: $ty, )*
        }

        impl Effects {
            /// Every key of `[effects]`, in the list's order.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Each effect that is set, alone (the others at their defaults), with its row's
            /// label, in the list's order: the ablation's rows between "ideal" and the whole
            /// profile.
            pub fn each_alone(&self) -> Vec<(String, Effects)> {
                let none = Effects::default();
                let mut rows: Vec<(String, Effects)> = vec![];
                $(
                    if self.$field != none.$field {
                        let label: fn(&Effects) -> String = $label;
                        let label = label(self);
                        match rows.iter_mut().find(|(l, _)| *l == label) {
                            Some((_, e)) => e.$field = self.$field.clone(),
                            None => {
                                let mut e = none.clone();
                                e.$field = self.$field.clone();
                                rows.push((label, e));
                            }
                        }
                    }
                )*
                rows
            }
        }
    };
}

effects! {
    /// Cogging of the iron-core linear motor (N).
    cogging: Option<Cogging> => |_| "cogging + ripple".into();
    /// Force ripple, proportional to the motor force.
    ripple: Option<Ripple> => |_| "cogging + ripple".into();
    /// Control periods between measurement and output (0 = none).
    delay: usize => |e| format!("delay {} period(s)", e.delay);
    /// Extra position noise (m, standard deviation) before quantization.
    noise_std: f64 => |e| format!("noise {:.2} µm", e.noise_std * 1e6);
    /// Velocity from a difference over this many periods (default 1: the backward difference).
    velocity_window: Option<usize> => |_| "velocity estimate".into();
    /// First-order low-pass of the velocity estimate (Hz).
    velocity_cutoff_hz: Option<f64> => |_| "velocity estimate".into();
    /// A time-varying lumped disturbance f_u(t).
    f_u: Option<TimeFu> => |_| "f_u(t)".into();
    /// The load mounted through a spring-damper.
    resonance: Option<Resonance> => |_| "resonance".into();
    /// The dry friction's shape, in place of MuJoCo's (see [`friction`]).
    friction: Option<Friction> => |e| match e.friction {
        Some(Friction::Lugre(l)) => format!("friction LuGre (F_s = {}·F_c)", l.static_ratio),
        _ => "friction atan".into(),
    };
    /// The output converter (see [`drive`]).
    dac: Option<Dac> => |e| format!("DAC {} bit", e.dac.map_or(0, |d| d.bits));
    /// The current amplifier (see [`drive`]).
    amplifier: Option<Amplifier> => |_| "amplifier".into();
    /// The force constant along the travel (see [`drive`]).
    force_constant: Option<ForceConstant> => |_| "force constant".into();
    /// The encoder's sub-division error (m), periodic in the grating's signal period.
    interpolation: Option<Interpolation> => |_| "encoder interpolation".into();
}

/// Most periods of computation delay a scenario may ask for.
pub use rust_ctrl::tick::MAX_DELAY;

impl Effects {
    /// What the encoder reads at the true position `x`: `x` with its sub-division error,
    /// if any (the closed loop and the stepped plant both read through this).
    #[inline]
    pub fn encoder_reading(&self, x: f64) -> f64 {
        let mut read = x;
        if let Some(i) = &self.interpolation {
            i.add_to(&mut read, x);
        }
        read
    }

    /// Whether no effect is set (the ideal plant).
    pub fn is_none(&self) -> bool {
        *self == Effects::default()
    }

    /// Whether a force is applied to the Y dof from its position, its velocity or the motor
    /// force, so it must be computed every physics step.
    pub fn has_per_step_force(&self) -> bool {
        self.cogging.is_some() || self.ripple.is_some() || self.friction.is_some()
    }

    /// Whether the motor's command changes within a control period (the amplifier's
    /// dynamics, the force constant along the travel), so it is set every physics step.
    pub fn has_per_step_drive(&self) -> bool {
        self.amplifier.is_some() || self.force_constant.is_some()
    }

    /// The friction-shape force `friction` (N, from [`FrictionForce::step`]; 0 without a
    /// shape) plus the cogging and ripple force (N) at position `y`, with motor force
    /// `f_motor` (N).
    #[inline]
    pub fn force(&self, y: f64, friction: f64, f_motor: f64) -> f64 {
        let mut f = friction;
        if let Some(c) = &self.cogging {
            c.add_to(&mut f, y);
        }
        if let Some(r) = &self.ripple {
            f += r.fraction * f_motor * (std::f64::consts::TAU * y / r.pitch).sin();
        }
        f
    }

    /// Range checks, naming `effects.<key>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        let bad = |k: &str, v: String, why: &str| Err(SettingError::new(format!("effects.{k}"), v, why));
        if let Some(c) = &self.cogging {
            c.validate("cogging")?;
        }
        if let Some(i) = &self.interpolation {
            i.validate("interpolation")?;
        }
        if let Some(d) = &self.dac {
            d.validate()?;
        }
        if let Some(a) = &self.amplifier {
            a.validate()?;
        }
        if let Some(k) = &self.force_constant {
            k.validate()?;
        }
        if let Some(r) = &self.ripple {
            if !(r.fraction.is_finite() && r.fraction.abs() < 1.0) {
                return bad(
                    "ripple.fraction",
                    r.fraction.to_string(),
                    "must be a fraction of the motor force below 1",
                );
            }
            check_positive("ripple.pitch", r.pitch)?;
        }
        if let Some(fr) = &self.friction {
            fr.validate()?;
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
            check_positive("velocity_cutoff_hz", f)?;
        }
        match self.f_u {
            Some(TimeFu::Cutting(c)) => {
                check_finite("f_u.amplitude", c.amplitude)?;
                check_positive("f_u.period", c.period)?;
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
                check_finite("f_u.tooth_hz", c.tooth_hz)?;
                check_finite("f_u.tooth_depth", c.tooth_depth)?;
                check_finite("f_u.start", c.start)?;
            }
            Some(TimeFu::Sine(s)) => {
                for (k, v) in [
                    ("f_u.constant", s.constant),
                    ("f_u.amplitude", s.amplitude),
                    ("f_u.omega", s.omega),
                    ("f_u.phase", s.phase),
                ] {
                    check_finite(k, v)?;
                }
            }
            Some(TimeFu::Step { at, before, after }) => {
                for (k, v) in [("f_u.at", at), ("f_u.before", before), ("f_u.after", after)] {
                    check_finite(k, v)?;
                }
            }
            None => {}
        }
        if let Some(r) = &self.resonance {
            check_positive("resonance.frequency_hz", r.frequency_hz)?;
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
        assert!((e.force(y, 0.0, 50.0) - want).abs() < 1e-12);
        // Periodic in the pitch (the ripple's pitch divides it).
        assert!((e.force(y + 0.03, 0.0, 50.0) - e.force(y, 0.0, 50.0)).abs() < 1e-9);
        assert!(e.has_per_step_force() && !e.has_per_step_drive() && e.validate().is_ok());
        // A friction shape's force is added to them.
        assert!((e.force(y, -1.25, 50.0) - (want - 1.25)).abs() < 1e-12);
    }

    #[test]
    fn the_interpolation_error_has_its_period_and_amplitude() {
        // A 20 µm signal period, 0.1 µm first harmonic and half of it at the second: the
        // error repeats every 20 µm, and its extremes over a period are those of
        // sin θ + 0.5·sin 2θ (±1.2990 at θ = ±π/3), times 0.1 µm.
        let i = Interpolation {
            amplitude: 0.1e-6,
            pitch: 20e-6,
            harmonics: vec![1.0, 0.5],
            phase: 0.0,
        };
        let err = |x: f64| {
            let mut read = x;
            i.add_to(&mut read, x);
            read - x
        };
        let xs: Vec<f64> = (0..20_000).map(|k| 0.21 + k as f64 * 1e-9).collect();
        let (lo, hi) = xs
            .iter()
            .map(|&x| err(x))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e), hi.max(e)));
        let peak = 0.1e-6 * (3f64.sqrt() / 2.0) * 1.5;
        assert!((hi - peak).abs() < 1e-11 && (lo + peak).abs() < 1e-11, "{lo:e} {hi:e}");
        for &x in xs.iter().step_by(997) {
            assert!((err(x + 20e-6) - err(x)).abs() < 1e-15);
        }
        assert!(
            Effects {
                interpolation: Some(Interpolation { pitch: 0.0, ..i }),
                ..Effects::default()
            }
            .validate()
            .unwrap_err()
            .to_string()
            .contains("effects.interpolation.pitch")
        );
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
