//! The ground truth of one axis, read from the compiled model ([`AxisTruth`]): M from
//! MuJoCo's `dof_M0`, B, A and E from the dof's damping, frictionloss and the motor's gear
//! over M, and gravity along the axis (less MuJoCo's `gravcomp` counterbalance) over M.
use std::path::Path;

use mujoco_rs::mujoco_c::mjtDisableBit;
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;

use crate::error::HarnessError;
use crate::plant::mjcf::AxisNames;
use crate::plant::model::AxisIndex;

/// The physical parameters of one axis, from the compiled model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxisTruth {
    /// Effective mass M (kg).
    pub mass: f64,
    /// B = damping/M (1/s).
    pub b: f64,
    /// A = frictionloss/M (m/s²).
    pub a: f64,
    /// E = gear·gain/M (m/s²/V).
    pub e: f64,
    /// g_a: gravity's acceleration along the axis (m/s²), the weight of everything the
    /// joint moves projected on its direction, over M. 0 for a horizontal axis. See
    /// [`AxisTruth::theta`] for how it enters the truth.
    #[serde(default)]
    pub gravity: f64,
}

impl AxisTruth {
    /// The paper's θ for a dead-zone `dz` (in volts, without E) in front of this axis.
    ///
    /// **Gravity.** Along a tilted or vertical axis gravity is a known constant force: in
    /// (1) it is part of f_u, constant, `g_a` = [`AxisTruth::gravity`]. A constant is what
    /// the regressor's `−1` column of (26) multiplies on each branch of the dead-zone, so on
    /// the branch `v ≥ b_r` the plant reads `ẍ = −Bẋ − A·S_f + m_r·v − (m_r·b_r − g_a)`,
    /// and likewise on the left. The estimates that converge are therefore the intercepts
    /// shifted by gravity: the truth of `m_r*b_r` is `E·m_r·b_r − g_a`, of `m_l*b_l`
    /// `E·m_l·b_l − g_a`, and of C1/C2/C4's `f_N` (the nominal f_u) `g_a`. This is the
    /// reading in which the paper's structure still holds (Assumption 2: the shifted
    /// `m_r·b_r` stays positive and `m_l·b_l` negative, which [`Gantry::configure`](crate::plant::model::Gantry::configure)'s
    /// callers check through Ω); the alternative, gravity left to d̂_c, cannot converge,
    /// since d̂_c and the intercepts are not separately identifiable on one branch.
    /// Horizontal axes have `g_a = 0` exactly and the truth of eq. (37).
    pub fn theta(&self, dz: &DeadZone) -> [f64; 6] {
        let p = dz.scaled(self.e).products();
        [self.b, self.a, p[0], p[1] - self.gravity, p[2], p[3] - self.gravity]
    }

    /// The lumped θ = [B, A, E, f_N = g_a] of C1/C2/C4.
    pub fn theta_lumped(&self) -> [f64; 4] {
        [self.b, self.a, self.e, self.gravity]
    }
}

pub(super) fn truth(
    model: &MjModel,
    path: &Path,
    names: &AxisNames,
    ix: &AxisIndex,
) -> Result<AxisTruth, HarnessError> {
    let bad = |what, value: f64, must| HarnessError::BadJointParameter {
        path: path.into(),
        name: names.joint.clone(),
        what,
        value,
        must,
    };
    let mass = model.dof_m0()[ix.dof];
    if !(mass.is_finite() && mass > 1e-9) {
        return Err(bad("effective mass", mass, "> 0 kg"));
    }
    let damping = model.dof_damping()[ix.dof];
    let friction = model.dof_frictionloss()[ix.dof];
    let gear = model.actuator_gear()[ix.actuator][0] * model.actuator_gainprm()[ix.actuator][0];
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(bad("damping", damping, ">= 0"));
    }
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(bad("frictionloss", friction, ">= 0"));
    }
    if !(gear.is_finite() && gear > 0.0) {
        return Err(bad("actuator gear", gear, "> 0"));
    }
    Ok(AxisTruth {
        mass,
        b: damping / mass,
        a: friction / mass,
        e: gear / mass,
        gravity: gravity_along(model, names, mass),
    })
}

/// g_a (m/s²): gravity's force on the slide at `qpos0`, over M. For a slide, the
/// generalized force of gravity is `(g·axis)·Σ m_b·(1 − gravcomp_b)` over the bodies the
/// joint moves (a body's `gravcomp` is MuJoCo's counterbalance, a fraction of its weight),
/// with the axis in the world frame from MuJoCo's kinematics; a horizontal axis gives
/// exactly 0.
fn gravity_along(model: &MjModel, names: &AxisNames, mass: f64) -> f64 {
    let Some(j) = model.name_to_id(MjtObjBase::mjOBJ_JOINT, &names.joint) else {
        return 0.0;
    };
    if model.opt().disableflags & (mjtDisableBit::mjDSBL_GRAVITY as i32) != 0 {
        return 0.0;
    }
    let g = model.opt().gravity;
    let mut data = MjData::new(model);
    data.kinematics();
    let axis = data.xaxis()[j];
    let along = g[0] * axis[0] + g[1] * axis[1] + g[2] * axis[2];
    if along == 0.0 {
        return 0.0;
    }
    let root = model.jnt_bodyid()[j] as usize;
    let in_subtree = |mut b: usize| loop {
        if b == root {
            break true;
        }
        if b == 0 {
            break false;
        }
        b = model.body_parentid()[b] as usize;
    };
    let weight: f64 = (0..model.body_mass().len())
        .filter(|&b| in_subtree(b))
        .map(|b| model.body_mass()[b] * (1.0 - model.body_gravcomp()[b]))
        .sum();
    along * weight / mass
}
