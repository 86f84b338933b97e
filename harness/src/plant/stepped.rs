//! The scenario's plant as a component another program steps: what the closed loop of
//! [`crate::plant`] does on either side of the controller, with the controller taken out.
//! The gantry as an FMU (`fmu-export/`) is this, behind the FMI 2.0 C API.
//!
//! ```text
//! new / after each step, at t_k:   (q_k, q̇_k) = sensor(x_k)      outputs: q, q̇, x, ẋ, tool, w
//! step(v_k):                       w_k = D(v_k), delayed          the tick core's second half
//!                                  converter, ctrl, f_u, payload   sim's `PlantPeriod`, as the loop
//!                                  mj_step × substeps (effects)
//!                                  divergence check at t_{k+1}
//! ```
//!
//! Both halves are the very code the closed loop runs ([`TickCore::measure`] and
//! [`TickCore::command`], and the loop's `PlantPeriod`), so a host that reads `q_k`, computes
//! `v_k` with the same controller and steps gives the native run's trajectory bit for bit.
//! The two-axis scenario's X axis is driven too (its own encoder, no dead-zone); a Y-only
//! scenario leaves X alone, as the loop does. The sensor also reads `x_n` after the last
//! step, which the loop (which stops there) never does: it changes nothing before it.
use std::sync::Arc;

use mujoco_rs::prelude::*;
use rust_ctrl::tick::TickCore;

use crate::error::Divergence;
use crate::error::HarnessError;
use crate::plant::model::{AxisIndex, Gantry};
use crate::plant::period::{PlantPeriod, check, check_travel};
use crate::plant::settings::LoopSpec;

/// One axis's signals at the current instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisSignals {
    /// The encoder's position (m): rounded to the resolution, with noise and the
    /// sub-division error where the scenario has them.
    pub q: f64,
    /// The backward-difference (or filtered) velocity of the encoder (m/s).
    pub qv: f64,
    /// MuJoCo's true position (m).
    pub x: f64,
    /// MuJoCo's true velocity (m/s).
    pub xdot: f64,
}

/// What the plant puts out at time `t`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantOutputs {
    /// The instant (s).
    pub t: f64,
    /// The Y axis.
    pub y: AxisSignals,
    /// Y's motor voltage over the last period: the dead-zone's output D(v) (delayed and
    /// converted, where the scenario says so); 0 before the first step.
    pub w: f64,
    /// The X axis, where the scenario drives it (a two-axis scenario).
    pub x: Option<AxisSignals>,
    /// The tool point in the world (m), where the model has the tool site.
    pub tool: Option<[f64; 3]>,
}

/// The plant of one scenario, stepped one control period at a time (see the module comment).
#[derive(Debug)]
pub struct SteppedPlant {
    gantry: Arc<Gantry>,
    spec: LoopSpec,
    data: MjData<Arc<MjModel>>,
    y: TickCore,
    /// X's tick core and indices, in a two-axis scenario.
    x: Option<(TickCore, AxisIndex)>,
    drive: PlantPeriod,
    k: usize,
    out: PlantOutputs,
}

impl SteppedPlant {
    /// The plant at t = 0 as the closed loop starts it: each axis at rest where it starts
    /// (`LoopSpec::place_at_start`). `spec` must be valid for `gantry` ([`LoopSpec::validate`],
    /// [`LoopSpec::check_model`]), as an [`crate::Experiment`]'s is.
    pub fn new(gantry: Arc<Gantry>, spec: LoopSpec) -> Result<Self, HarnessError> {
        let mut data = MjData::new(gantry.model.clone());
        data.reset();
        spec.place_at_start(&gantry, &mut data);
        let y = spec.y_core()?;
        let x = match &spec.x_axis {
            Some(_) => {
                let (ix, _) = gantry.x_or("x_axis")?;
                Some((spec.x_core()?, ix))
            }
            None => None,
        };
        let drive = PlantPeriod::new(&gantry, &spec)?;
        let mut plant = Self {
            gantry,
            spec,
            data,
            y,
            x,
            drive,
            k: 0,
            out: PlantOutputs::default(),
        };
        plant.measure();
        Ok(plant)
    }

    /// Periods stepped so far.
    pub fn steps(&self) -> usize {
        self.k
    }

    /// Whether X is driven (a two-axis scenario): [`SteppedPlant::step`] then takes X's command.
    pub fn drives_x(&self) -> bool {
        self.x.is_some()
    }

    /// The outputs at the current instant `k·Ts`.
    pub fn outputs(&self) -> &PlantOutputs {
        &self.out
    }

    /// How often Y's actuator clipped the command so far.
    pub fn saturation(&self) -> crate::plant::Saturation {
        self.drive.saturation
    }

    /// One control period with Y's command `v_y` and X's `v_x` (V; ignored where X is not
    /// driven). A non-finite command, a MuJoCo warning, a non-finite state or the end of
    /// travel is [`HarnessError::Diverged`] with the step and the time; the plant is then
    /// left where it stopped.
    pub fn step(&mut self, v_y: f64, v_x: f64) -> Result<(), HarnessError> {
        let k = self.k;
        let t = k as f64 * self.spec.ts;
        for (name, v, used) in [("y", v_y, true), ("x", v_x, self.x.is_some())] {
            if used && !v.is_finite() {
                return Err(HarnessError::Diverged {
                    step: k,
                    t,
                    what: Divergence::Command { axis: name, v },
                });
            }
        }
        let g = &*self.gantry;
        let w = self.y.command(v_y);
        let w = self.drive.apply(&mut self.data, &self.spec, t, w);
        if let Some((core, ix)) = &mut self.x {
            self.data.ctrl_mut()[ix.actuator] = core.command(v_x);
        }
        self.drive.period(g, &self.spec, &mut self.data, t, w);
        let end = t + self.spec.ts;
        check(&self.data, k, end, g.y.qpos, self.drive.range)?;
        if let Some((_, ix)) = &self.x {
            let range = ix.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
            check_travel(&self.data, k, end, "x", ix.qpos, range)?;
        }
        self.k += 1;
        self.out.w = w;
        self.measure();
        Ok(())
    }

    /// The encoders read the state at `k·Ts`; the tool point from the kinematics.
    fn measure(&mut self) {
        let g = &*self.gantry;
        let x = self.data.qpos()[g.y.qpos];
        let (q, qv) = self.y.measure(self.spec.effects.encoder_reading(x));
        self.out.t = self.k as f64 * self.spec.ts;
        self.out.y = AxisSignals {
            q,
            qv,
            x,
            xdot: self.data.qvel()[g.y.dof],
        };
        if let Some((core, ix)) = &mut self.x {
            let xx = self.data.qpos()[ix.qpos];
            let (q, qv) = core.measure(xx);
            self.out.x = Some(AxisSignals {
                q,
                qv,
                x: xx,
                xdot: self.data.qvel()[ix.dof],
            });
        }
        if let Some(site) = g.tool_site {
            // Positions only; the next mj_step recomputes them from the same state.
            self.data.kinematics();
            self.out.tool = Some(self.data.site_xpos()[site]);
        }
    }
}
