//! What `init` can drive in a model: every slide joint with exactly one plain motor
//! ([`candidates`]), and for the other joints that have actuators, why not.
use mujoco_rs::mujoco_c::{mjtBias, mjtDyn, mjtGain, mjtJoint, mjtTrn};
use mujoco_rs::prelude::*;

use crate::plant::mjcf::AxisNames;

/// A slide joint the harness can drive, and what it found about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Its joint and motor.
    pub names: AxisNames,
    /// The body the joint moves (where payloads go).
    pub body: String,
}

/// Every slide joint of `model` driven by exactly one plain motor (fixed gain, no bias, no
/// dynamics), with that motor; and, for the others, why not.
pub fn candidates(model: &MjModel) -> (Vec<Candidate>, Vec<String>) {
    let name = |t, i| model.id_to_name(t, i).map_or_else(|| format!("#{i}"), String::from);
    let nu = model.actuator_trntype().len();
    let (mut ok, mut not) = (vec![], vec![]);
    for j in 0..model.jnt_type().len() {
        let jn = name(MjtObjBase::mjOBJ_JOINT, j);
        let acts: Vec<usize> = (0..nu)
            .filter(|&a| {
                model.actuator_trntype()[a] == mjtTrn::mjTRN_JOINT && model.actuator_trnid()[a][0] as usize == j
            })
            .collect();
        if model.jnt_type()[j] != mjtJoint::mjJNT_SLIDE {
            if !acts.is_empty() {
                not.push(format!(
                    "joint '{jn}' is not a slide joint (the plant (1) is linear motion)"
                ));
            }
            continue;
        }
        match acts.as_slice() {
            [] => not.push(format!("slide joint '{jn}' has no actuator")),
            [a] => {
                let a = *a;
                if model.actuator_gaintype()[a] != mjtGain::mjGAIN_FIXED
                    || model.actuator_biastype()[a] != mjtBias::mjBIAS_NONE
                    || model.actuator_dyntype()[a] != mjtDyn::mjDYN_NONE
                {
                    not.push(format!(
                        "slide joint '{jn}': actuator '{}' is not a plain motor",
                        name(MjtObjBase::mjOBJ_ACTUATOR, a)
                    ));
                } else {
                    ok.push(Candidate {
                        names: AxisNames {
                            joint: jn,
                            actuator: name(MjtObjBase::mjOBJ_ACTUATOR, a),
                        },
                        body: name(MjtObjBase::mjOBJ_BODY, model.jnt_bodyid()[j] as usize),
                    });
                }
            }
            _ => not.push(format!("slide joint '{jn}' has {} actuators", acts.len())),
        }
    }
    (ok, not)
}
