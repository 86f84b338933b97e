//! The joints no axis drives ([`OtherJoint`]), found once when a model is configured, and
//! how each relates to a driven axis through MuJoCo's kinematic tree: it rides on the axis
//! (its body moves with the carriage: a pole on a cart), it carries the axis (the axis
//! rides on it: a floating base), or it is apart (neither; the mass matrix has no term
//! between them, so only a contact or a tendon could couple them).
//!
//! The plant (1) is one rigid mass. A joint that rides on or carries the axis makes the
//! mass the axis sees change with its own motion, so the truth's M (MuJoCo's `dof_M0`, at
//! qpos0) holds only while it keeps still; a run then records the range the axis's mass
//! took ([`crate::plant::trace::MassRange`]). `plant.lock` takes such a joint out of the
//! model (its body welded where qpos0 puts it).
use mujoco_rs::mujoco_c::mjtJoint;
use mujoco_rs::prelude::*;

use crate::plant::mjcf;

/// How a joint no axis drives relates to a driven axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// Its body moves with the axis's carriage: the axis carries it.
    RidesOn,
    /// The axis's carriage moves with it: it carries the axis.
    Carries,
    /// Neither: no term of the mass matrix between them.
    Apart,
}

/// A joint of the model that no axis drives.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OtherJoint {
    /// Its name (`#i` where it has none).
    pub name: String,
    /// `slide`, `hinge`, `ball` or `free`.
    pub kind: &'static str,
    /// The body it moves.
    pub body: String,
    /// How it relates to Y.
    pub relation: Relation,
}

impl OtherJoint {
    /// Whether its motion changes the mass the axis sees.
    pub fn couples(&self) -> bool {
        self.relation != Relation::Apart
    }

    /// What a user should know of it, as a warning of the model at `path`.
    pub fn describe(&self, path: &std::path::Path, axis: &str) -> String {
        let (what, consequence) = match self.relation {
            Relation::RidesOn => (
                format!("rides on axis '{axis}' (its body moves with the carriage)"),
                "the mass the axis sees changes as it moves, so the truth's M (at qpos0) holds only while it keeps still; summary.json records the range the axis's mass took (plant.y.mass_range); `plant.lock = [\"NAME\"]` welds it where qpos0 puts it",
            ),
            Relation::Carries => (
                format!("carries axis '{axis}' (the carriage moves with its body)"),
                "the mass the axis sees changes as it moves, so the truth's M (at qpos0) holds only while it keeps still; summary.json records the range the axis's mass took (plant.y.mass_range); `plant.lock = [\"NAME\"]` welds it where qpos0 puts it",
            ),
            Relation::Apart => (
                format!("neither rides on nor carries axis '{axis}'"),
                "no term of the mass matrix couples them (a contact or a tendon could)",
            ),
        };
        format!(
            "{}: joint '{}' ({}, body '{}') is driven by nothing the suite commands; it {what}: {}",
            path.display(),
            self.name,
            self.kind,
            self.body,
            consequence.replace("NAME", &self.name)
        )
    }
}

/// The joints of `model` other than the driven axes' (`driven`: their joint ids), each
/// with its relation to the axis of dof `axis_dof`. The joints the suite's own variants add
/// (a yaw hinge, a resonant mount) are mechanisms of the scenario, not of the model, and
/// are left out.
pub fn other_joints(model: &MjModel, driven: &[usize], axis_dof: usize) -> Vec<OtherJoint> {
    let name = |t, i| model.id_to_name(t, i).map_or_else(|| format!("#{i}"), String::from);
    let parent = model.dof_parentid();
    // Whether dof `a` is an ancestor of dof `b` (or `b` itself).
    let above = |a: usize, mut b: i32| {
        while b >= 0 {
            if b as usize == a {
                return true;
            }
            b = parent[b as usize];
        }
        false
    };
    (0..model.jnt_type().len())
        .filter(|j| !driven.contains(j))
        .filter_map(|j| {
            let n = name(MjtObjBase::mjOBJ_JOINT, j);
            if n == mjcf::YAW_JOINT || n == mjcf::LOAD_MOUNT_JOINT {
                return None;
            }
            let kind = match model.jnt_type()[j] {
                mjtJoint::mjJNT_SLIDE => "slide",
                mjtJoint::mjJNT_HINGE => "hinge",
                mjtJoint::mjJNT_BALL => "ball",
                _ => "free",
            };
            let nd = match kind {
                "slide" | "hinge" => 1,
                "ball" => 3,
                _ => 6,
            };
            let d0 = model.jnt_dofadr()[j] as usize;
            let relation = if (d0..d0 + nd).any(|d| above(axis_dof, d as i32)) {
                Relation::RidesOn
            } else if (d0..d0 + nd).any(|d| above(d, axis_dof as i32)) {
                Relation::Carries
            } else {
                Relation::Apart
            };
            Some(OtherJoint {
                name: n,
                kind,
                body: name(MjtObjBase::mjOBJ_BODY, model.jnt_bodyid()[j] as usize),
                relation,
            })
        })
        .collect()
}
