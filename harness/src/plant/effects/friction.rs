//! The Y axis's dry friction in another shape than MuJoCo's (`effects.friction`).
//!
//! MuJoCo's `frictionloss` is a constraint that acts like `F_c·sign(ẋ)` while sliding and
//! holds the carriage at rest up to F_c. With `friction` set, the joint's frictionloss F_c is
//! taken out of MuJoCo (set to 0 in the run's model: [`crate::plant::model::Gantry::take_friction`])
//! and applied instead, every physics step, as a force on the Y dof (`qfrc_applied`). The
//! truth keeps A = F_c/M, the Coulomb level the paper's `A·S_f(ẋ)` scales; the controllers
//! keep assuming S_f.
//!
//! | shape | force on the carriage |
//! |-------|-----------------------|
//! | `atan` | `−F_c·(2/π)·atan(gain·ẋ)`: the shape S_f the controllers assume |
//! | `lugre` | LuGre (Canudas de Wit et al. 1995): bristle deflection `z`, `ż = ẋ − σ₀·|ẋ|·z/g(ẋ)`, force `−(σ₀·z + σ₁·ż)`, Stribeck curve `g(ẋ) = F_c·(1 + (r − 1)·exp(−|ẋ/v_s|^δ))` |
//!
//! The LuGre model is both the Stribeck effect and pre-sliding: its steady state is the
//! Stribeck curve `−g(ẋ)·sign(ẋ)` (static friction `r·F_c` at rest decaying to F_c above
//! v_s), and below breakaway the bristles act as a spring of stiffness σ₀: the carriage
//! creeps elastically by up to `r·F_c/σ₀` before it slides. A static Stribeck map alone
//! could not hold a resting carriage (its force at ẋ = 0 is undefined), so it is not offered
//! on its own. The viscous term σ₂·ẋ of the LuGre model is MuJoCo's joint damping (B·M).
//!
//! Integration, every physics step of length h from the step's starting velocity v: the
//! force uses the bristle state at the start of the step (explicit, as MuJoCo applies
//! `qfrc_applied`), and z is then advanced exactly for constant v:
//! `z ← z_ss + (z − z_ss)·exp(−a·h)`, `a = σ₀·|v|/g(v)`, `z_ss = sign(v)·g(v)/σ₀`. The
//! exponential keeps the stiff bristle equation stable at any speed and step (a·h reaches
//! 10³ at 0.1 m/s); the remaining explicit part is the bristle spring on the carriage mass,
//! stable while `√(σ₀/M)·h < 2` (0.07 for the defaults argued in
//! `scenarios/hardware_like.toml`), which [`LuGre::validate`] checks.
use serde::{Deserialize, Serialize};

use super::check_positive;
use crate::error::SettingError;

/// The friction shape (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Friction {
    /// `F = −F_c·(2/π)·atan(gain·ẋ)`: with gain 900 s/m, the shape S_f the paper's
    /// controllers assume, which differs from sign(ẋ) below about 5 mm/s (0.86 there,
    /// 0.5 at 1.1 mm/s). A plant that has it makes the assumed shape testable.
    Atan {
        /// The gain (s/m) of atan.
        gain: f64,
    },
    /// Stribeck and pre-sliding: the LuGre bristle model.
    Lugre(LuGre),
}

/// The LuGre model's settings, relative to the Coulomb level F_c of the model (so one
/// setting fits any carriage).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LuGre {
    /// r = F_s/F_c: the static (breakaway) friction over the Coulomb level, ≥ 1.
    pub static_ratio: f64,
    /// v_s (m/s): the Stribeck velocity, over which the friction falls from F_s to F_c.
    pub stribeck_velocity: f64,
    /// δ: the Stribeck curve's exponent (2: Gaussian, Armstrong-Hélouvry's usual choice).
    #[serde(default = "two")]
    pub exponent: f64,
    /// The bristles' deflection at the Coulomb level (m): σ₀ = F_c/presliding. Rolling
    /// guides show pre-sliding displacements of about 1-10 µm.
    pub presliding: f64,
    /// The damping ratio of the bristle spring on the carriage mass M:
    /// σ₁ = 2·ζ·√(σ₀·M) (default 1: critically damped micro-vibrations).
    #[serde(default = "one")]
    pub damping_ratio: f64,
}

fn two() -> f64 {
    2.0
}

fn one() -> f64 {
    1.0
}

