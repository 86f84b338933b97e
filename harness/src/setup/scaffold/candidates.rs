//! What `init` can drive in a model ([`candidates`]): every slide joint driven by exactly
//! one plain motor with a positive gear and no spring; and for every other slide, and every
//! joint of another type that an actuator drives, why not and what would make it an axis
//! ([`Refusal`]). The checks are those a scenario's axes get ([`crate::plant::model`]'s
//! `resolve` and the truth's gear), so that `init` never offers an axis a run refuses.
use mujoco_rs::mujoco_c::{mjtBias, mjtDyn, mjtGain, mjtJoint, mjtTrn, mjtWrap};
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

/// Why a joint is no axis of the harness, and the fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// A hinge, ball or free joint that an actuator drives.
    #[error("joint '{joint}' is a {kind} joint, driven by '{actuator}': the plant (1) is linear motion, a slide")]
    NotSlide {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
        /// An actuator on it.
        actuator: String,
    },
    /// A slide no actuator drives.
    #[error("slide joint '{joint}' has no actuator (add <motor joint=\"{joint}\" gear=\"...\"/> to drive it)")]
    NoActuator {
        /// The joint.
        joint: String,
    },
    /// A slide a motor drives through a tendon.
    #[error(
        "slide joint '{joint}' is driven by '{actuator}' through tendon '{tendon}' (a tendon drive): the harness drives a joint's motor directly; give the motor joint=\"{joint}\" in place of tendon=\"{tendon}\""
    )]
    Tendon {
        /// The joint.
        joint: String,
        /// The actuator.
        actuator: String,
        /// Its tendon.
        tendon: String,
    },
    /// A slide several actuators drive.
    #[error("slide joint '{joint}' is driven by {} actuators ({}): an axis of the harness has exactly one motor; keep one", actuators.len(), actuators.join(", "))]
    Several {
        /// The joint.
        joint: String,
        /// Its actuators.
        actuators: Vec<String>,
    },
    /// A slide whose actuator is not a plain motor.
    #[error(
        "slide joint '{joint}': actuator '{actuator}' is not a plain motor (fixed gain, no bias, no dynamics): a position or velocity actuator is a controller of its own; use <motor>"
    )]
    NotMotor {
        /// The joint.
        joint: String,
        /// The actuator.
        actuator: String,
    },
    /// A slide with a spring.
    #[error(
        "slide joint '{joint}' has a spring (stiffness = {stiffness}): the plant (1) has none; set its stiffness to 0 to drive it"
    )]
    Spring {
        /// The joint.
        joint: String,
        /// Its stiffness (N/m).
        stiffness: f64,
    },
    /// A slide whose motor pushes against the joint's axis (or not at all).
    #[error(
        "slide joint '{joint}': motor '{actuator}' has gear {gear} (its force per unit command along the joint's axis): the plant (1) needs E > 0; flip the signs of the gear and of the joint's axis"
    )]
    Gear {
        /// The joint.
        joint: String,
        /// The motor.
        actuator: String,
        /// Its gear times its gain.
        gear: f64,
    },
}

/// Every slide joint of `model` the harness can drive, with its motor; and, for the others
/// (and the joints of other types that something drives), why not.
pub fn candidates(model: &MjModel) -> (Vec<Candidate>, Vec<Refusal>) {
    let name = |t, i| model.id_to_name(t, i).map_or_else(|| format!("#{i}"), String::from);
    let act = |a: usize| name(MjtObjBase::mjOBJ_ACTUATOR, a);
    let nu = model.actuator_trntype().len();
    let (mut ok, mut not) = (vec![], vec![]);
    for j in 0..model.jnt_type().len() {
        let joint = name(MjtObjBase::mjOBJ_JOINT, j);
        let direct: Vec<usize> = (0..nu)
            .filter(|&a| {
                model.actuator_trntype()[a] == mjtTrn::mjTRN_JOINT && model.actuator_trnid()[a][0] as usize == j
            })
            .collect();
        let kind = model.jnt_type()[j];
        if kind != mjtJoint::mjJNT_SLIDE {
            if let Some(&a) = direct.first() {
                let kind = match kind {
                    mjtJoint::mjJNT_HINGE => "hinge",
                    mjtJoint::mjJNT_BALL => "ball",
                    _ => "free",
                };
                not.push(Refusal::NotSlide {
                    joint,
                    kind,
                    actuator: act(a),
                });
            }
            continue;
        }
        match refusal(model, j, &joint, &direct) {
            Some(r) => not.push(r),
            None => ok.push(Candidate {
                names: AxisNames {
                    joint,
                    actuator: act(direct[0]),
                },
                body: name(MjtObjBase::mjOBJ_BODY, model.jnt_bodyid()[j] as usize),
            }),
        }
    }
    (ok, not)
}

/// Why slide joint `j` (named `joint`, driven directly by the actuators `direct`) is no
/// axis; none: it is one.
fn refusal(model: &MjModel, j: usize, joint: &str, direct: &[usize]) -> Option<Refusal> {
    let name = |t, i| model.id_to_name(t, i).map_or_else(|| format!("#{i}"), String::from);
    let joint = joint.to_string();
    let a = match direct {
        [] => {
            return Some(match tendon_drive(model, j) {
                Some((a, t)) => Refusal::Tendon {
                    joint,
                    actuator: name(MjtObjBase::mjOBJ_ACTUATOR, a),
                    tendon: name(MjtObjBase::mjOBJ_TENDON, t),
                },
                None => Refusal::NoActuator { joint },
            });
        }
        [a] => *a,
        many => {
            return Some(Refusal::Several {
                joint,
                actuators: many.iter().map(|&a| name(MjtObjBase::mjOBJ_ACTUATOR, a)).collect(),
            });
        }
    };
    let actuator = name(MjtObjBase::mjOBJ_ACTUATOR, a);
    if model.actuator_gaintype()[a] != mjtGain::mjGAIN_FIXED
        || model.actuator_biastype()[a] != mjtBias::mjBIAS_NONE
        || model.actuator_dyntype()[a] != mjtDyn::mjDYN_NONE
    {
        return Some(Refusal::NotMotor { joint, actuator });
    }
    let stiffness = model.jnt_stiffness()[j];
    if stiffness != 0.0 {
        return Some(Refusal::Spring { joint, stiffness });
    }
    let gear = model.actuator_gear()[a][0] * model.actuator_gainprm()[a][0];
    if !(gear.is_finite() && gear > 0.0) {
        return Some(Refusal::Gear { joint, actuator, gear });
    }
    None
}

/// An actuator that drives joint `j` through a tendon, with the tendon.
fn tendon_drive(model: &MjModel, j: usize) -> Option<(usize, usize)> {
    (0..model.actuator_trntype().len())
        .filter(|&a| model.actuator_trntype()[a] == mjtTrn::mjTRN_TENDON)
        .find_map(|a| {
            let t = model.actuator_trnid()[a][0] as usize;
            let (adr, num) = (model.tendon_adr()[t] as usize, model.tendon_num()[t] as usize);
            (adr..adr + num)
                .any(|w| {
                    model.wrap_type()[w] == mjtWrap::mjWRAP_JOINT
                        && model.wrap_objid()[w] as usize == j
                        && model.wrap_prm()[w] != 0.0
                })
                .then_some((a, t))
        })
}
