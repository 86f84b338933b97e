//! A plain discrete plant of eq. (1), for this crate's tests and benches (no MuJoCo):
//!
//! ```text
//! ẍ = E·D(v) − B·ẋ − A·S_f(ẋ) + f_u,   v held constant over each period Ts (zero-order hold)
//! ```
//!
//! integrated by RK4 with `substeps` steps per period, one tick of [`TickCore`] per period
//! (the paper's [`Encoder`], the controller, the dead-zone), as in the MuJoCo harness. Here friction *is* the controller's `S_f`, so this is the ideal case of
//! Theorem 2; the MuJoCo harness is the real test.
use crate::deadzone::DeadZone;
use crate::interface::{Controller, Output};
use crate::norms::Norms;
use crate::reference::Sinusoids;
use crate::s_f;
use crate::sensor::{Encoder, Sensor};
use crate::tick::TickCore;

/// Parameters of (1), Section IV's identified values by default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// E: the motor's gain over the moving mass (m/s²/V).
    pub e: f64,
    /// B: the viscous friction over the mass (1/s).
    pub b: f64,
    /// A: the Coulomb friction over the mass (m/s²).
    pub a: f64,
    /// Constant lumped disturbance f_u (m/s²).
    pub f_u: f64,
    /// The simulated dead-zone in front of the motor (volts, without E).
    pub dead_zone: DeadZone,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self {
            e: 1.55,
            b: 0.8,
            a: 0.23,
            f_u: 0.0,
            dead_zone: DeadZone::EXP1,
        }
    }
}

impl PlantParams {
    /// The true θ of (37): `[B, A, E·m_r, E·m_r·b_r, E·m_l, E·m_l·b_l]`.
    pub fn theta(&self) -> [f64; 6] {
        let p = self.dead_zone.scaled(self.e).products();
        [self.b, self.a, p[0], p[1], p[2], p[3]]
    }
}

/// The result of a closed-loop run.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopResult {
    /// RMS of x − x_d over the last `period` seconds (true position), m.
    pub rms: f64,
    /// The largest |x − x_d| over them, m.
    pub max: f64,
    /// The controller's last output.
    pub last: Output,
}

/// Runs `ctrl` on the plant along `traj` for `duration` s from rest at x = 0.
pub fn run_closed_loop(
    ctrl: &mut dyn Controller,
    plant: PlantParams,
    traj: &Sinusoids,
    ts: f64,
    duration: f64,
    period: f64,
) -> LoopResult {
    const SUBSTEPS: usize = 8;
    let sensor = Sensor::new(Encoder::RESOLUTION_PAPER, ts, 0.0, 0).expect("the paper's encoder");
    let mut core = TickCore::new(sensor, Some(plant.dead_zone), 0).expect("no delay");
    let (mut x, mut xd) = (0.0f64, 0.0f64);
    let n = (duration / ts).round() as usize;
    let n_last = (period / ts).round() as usize;
    let mut errors = Vec::with_capacity(n_last.min(n));
    let mut last = Output::default();
    let h = ts / SUBSTEPS as f64;
    for k in 0..n {
        let t = k as f64 * ts;
        let r = traj.at(t);
        if k + n_last >= n {
            errors.push(x - r.x);
        }
        let tick = core.tick(t, r, x, ctrl);
        last = tick.out;
        let w = tick.w;
        let f = |v: f64| plant.e * w - plant.b * v - plant.a * s_f(v) + plant.f_u;
        for _ in 0..SUBSTEPS {
            let (k1x, k1v) = (xd, f(xd));
            let (k2x, k2v) = (xd + 0.5 * h * k1v, f(xd + 0.5 * h * k1v));
            let (k3x, k3v) = (xd + 0.5 * h * k2v, f(xd + 0.5 * h * k2v));
            let (k4x, k4v) = (xd + h * k3v, f(xd + h * k3v));
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            xd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
    }
    let norms = Norms::of(errors);
    LoopResult {
        rms: norms.rms,
        max: norms.max,
        last,
    }
}
