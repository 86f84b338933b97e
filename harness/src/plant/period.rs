//! One control period of the Y axis's plant besides the tick core (`PlantPeriod`: the
//! converter, the motor command, f_u, a plant change, the physics steps with the effects
//! between them), and the checks after it that turn a run gone wrong into
//! [`HarnessError::Diverged`]. The closed loop and the stepped plant both step through it.
use std::sync::Arc;

use mujoco_rs::mujoco_c::mjtWarning;
use mujoco_rs::prelude::*;

use crate::error::{Divergence, HarnessError, SettingError};
use crate::plant::effects::{AmplifierState, FrictionForce};
use crate::plant::model::Gantry;
use crate::plant::settings::LoopSpec;
use crate::plant::trace::Saturation;

/// MuJoCo's warnings that end a run, with the quantity each names.
const BAD_WARNINGS: [(mjtWarning, &str); 4] = [
    (mjtWarning::mjWARN_BADQPOS, "qpos"),
    (mjtWarning::mjWARN_BADQVEL, "qvel"),
    (mjtWarning::mjWARN_BADQACC, "qacc"),
    (mjtWarning::mjWARN_BADCTRL, "ctrl"),
];

/// MuJoCo's warnings and Y's travel after the physics of tick `step` (ending at `t`): a bad
/// qpos/qvel/qacc/ctrl or a non-finite position is a divergence; the end of travel is
/// [`HarnessError::EndOfTravel`].
#[inline]
pub(crate) fn check(
    data: &MjData<Arc<MjModel>>,
    step: usize,
    t: f64,
    iq: usize,
    range: [f64; 2],
) -> Result<(), HarnessError> {
    let warnings = data.warning();
    for (w, quantity) in BAD_WARNINGS {
        if warnings[w as usize].number > 0 {
            return Err(HarnessError::Diverged {
                step,
                t,
                what: Divergence::Mujoco { quantity },
            });
        }
    }
    check_travel(data, step, t, "y", iq, range)
}

/// The axis (`name`, qpos index `iq`) is finite and inside its travel.
#[inline]
pub(crate) fn check_travel(
    data: &MjData<Arc<MjModel>>,
    step: usize,
    t: f64,
    name: &'static str,
    iq: usize,
    range: [f64; 2],
) -> Result<(), HarnessError> {
    let x = data.qpos()[iq];
    if !x.is_finite() {
        return Err(HarnessError::Diverged {
            step,
            t,
            what: Divergence::NotFinite { axis: name, x },
        });
    }
    if x < range[0] || x > range[1] {
        return Err(HarnessError::EndOfTravel {
            step,
            t,
            axis: name,
            x,
            range,
        });
    }
    Ok(())
}

/// Y's plant over one control period besides the tick core: the converter, the motor
/// command and its clipping count, f_u, a plant change, and the physics steps with the
/// effects that act between them (the amplifier, the force constant, cogging, ripple and a
/// friction shape). The closed loop ([`crate::plant::AxisLoop::run_axes`]) and the stepped plant
/// ([`crate::plant::stepped::SteppedPlant`], the gantry as an FMU) both step through it, so the two give
/// the same plant bit for bit. Made per run; it allocates nothing.
#[derive(Debug)]
pub(crate) struct PlantPeriod {
    iq: usize,
    idof: usize,
    ia: usize,
    /// Y's travel (m).
    pub(crate) range: [f64; 2],
    force_per_accel: f64,
    gear: f64,
    /// The physics step, which the amplifier and a friction shape integrate over.
    h: f64,
    has_fu: bool,
    per_step_force: bool,
    per_step_drive: bool,
    friction: Option<FrictionForce>,
    amplifier: Option<AmplifierState>,
    next_change: usize,
    y_limit: Option<[f64; 2]>,
    pub(crate) saturation: Saturation,
}

impl PlantPeriod {
    pub(crate) fn new(g: &Gantry, spec: &LoopSpec) -> Result<Self, SettingError> {
        let fx = &spec.effects;
        let h = spec.ts / g.substeps as f64;
        // The Coulomb level a friction shape applies (taken out of MuJoCo: `Gantry::take_friction`).
        let f_c = g.truth_y.a * g.truth_y.mass;
        Ok(Self {
            iq: g.y.qpos,
            idof: g.y.dof,
            ia: g.y.actuator,
            range: g.y.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            force_per_accel: g.truth_y.mass,
            gear: g.truth_y.e * g.truth_y.mass,
            h,
            has_fu: !spec.disturbance.is_zero() || fx.f_u.is_some(),
            per_step_force: fx.has_per_step_force(),
            per_step_drive: fx.has_per_step_drive(),
            friction: fx
                .friction
                .map(|fr| FrictionForce::new(fr, f_c, g.truth_y.mass, h))
                .transpose()?,
            amplifier: fx.amplifier.map(|a| AmplifierState::new(a, h)),
            next_change: 0,
            y_limit: g.y.ctrl_limit,
            saturation: Saturation::default(),
        })
    }

    /// The converter writes the tick core's voltage `w` (D(v), delayed, if so) at the
    /// control instant `t`: Y's motor command, counted where the actuator clips it.
    #[inline]
    pub(crate) fn apply(&mut self, data: &mut MjData<Arc<MjModel>>, spec: &LoopSpec, t: f64, w: f64) -> f64 {
        let w = match &spec.effects.dac {
            Some(d) => d.convert(w),
            None => w,
        };
        data.ctrl_mut()[self.ia] = w;
        self.saturation.count(w, self.y_limit, t);
        w
    }

    /// The period from `t`: f_u, a payload change due at `t`, and the physics steps with Y's
    /// command `w` (from [`PlantPeriod::apply`]). Returns f_u (m/s²).
    #[inline]
    pub(crate) fn period(
        &mut self,
        g: &Gantry,
        spec: &LoopSpec,
        data: &mut MjData<Arc<MjModel>>,
        t: f64,
        w: f64,
    ) -> f64 {
        let fx = &spec.effects;
        let (iq, idof, ia) = (self.iq, self.idof, self.ia);
        let f_u = if self.has_fu {
            spec.disturbance.at(t) + fx.f_u.map_or(0.0, |d| d.at(t))
        } else {
            0.0
        };
        if self.has_fu {
            data.qfrc_applied_mut()[idof] = self.force_per_accel * f_u;
        }
        if let Some(c) = g.changes.get(self.next_change)
            && t >= c.at
        {
            // A payload picked up or put down at t_k: the plant of the next steps. The
            // state carries on (an Arc's count, no allocation).
            data.swap_model(c.model.clone());
            self.next_change += 1;
        }
        for _ in 0..g.substeps {
            let mut motor = w;
            let (y, ydot) = (data.qpos()[iq], data.qvel()[idof]);
            if self.per_step_drive {
                // The amplifier's mean output over the step, scaled by the force
                // constant where the carriage is.
                if let Some(a) = self.amplifier.as_mut() {
                    motor = a.step(motor);
                }
                if let Some(k) = &fx.force_constant {
                    motor *= k.factor(y);
                }
                data.ctrl_mut()[ia] = motor;
            }
            if self.per_step_force {
                // Cogging and ripple depend on the position, a friction shape on the
                // velocity: computed before every physics step.
                let fr = self.friction.as_mut().map_or(0.0, |f| f.step(ydot, self.h));
                data.qfrc_applied_mut()[idof] = self.force_per_accel * f_u + fx.force(y, fr, self.gear * motor);
            }
            data.step();
        }
        f_u
    }
}