impl LuGre {
    /// Range checks, naming `effects.friction.<key>`; `h` the physics step (s) and `mass` the
    /// carriage's M (kg), for the stability of the explicit bristle spring.
    pub fn validate(&self, f_c: Option<f64>, mass: Option<f64>, h: Option<f64>) -> Result<(), SettingError> {
        let bad = |k: &str, v: f64, why: &str| Err(SettingError::new(format!("effects.friction.{k}"), v, why));
        if !(self.static_ratio.is_finite() && self.static_ratio >= 1.0) {
            return bad("static_ratio", self.static_ratio, "must be >= 1 (F_s over F_c)");
        }
        for (k, v) in [
            ("stribeck_velocity", self.stribeck_velocity),
            ("exponent", self.exponent),
            ("presliding", self.presliding),
        ] {
            check_positive(&format!("friction.{k}"), v)?;
        }
        if !(self.damping_ratio.is_finite() && self.damping_ratio >= 0.0) {
            return bad("damping_ratio", self.damping_ratio, "must be >= 0");
        }
        if let (Some(f_c), Some(m), Some(h)) = (f_c, mass, h) {
            let omega_h = (f_c / self.presliding / m).sqrt() * h;
            let damp_h = 2.0 * self.damping_ratio * omega_h;
            if omega_h + damp_h >= 1.0 {
                return bad(
                    "presliding",
                    self.presliding,
                    &format!(
                        "gives a bristle spring too stiff for the physics step {h:e} s on M = {m} kg (√(σ₀/M)·h·(1 + 2ζ) = {:.3}, must stay below 1): a larger presliding or more substeps",
                        omega_h + damp_h
                    ),
                );
            }
        }
        Ok(())
    }
}

impl Friction {
    /// Range checks, naming `effects.friction.<key>` (the stability check needs the model:
    /// [`FrictionForce::new`]).
    pub fn validate(&self) -> Result<(), SettingError> {
        match *self {
            Friction::Atan { gain } => check_positive("friction.gain", gain),
            Friction::Lugre(l) => l.validate(None, None, None),
        }
    }
}

/// The friction of one run: the shape, the model's Coulomb level and mass, and the bristle
/// state. Allocation-free; each run makes its own, at rest.
#[derive(Clone, Copy, Debug)]
pub struct FrictionForce {
    shape: Friction,
    f_c: f64,
    sigma0: f64,
    sigma1: f64,
    /// The bristle deflection z (m).
    z: f64,
}

impl FrictionForce {
    /// `shape` on a carriage of mass `mass` (kg) whose Coulomb level is `f_c` (N), for
    /// physics steps of `h` s (checked: see [`LuGre::validate`]).
    pub fn new(shape: Friction, f_c: f64, mass: f64, h: f64) -> Result<Self, SettingError> {
        let (sigma0, sigma1) = match shape {
            Friction::Atan { .. } => (0.0, 0.0),
            Friction::Lugre(l) => {
                l.validate(Some(f_c), Some(mass), Some(h))?;
                let s0 = f_c / l.presliding;
                (s0, 2.0 * l.damping_ratio * (s0 * mass).sqrt())
            }
        };
        Ok(Self {
            shape,
            f_c,
            sigma0,
            sigma1,
            z: 0.0,
        })
    }

    /// The Stribeck curve g(v) (N): the sliding friction's magnitude at speed |v|.
    pub fn stribeck(&self, v: f64) -> f64 {
        match self.shape {
            Friction::Atan { .. } => self.f_c,
            Friction::Lugre(l) => {
                self.f_c * (1.0 + (l.static_ratio - 1.0) * (-(v / l.stribeck_velocity).abs().powf(l.exponent)).exp())
            }
        }
    }

    /// The friction force (N) over a physics step of `h` s that starts at velocity `v`
    /// (m/s); advances the bristle state over the step.
    #[inline]
    pub fn step(&mut self, v: f64, h: f64) -> f64 {
        match self.shape {
            Friction::Atan { gain } => -self.f_c * std::f64::consts::FRAC_2_PI * (gain * v).atan(),
            Friction::Lugre(_) => {
                if v == 0.0 {
                    // ż = 0: the bristles hold their deflection.
                    return -self.sigma0 * self.z;
                }
                let g = self.stribeck(v);
                let a = self.sigma0 * v.abs() / g;
                let zdot = v - a * self.z;
                let force = -(self.sigma0 * self.z + self.sigma1 * zdot);
                let z_ss = v.signum() * g / self.sigma0;
                self.z = z_ss + (self.z - z_ss) * (-a * h).exp();
                force
            }
        }
    }

