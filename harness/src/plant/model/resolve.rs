//! One axis's names resolved to indices, once, and checked for what the plant (1) needs of
//! them: a slide joint driven by exactly one plain motor (fixed gain, no bias, no
//! dynamics), no spring; the actuator's limits become warnings, naming the element.
use crate::error::Warning;
use std::path::Path;

use mujoco_rs::mujoco_c::{mjtBias, mjtDyn, mjtGain, mjtJoint, mjtTrn};
use mujoco_rs::prelude::*;

use crate::error::HarnessError;
use crate::plant::mjcf::AxisNames;
use crate::plant::model::AxisIndex;

fn actuator_name(model: &MjModel, a: usize) -> String {
    model
        .id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
        .map_or_else(|| format!("#{a}"), String::from)
}

/// Resolves one axis's names to indices and checks what the plant (1) needs of them: a
/// slide joint driven by exactly one plain motor. Clipping (`ctrlrange`, `forcerange`,
/// `actuatorfrcrange`) is allowed and goes into `warnings`, naming the element.
pub(super) fn resolve(
    model: &MjModel,
    path: &Path,
    names: &AxisNames,
    warnings: &mut Vec<Warning>,
) -> Result<AxisIndex, HarnessError> {
    let missing_joint = || HarnessError::MissingJoint {
        path: path.into(),
        name: names.joint.clone(),
    };
    if names.joint.contains('\0') {
        return Err(missing_joint());
    }
    let j = model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, &names.joint)
        .ok_or_else(missing_joint)?;
    if model.jnt_type()[j] != mjtJoint::mjJNT_SLIDE {
        return Err(HarnessError::NotSlide {
            path: path.into(),
            name: names.joint.clone(),
        });
    }
    let missing_act = || HarnessError::MissingActuator {
        path: path.into(),
        name: names.actuator.clone(),
    };
    if names.actuator.contains('\0') {
        return Err(missing_act());
    }
    let a = model
        .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &names.actuator)
        .ok_or_else(missing_act)?;
    if model.actuator_trntype()[a] != mjtTrn::mjTRN_JOINT || model.actuator_trnid()[a][0] as usize != j {
        return Err(HarnessError::ActuatorTransmission {
            path: path.into(),
            name: names.actuator.clone(),
            joint: names.joint.clone(),
        });
    }
    if model.actuator_gaintype()[a] != mjtGain::mjGAIN_FIXED
        || model.actuator_biastype()[a] != mjtBias::mjBIAS_NONE
        || model.actuator_dyntype()[a] != mjtDyn::mjDYN_NONE
    {
        return Err(HarnessError::NotMotor {
            path: path.into(),
            name: names.actuator.clone(),
        });
    }
    // Another actuator on the same joint would add a force the harness neither commands
    // nor knows (its ctrl stays 0, but a bias or a second motor's gain would not).
    let others: Vec<String> = (0..model.actuator_trntype().len())
        .filter(|&b| {
            b != a && model.actuator_trntype()[b] == mjtTrn::mjTRN_JOINT && model.actuator_trnid()[b][0] as usize == j
        })
        .map(|b| format!("'{}'", actuator_name(model, b)))
        .collect();
    if !others.is_empty() {
        return Err(HarnessError::AxisRule {
            path: path.into(),
            element: format!("joint '{}'", names.joint),
            rule: format!(
                "is driven by actuator '{}' and also by {}: an axis of the harness has exactly one motor",
                names.actuator,
                others.join(", ")
            ),
        });
    }
    let stiffness = model.jnt_stiffness()[j];
    if stiffness != 0.0 {
        return Err(HarnessError::AxisRule {
            path: path.into(),
            element: format!("joint '{}'", names.joint),
            rule: format!("has stiffness = {stiffness}: a spring on a driven axis is not in the plant (1), must be 0"),
        });
    }
    let limit = command_limits(model, path, names, j, a, warnings);
    let range = model.jnt_limited()[j].then(|| model.jnt_range()[j]);
    Ok(AxisIndex {
        qpos: model.jnt_qposadr()[j] as usize,
        dof: model.jnt_dofadr()[j] as usize,
        actuator: a,
        range,
        ctrl_limit: limit,
    })
}

/// The voltages joint `j`'s actuator `a` passes: its `ctrlrange`, and its `forcerange` and
/// the joint's `actuatorfrcrange` divided by the gear (MuJoCo clips to the narrowest); none
/// where nothing clips. Each limit goes into `warnings`, naming the element.
fn command_limits(
    model: &MjModel,
    path: &Path,
    names: &AxisNames,
    j: usize,
    a: usize,
    warnings: &mut Vec<Warning>,
) -> Option<[f64; 2]> {
    let gear = model.actuator_gear()[a][0] * model.actuator_gainprm()[a][0];
    let mut limit = [f64::NEG_INFINITY, f64::INFINITY];
    let mut clip = |lo: f64, hi: f64, what: String| {
        warnings.push(Warning::model(format!(
            "{what} clips the command of axis '{}' to [{lo:.6}, {hi:.6}] V; a run reports the ticks it saturates",
            names.joint
        )));
        limit = [limit[0].max(lo), limit[1].min(hi)];
    };
    let act = actuator_name(model, a);
    if model.actuator_ctrllimited()[a] {
        let [lo, hi] = model.actuator_ctrlrange()[a];
        clip(
            lo,
            hi,
            format!("{}: actuator '{act}' ctrlrange = [{lo}, {hi}]", path.display()),
        );
    }
    if gear > 0.0 {
        if model.actuator_forcelimited()[a] {
            let [lo, hi] = model.actuator_forcerange()[a];
            clip(
                lo / gear,
                hi / gear,
                format!("{}: actuator '{act}' forcerange = [{lo}, {hi}] N", path.display()),
            );
        }
        if model.jnt_actfrclimited()[j] {
            let [lo, hi] = model.jnt_actfrcrange()[j];
            clip(
                lo / gear,
                hi / gear,
                format!(
                    "{}: joint '{}' actuatorfrcrange = [{lo}, {hi}] N",
                    path.display(),
                    names.joint
                ),
            );
        }
    }
    limit.iter().any(|v| v.is_finite()).then_some(limit)
}
