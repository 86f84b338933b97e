//! The drive between the controller's output and the motor's force: the output converter
//! (`effects.dac`), the current amplifier (`effects.amplifier`) and the motor's force constant
//! along the travel (`effects.force_constant`).
//!
//! ```text
//! v_k ─ D(·) ─ w_k ─ DAC ─ w_q ─ (delay) ─ amplifier ─ u(t) ─ × k_f(y) ─ ctrl ─ motor: gear·ctrl
//! ```
//!
//! The paper's dead-zone is simulated in software on the dSPACE board (Section IV: "a linear
//! motor drive system preceded by a simulated unknown nonsymmetric dead-zone"), so the
//! converter comes after it: the DS1103's 16-bit DAC over ±10 V writes `D(v_k)` at the
//! control instant and holds it for the period (a zero-order hold, as every period of the
//! harness). The amplifier is continuous: it is integrated within each physics step.
//!
//! | key | model |
//! |-----|-------|
//! | `dac = {bits, range}` | `w_q = LSB·round(w/LSB)`, `LSB = 2·range/2^bits`, codes clipped to `[−2^(bits−1), 2^(bits−1) − 1]` |
//! | `amplifier = {bandwidth_hz, order, damping_ratio, saturation, slew_rate}` | the command clipped to ±saturation (V); the current loop first order `u̇ = ω(w − u)` or second order `ü = ω²(w − u) − 2ζω·u̇` (ω = 2π·bandwidth); its output's rate limited to ±slew_rate (V/s) |
//! | `force_constant = {gradient, amplitude, pitch, phase}` | the motor force scaled by `k_f(y) = 1 + gradient·y + amplitude·sin(2π·y/pitch + φ)` |
//!
//! The amplifier is integrated exactly for its input held over a physics step (a zero-order
//! hold, the matrix exponential of its linear dynamics) on `n` internal steps, with the rate
//! limit applied on each, and MuJoCo's `ctrl` for the step is the output's mean over the
//! step (trapezoidal over the internal points): the impulse the motor gives in the step,
//! since the force is linear in the output. So a fast current loop gives nearly the same
//! motion at 1 physics substep per period as at 4, rather than acting one step late.
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use super::{check_finite, check_positive};
use crate::error::SettingError;

/// The output converter: a `bits`-bit DAC over ±`range` V.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dac {
    /// The converter's resolution (bits).
    pub bits: u32,
    /// Its full scale ±range (V).
    pub range: f64,
}

impl Dac {
    /// One code's width (V).
    pub fn lsb(&self) -> f64 {
        2.0 * self.range / 2f64.powi(self.bits as i32)
    }

    /// The voltage the converter writes for the command `w` (V).
    #[inline]
    pub fn convert(&self, w: f64) -> f64 {
        let lsb = self.lsb();
        let half = 2f64.powi(self.bits as i32 - 1);
        (w / lsb).round().clamp(-half, half - 1.0) * lsb
    }

    /// Range checks, naming `effects.dac.<field>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        if !(2..=32).contains(&self.bits) {
            return Err(SettingError::new(
                "effects.dac.bits",
                self.bits as f64,
                "must be 2 to 32 bits",
            ));
        }
        if !(self.range.is_finite() && self.range > 0.0) {
            return Err(SettingError::new(
                "effects.dac.range",
                self.range,
                "must be a positive voltage",
            ));
        }
        Ok(())
    }
}

/// The current amplifier (see the module comment); every part optional.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Amplifier {
    /// The current loop's bandwidth (Hz): the −3 dB frequency of the first-order loop, the
    /// natural frequency of the second-order one. None: no lag.
    #[serde(default)]
    pub bandwidth_hz: Option<f64>,
    /// 1 or 2 (default 1).
    #[serde(default = "first_order")]
    pub order: u8,
    /// ζ of the second-order loop (default 0.7).
    #[serde(default = "damping")]
    pub damping_ratio: f64,
    /// The command's limit ±saturation (V). None: unlimited.
    #[serde(default)]
    pub saturation: Option<f64>,
    /// The output's rate limit (V/s). None: unlimited.
    #[serde(default)]
    pub slew_rate: Option<f64>,
}

fn first_order() -> u8 {
    1
}

fn damping() -> f64 {
    0.7
}

impl Amplifier {
    /// Range checks, naming `effects.amplifier.<field>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        let bad = |k: &str, v: f64, why: &str| Err(SettingError::new(format!("effects.amplifier.{k}"), v, why));
        for (k, v) in [
            ("bandwidth_hz", self.bandwidth_hz),
            ("saturation", self.saturation),
            ("slew_rate", self.slew_rate),
        ] {
            if let Some(v) = v {
                check_positive(&format!("amplifier.{k}"), v)?;
            }
        }
        if !(self.order == 1 || self.order == 2) {
            return bad("order", self.order as f64, "must be 1 or 2");
        }
        if !(self.damping_ratio.is_finite() && self.damping_ratio > 0.0) {
            return bad("damping_ratio", self.damping_ratio, "must be a positive number");
        }
        Ok(())
    }
}