    /// The bristle deflection z (m).
    pub fn deflection(&self) -> f64 {
        self.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lugre() -> LuGre {
        LuGre {
            static_ratio: 1.3,
            stribeck_velocity: 5e-3,
            exponent: 2.0,
            presliding: 2e-6,
            damping_ratio: 1.0,
        }
    }

    #[test]
    fn the_atan_shape_is_the_controllers_s_f() {
        let mut f = FrictionForce::new(Friction::Atan { gain: 900.0 }, 4.6, 20.0, 2e-4).unwrap();
        let want = -4.6 * std::f64::consts::FRAC_2_PI * (900.0f64 * 1e-3).atan();
        assert_eq!(f.step(1e-3, 2e-4), want);
        assert_eq!(f.step(0.0, 2e-4), 0.0);
    }

    #[test]
    fn steady_sliding_follows_the_stribeck_curve() {
        let l = lugre();
        let mut f = FrictionForce::new(Friction::Lugre(l), 4.6, 20.0, 5e-5).unwrap();
        assert!((f.stribeck(0.0) - 1.3 * 4.6).abs() < 1e-12);
        assert!((f.stribeck(5e-3) - 4.6 * (1.0 + 0.3 * (-1.0f64).exp())).abs() < 1e-12);
        assert!((f.stribeck(0.1) - 4.6).abs() < 1e-12);
        for v in [-0.1, -2e-3, 1e-4, 5e-3, 0.05] {
            let mut force = 0.0;
            for _ in 0..40_000 {
                force = f.step(v, 5e-5);
            }
            // z settles at sign(v)·g/σ₀, where ż = 0 and the force is −g·sign(v).
            assert!(
                (force + v.signum() * f.stribeck(v)).abs() < 1e-6 * f.stribeck(v),
                "{v}: {force}"
            );
        }
    }

    #[test]
    fn below_breakaway_the_bristles_are_a_spring() {
        // From rest, a displacement δ at a tiny constant speed v (g(v) = F_s): ż = v·(1 −
        // z/z_s) with z_s = F_s/σ₀, so z = z_s·(1 − exp(−δ/z_s)), about δ while δ ≪ z_s: a
        // spring of stiffness σ₀ = F_c/presliding, damped by σ₁·ż.
        let mut f = FrictionForce::new(Friction::Lugre(lugre()), 4.6, 20.0, 5e-5).unwrap();
        let (v, h, n) = (1e-6, 5e-5, 2000);
        let mut force = 0.0;
        for _ in 0..n {
            force = f.step(v, h);
        }
        let delta = v * h * n as f64; // 0.1 µm
        let sigma0 = 4.6 / 2e-6;
        let sigma1 = 2.0 * (sigma0 * 20.0f64).sqrt();
        let z_s = 1.3 * 4.6 / sigma0;
        let z = z_s * (1.0 - (-delta / z_s).exp());
        assert!((f.deflection() / z - 1.0).abs() < 1e-3, "{} vs {z}", f.deflection());
        assert!((f.deflection() / delta - 1.0).abs() < 0.02);
        // The last step's force used the deflection one step earlier.
        let z_prev = z_s * (1.0 - (-(delta - v * h) / z_s).exp());
        let want = -(sigma0 * z_prev + sigma1 * v * (1.0 - z_prev / z_s));
        assert!((force / want - 1.0).abs() < 1e-3, "{force} vs {want}");
    }

    #[test]
    fn bad_settings_name_their_key() {
        let mut l = lugre();
        l.static_ratio = 0.9;
        let e = Friction::Lugre(l).validate().unwrap_err().to_string();
        assert!(e.contains("effects.friction.static_ratio"), "{e}");
        let mut l = lugre();
        l.presliding = 1e-9; // σ₀ = 4.6e9 N/m on 20 kg: far too stiff for 0.2 ms
        let e = FrictionForce::new(Friction::Lugre(l), 4.6, 20.0, 2e-4)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("effects.friction.presliding") && e.contains("substeps"),
            "{e}"
        );
        assert!(
            Friction::Atan { gain: -1.0 }
                .validate()
                .unwrap_err()
                .to_string()
                .contains("effects.friction.gain")
        );
    }
}
