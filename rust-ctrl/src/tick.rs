//! One control tick's arithmetic, shared by every loop that runs a controller against a
//! plant: the suite's MuJoCo loop (`harness::plant::closed_loop`) and the Python module's `Loop`.
//!
//! ```text
//! (q_k, v_k) = sensor(x_k)                              quantize, differentiate, noise
//! v_k        = controller.step(t_k, r(t_k), q_k, v_k)
//! w_k        = D(v_k)                                    the plant's simulated dead-zone (2), if any
//! w_out      = w_{k−d}   (0 while k < d)                 a computation delay of d periods
//! ```
//!
//! The caller owns the plant: it passes the true position `x_k` in and applies `w_out`.
//! Nothing here allocates; the delay line is a fixed ring of [`MAX_DELAY`] slots.
use crate::deadzone::DeadZone;
use crate::error::ParamError;
use crate::interface::{Controller, Input, Measurement, Output, Reference};
use crate::sensor::Sensor;

/// Most periods of computation delay a tick can hold.
pub const MAX_DELAY: usize = 8;

/// What one tick measured and commanded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickOut {
    /// The measured position the controller saw (m).
    pub q: f64,
    /// The measured velocity it saw (m/s).
    pub qv: f64,
    /// The controller's output: the command `v` and its breakdown.
    pub out: Output,
    /// The motor voltage for this period: `D(v)` of this tick, or of `delay` ticks ago.
    pub w: f64,
}

/// The sensor, the dead-zone and the delay line of one axis (see the module comment).
#[derive(Clone, Debug)]
pub struct TickCore {
    sensor: Sensor,
    dead_zone: Option<DeadZone>,
    delay: usize,
    pending: [f64; MAX_DELAY],
    k: usize,
}

impl TickCore {
    /// The plant's `dead_zone` in front of the motor (none: `w = v`), and `delay` periods
    /// between measurement and output, at most [`MAX_DELAY`].
    pub fn new(sensor: Sensor, dead_zone: Option<DeadZone>, delay: usize) -> Result<Self, ParamError> {
        if delay > MAX_DELAY {
            return Err(ParamError::OutsideBounds {
                field: "delay".into(),
                value: delay as f64,
                min: 0.0,
                max: MAX_DELAY as f64,
            });
        }
        Ok(Self {
            sensor,
            dead_zone,
            delay,
            pending: [0.0; MAX_DELAY],
            k: 0,
        })
    }

    /// One tick at time `t` with reference `r`, the plant's true position `x`: exactly
    /// [`TickCore::measure`], the controller's step, then [`TickCore::command`].
    #[inline]
    pub fn tick(&mut self, t: f64, r: Reference, x: f64, ctrl: &mut dyn Controller) -> TickOut {
        let (q, qv) = self.measure(x);
        let out = ctrl.step(&Input {
            t,
            reference: r,
            measured: Measurement { x: q, v: qv },
        });
        let w = self.command(out.v);
        TickOut { q, qv, out, w }
    }

    /// The first half of a tick, for a loop whose controller is outside (the gantry as an
    /// FMU: the host's controller comes between the two halves): the sensor reads the true
    /// position `x` and gives `(q_k, v_k)`.
    #[inline]
    pub fn measure(&mut self, x: f64) -> (f64, f64) {
        self.sensor.read(x)
    }

    /// The second half of a tick: the command `v` through the dead-zone and the delay line,
    /// the motor voltage of this period. Call it once per [`TickCore::measure`].
    #[inline]
    pub fn command(&mut self, v: f64) -> f64 {
        let mut w = match &self.dead_zone {
            Some(dz) => dz.apply(v),
            None => v,
        };
        if self.delay > 0 {
            w = std::mem::replace(&mut self.pending[self.k % self.delay], w);
        }
        self.k += 1;
        w
    }

    /// Ticks done since construction.
    pub fn ticks(&self) -> usize {
        self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pd::{Pd, PdParams};

    #[test]
    fn a_delay_of_two_outputs_the_voltage_of_two_ticks_ago() {
        let dz = Some(DeadZone::EXP1);
        let mut ctrl = Pd::new("PD", PdParams::default()).unwrap();
        let mut now = TickCore::new(Sensor::new(0.0, 2e-4, 0.0, 0).unwrap(), dz, 0).unwrap();
        let mut late = TickCore::new(Sensor::new(0.0, 2e-4, 0.0, 0).unwrap(), dz, 2).unwrap();
        let r = |k: usize| Reference {
            x: 1e-3 * k as f64,
            v: 5.0,
            a: 0.0,
        };
        let (mut w_now, mut w_late) = (vec![], vec![]);
        for k in 0..6 {
            let t = k as f64 * 2e-4;
            w_now.push(now.tick(t, r(k), 0.0, &mut ctrl).w);
            w_late.push(late.tick(t, r(k), 0.0, &mut ctrl).w);
        }
        assert_eq!(&w_late[..2], &[0.0, 0.0]);
        assert_eq!(&w_late[2..], &w_now[..4]);
        assert!(w_now.iter().all(|w| *w != 0.0), "{w_now:?}");
        assert_eq!(late.ticks(), 6);
    }

    #[test]
    fn the_dead_zone_maps_the_command() {
        let dz = DeadZone::EXP1;
        let mut ctrl = Pd::new("PD", PdParams::default()).unwrap();
        let mut core = TickCore::new(Sensor::new(0.5e-6, 2e-4, 0.0, 0).unwrap(), Some(dz), 0).unwrap();
        let o = core.tick(
            0.0,
            Reference {
                x: 1e-3,
                v: 0.0,
                a: 0.0,
            },
            0.0,
            &mut ctrl,
        );
        assert_eq!(o.w, dz.apply(o.out.v));
        assert_eq!((o.q, o.qv), (0.0, 0.0));
        let mut bare = TickCore::new(Sensor::new(0.5e-6, 2e-4, 0.0, 0).unwrap(), None, 0).unwrap();
        let o = bare.tick(
            0.0,
            Reference {
                x: 1e-3,
                v: 0.0,
                a: 0.0,
            },
            0.0,
            &mut ctrl,
        );
        assert_eq!(o.w, o.out.v);
        assert!(TickCore::new(Sensor::new(0.0, 2e-4, 0.0, 0).unwrap(), Some(dz), MAX_DELAY + 1).is_err());
    }
}