/// Most internal steps per physics step.
const MAX_INTERNAL: usize = 64;

/// One run's amplifier: its discretization for the physics step and its state.
/// Allocation-free.
#[derive(Clone, Copy, Debug)]
pub struct AmplifierState {
    amp: Amplifier,
    /// Internal steps per physics step, and the discretization of one: x ← Φ·x + Γ·w.
    n: usize,
    dt: f64,
    phi: [[f64; 2]; 2],
    gamma: [f64; 2],
    /// Output u and its rate u̇ (the rate only for the second order).
    x: [f64; 2],
}

impl AmplifierState {
    /// `amp` for physics steps of `h` s, at rest at 0 V.
    pub fn new(amp: Amplifier, h: f64) -> Self {
        let omega = amp.bandwidth_hz.map(|f| std::f64::consts::TAU * f);
        // Enough internal steps for the mean over the step and the rate limit to be resolved:
        // ω·dt ≤ 1/16 with a lag (the trapezoid's error on the mean is then below 3·10⁻⁴ of
        // a step), 8 for a rate limit alone, 1 for a bare limit.
        let n = match (omega, amp.slew_rate) {
            (Some(w), _) => ((16.0 * w * h).ceil() as usize).clamp(1, MAX_INTERNAL),
            (None, Some(_)) => 8,
            (None, None) => 1,
        };
        let dt = h / n as f64;
        let (phi, gamma) = match (omega, amp.order) {
            (None, _) => ([[0.0, 0.0], [0.0, 0.0]], [1.0, 0.0]),
            (Some(w), 1) => {
                let e = (-w * dt).exp();
                ([[e, 0.0], [0.0, 0.0]], [1.0 - e, 0.0])
            }
            (Some(w), _) => {
                // The zero-order-hold discretization of [u, u̇]' = A·[u, u̇] + b·w from the
                // exponential of the augmented matrix [[A, b], [0, 0]]·dt.
                let z = amp.damping_ratio;
                let m = Matrix3::new(0.0, 1.0, 0.0, -w * w, -2.0 * z * w, w * w, 0.0, 0.0, 0.0) * dt;
                let e = m.exp();
                ([[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]], [e[(0, 2)], e[(1, 2)]])
            }
        };
        Self {
            amp,
            n,
            dt,
            phi,
            gamma,
            x: [0.0; 2],
        }
    }

    /// The amplifier's output now (V).
    pub fn output(&self) -> f64 {
        self.x[0]
    }

    /// Advances one physics step with the command `w` (V) held; returns the output's mean
    /// over the step (V).
    #[inline]
    pub fn step(&mut self, w: f64) -> f64 {
        let w = match self.amp.saturation {
            Some(s) => w.clamp(-s, s),
            None => w,
        };
        let lagged = self.amp.bandwidth_hz.is_some();
        if !lagged && self.amp.slew_rate.is_none() {
            // A bare limit: the output is the (clipped) command from the step's start.
            self.x = [w, 0.0];
            return w;
        }
        let mut sum = 0.5 * self.x[0];
        for i in 0..self.n {
            let before = self.x[0];
            let mut next = if lagged {
                [
                    self.phi[0][0] * self.x[0] + self.phi[0][1] * self.x[1] + self.gamma[0] * w,
                    self.phi[1][0] * self.x[0] + self.phi[1][1] * self.x[1] + self.gamma[1] * w,
                ]
            } else {
                [w, 0.0]
            };
            if let Some(s) = self.amp.slew_rate {
                let most = s * self.dt;
                let change = next[0] - before;
                if change.abs() > most {
                    next[0] = before + most.copysign(change);
                    if self.amp.order == 2 {
                        next[1] = s.copysign(change);
                    }
                }
            }
            self.x = next;
            sum += if i + 1 == self.n { 0.5 * next[0] } else { next[0] };
        }
        sum / self.n as f64
    }
}

/// The motor's force constant along the travel, relative to its nominal value (which E and
/// the truth keep): `k_f(y) = 1 + gradient·y + amplitude·sin(2π·y/pitch + phase)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceConstant {
    /// Linear change (1/m) from y = 0.
    #[serde(default)]
    pub gradient: f64,
    /// Relative amplitude of the periodic part.
    #[serde(default)]
    pub amplitude: f64,
    /// Its period (m).
    #[serde(default = "unit_pitch")]
    pub pitch: f64,
    /// Its phase (rad) at y = 0.
    #[serde(default)]
    pub phase: f64,
}

fn unit_pitch() -> f64 {
    1.0
}

impl ForceConstant {
    /// The force constant's factor at position `y` (1: nominal).
    #[inline]
    pub fn factor(&self, y: f64) -> f64 {
        1.0 + self.gradient * y + self.amplitude * (std::f64::consts::TAU * y / self.pitch + self.phase).sin()
    }

    /// Range checks, naming `effects.force_constant.<field>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        for (k, v) in [
            ("gradient", self.gradient),
            ("amplitude", self.amplitude),
            ("phase", self.phase),
        ] {
            check_finite(&format!("force_constant.{k}"), v)?;
        }
        check_positive("force_constant.pitch", self.pitch)?;
        if self.amplitude.abs() >= 0.5 {
            return Err(SettingError::new(
                "effects.force_constant.amplitude",
                self.amplitude,
                "must be below 0.5 (a variation of the force constant, not a different motor)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn amp(bandwidth_hz: Option<f64>, order: u8) -> Amplifier {
        Amplifier {
            bandwidth_hz,
            order,
            damping_ratio: 0.5,
            saturation: None,
            slew_rate: None,
        }
    }

    #[test]
    fn the_dac_rounds_to_its_codes_and_clips() {
        let d = Dac { bits: 16, range: 10.0 };
        assert_eq!(d.lsb(), 20.0 / 65536.0);
        for w in [0.0, 1e-5, 0.123_456, -3.3, 9.9] {
            let q = d.convert(w);
            assert!((q - w).abs() <= 0.5 * d.lsb() + 1e-15, "{w} -> {q}");
            assert_eq!((q / d.lsb()).fract(), 0.0);
        }
        assert_eq!(d.convert(12.0), 10.0 - d.lsb());
        assert_eq!(d.convert(-12.0), -10.0);
        assert!(Dac { bits: 1, range: 10.0 }.validate().is_err());
    }

    #[test]
    fn a_first_order_loop_has_its_step_response() {
        // 2 kHz: τ = 79.6 µs. The step's mean over each 50 µs physics step is the exact
        // integral of 1 − exp(−t/τ) over it.
        let h = 5e-5;
        let mut a = AmplifierState::new(amp(Some(2000.0), 1), h);
        let w = std::f64::consts::TAU * 2000.0;
        for k in 0..8 {
            let mean = a.step(1.0);
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            let exact = 1.0 - ((-w * t0).exp() - (-w * t1).exp()) / (w * h);
            assert!((mean - exact).abs() < 3e-4, "step {k}: {mean} vs {exact}");
            assert!((a.output() - (1.0 - (-w * t1).exp())).abs() < 1e-12);
        }
    }

    #[test]
    fn a_second_order_loop_overshoots_as_its_damping_says() {
        let mut a = AmplifierState::new(amp(Some(1000.0), 2), 5e-5);
        let mut peak: f64 = 0.0;
        for _ in 0..400 {
            a.step(1.0);
            peak = peak.max(a.output());
        }
        let zeta: f64 = 0.5;
        let want = 1.0 + (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp(); // 1.163
        assert!((peak - want).abs() < 5e-3, "{peak} vs {want}");
        assert!((a.output() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn saturation_and_slew_limit_the_output() {
        let mut a = AmplifierState::new(
            Amplifier {
                saturation: Some(10.0),
                slew_rate: Some(2e4),
                ..amp(None, 1)
            },
            2e-4,
        );
        // 2·10⁴ V/s: 4 V per 0.2 ms step; the mean of the first step's ramp is 2 V.
        assert!((a.step(50.0) - 2.0).abs() < 1e-12);
        assert!((a.output() - 4.0).abs() < 1e-12);
        assert!((a.step(50.0) - 6.0).abs() < 1e-12);
        // 8 → 10 V in the first half of the third step, then clipped at 10 V: mean 9.5 V.
        assert!((a.step(50.0) - 9.5).abs() < 1e-12);
        assert_eq!(a.output(), 10.0);
        assert_eq!(a.step(50.0), 10.0);
        // A bare amplifier passes the command through.
        let mut bare = AmplifierState::new(amp(None, 1), 2e-4);
        assert_eq!(bare.step(3.25), 3.25);
        assert_eq!(bare.output(), 3.25);
    }

    #[test]
    fn the_force_constant_follows_its_formula() {
        let k = ForceConstant {
            gradient: 0.1,
            amplitude: 0.02,
            pitch: 0.2,
            phase: 0.0,
        };
        assert_eq!(k.factor(0.0), 1.0);
        assert!((k.factor(0.05) - (1.005 + 0.02)).abs() < 1e-15);
        assert!(
            ForceConstant { amplitude: 0.7, ..k }
                .validate()
                .unwrap_err()
                .to_string()
                .contains("effects.force_constant.amplitude")
        );
    }
}
