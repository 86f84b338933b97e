//! Model variants: `models/gantry.xml` changed by MuJoCo's own model editing (MjSpec),
//! never by a copied XML file. A variant adds payloads to the carriages and the cross-axis
//! mechanisms below; its ground truth is read from the compiled variant like any model's.
//!
//! # Mechanisms (all off by default, so the default model stays the ideal one)
//!
//! **Squareness** `α` (rad): the Y rail is rotated about z by `α`, i.e. the `y` slide's
//! axis becomes `(−sin α, cos α, 0)` (positive α tilts +Y towards −X). The Y encoder reads
//! along its own rail, so it sees nothing; the tool point moves `Δy·(−sin α, cos α)`
//! when Y moves `Δy`. First-order estimate of the error Y's motion induces at the tool
//! point, in X, that the encoders cannot see:
//!
//! ```text
//! e_tool,x(t) ≈ −sin α · (y(t) − y(0))          e_tool,y ≈ (cos α − 1)·Δy ≈ 0
//! ```
//!
//! Dynamically, the mass matrix gains `M_xy = −m_Y sin α` (m_Y: everything Y carries),
//! so Y's acceleration pushes X with `m_Y sin α ÿ`: at α = 50 µrad and ÿ ≈ 2 m/s² that is
//! 2 mN against X's 9 N of dry friction, so a holding X axis does not slip.
//!
//! **Yaw compliance** of the X carriage: a hinge about z between the X slide and the
//! carriage, at `pivot` (m, in the X carriage's frame), with `stiffness` k (N·m/rad) and
//! `damping` c (N·m·s/rad). Everything the X carriage carries (its beam, the Y carriage,
//! the load, payloads) yaws by ψ. Torque balance about the pivot in the frame that
//! accelerates with the X slide (quasi-static, valid far below the yaw mode
//! `ω_ψ = √(k/J_pivot)`; at k = 10⁶ N·m/rad and J ≈ 2.7 kg·m² that is 96 Hz, against
//! trajectory (35)'s 0.4–0.6 Hz), with `r_i = (x_i − x_p, y_i − y_p)` each body's centre
//! of mass from the pivot:
//!
//! ```text
//! k·ψ ≈ S_y·ẍ − S_x·ÿ,    S_y = Σ_all m_i·(y_i − y_p),    S_x = Σ_Y-carried m_i·(x_i − x_p)
//! ```
//!
//! and the tool point at `r_t` moves `ψ·ẑ × r_t`:
//!
//! ```text
//! e_tool,x ≈ −ψ·(y_t − y_p),      e_tool,y ≈ ψ·(x_t − x_p)
//! ```
//!
//! The X and Y encoders (on the slides) see none of it. The slide itself feels only the
//! yaw's reaction `−S_y·ψ̈`, of order `(ω/ω_ψ)²` smaller.
//!
//! **Tool-point offset** (m): where the tool point sits in the Y carriage's frame
//! (default: the file's, 8 cm above the carriage on the load). On a rigid orthogonal
//! model it changes nothing (the tool translates with the carriage: estimate 0). With yaw
//! compliance it is the Abbe arm: an offset `d_x` gives the Y-direction error
//! `ψ·(x_t − x_p)` above, which X's motion induces at the tool point.
//!
//! These estimates are computed by [`crate::measure::crossaxis::estimate`] from the compiled
//! variant (masses and positions from MuJoCo's kinematics) and the reference trajectories,
//! and printed beside the measured figures; `tests/it/cross_axis.rs` checks each within 20 %.
use std::path::Path;

use mujoco_rs::mujoco_c::{mjtJoint, mjtLimited};
use mujoco_rs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{LoadError, SettingError};
use crate::plant::mjcf;

/// Yaw compliance of the X carriage (a hinge about z with a spring and a damper).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Yaw {
    /// Torsional stiffness k (N·m/rad), > 0.
    pub stiffness: f64,
    /// Torsional damping c (N·m·s/rad), ≥ 0.
    #[serde(default)]
    pub damping: f64,
    /// The hinge's position in the X carriage's frame (m); default: its centre of mass.
    #[serde(default)]
    pub pivot: Option<[f64; 3]>,
}

/// The cross-axis mechanisms of a variant (see the module comment for each one's model).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mechanisms {
    /// Squareness error between the axes (rad); 0 = orthogonal.
    pub squareness: f64,
    /// Yaw compliance of the X carriage; none = rigid.
    pub yaw: Option<Yaw>,
    /// The tool point in the Y carriage's frame (m); none = the model's own site.
    pub tool_offset: Option<[f64; 3]>,
}

impl Mechanisms {
    /// Whether the mechanisms are those of the ideal gantry (none).
    pub fn is_ideal(&self) -> bool {
        self.squareness == 0.0 && self.yaw.is_none() && self.tool_offset.is_none()
    }

    /// Range checks, naming `mechanisms.<key>`.
    pub fn validate(&self) -> Result<(), SettingError> {
        let bad =
            |k: &str, v: crate::error::Value, must: &str| Err(SettingError::new(format!("mechanisms.{k}"), v, must));
        let s = self.squareness;
        if !(s.is_finite() && s.abs() < 0.1) {
            return bad(
                "squareness",
                s.into(),
                "must be a finite angle below 0.1 rad in magnitude",
            );
        }
        if let Some(y) = &self.yaw {
            if !(y.stiffness.is_finite() && y.stiffness > 0.0) {
                return bad(
                    "yaw.stiffness",
                    y.stiffness.into(),
                    "must be a positive stiffness (N m/rad)",
                );
            }
            if !(y.damping.is_finite() && y.damping >= 0.0) {
                return bad("yaw.damping", y.damping.into(), "must be >= 0 (N m s/rad)");
            }
            if let Some(p) = y.pivot
                && !p.iter().all(|v| v.is_finite())
            {
                return bad("yaw.pivot", format!("{p:?}").into(), "must be finite (m)");
            }
        }
        if let Some(t) = self.tool_offset
            && !t.iter().all(|v| v.is_finite())
        {
            return bad("tool_offset", format!("{t:?}").into(), "must be finite (m)");
        }
        Ok(())
    }
}

/// A payload: `mass` (kg) fixed to `body` at `offset` (m, in that body's frame).
#[derive(Clone, Debug, PartialEq)]
pub struct PayloadSpec {
    /// The body it is fixed to.
    pub body: String,
    /// Its mass (kg).
    pub mass: f64,
    /// Its position in the body's frame (m).
    pub offset: [f64; 3],
}

/// Everything a variant changes in the model file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Variant {
    /// The names of the elements it edits (the scenario's `[plant]`): Y's joint (tilted by
    /// squareness), the payload body (the resonance's mount, the tool offset's origin), the
    /// tool site. X's carriage is the body of X's joint.
    pub plant: crate::plant::mjcf::PlantMap,
    /// The payloads added.
    pub payloads: Vec<PayloadSpec>,
    /// The cross-axis mechanisms.
    pub mechanisms: Mechanisms,
    /// The load mounted through a spring-damper (see [`crate::plant::effects`]).
    pub resonance: Option<crate::plant::effects::Resonance>,
    /// The X carriage's body (the body of X's joint), which `mechanisms.yaw` hinges; none:
    /// `x_carriage`.
    pub x_carriage: Option<String>,
    /// Numeric attributes of named elements set first, before the rest of the variant
    /// (a fit's `model.<element>.<name>.<attribute>` keys).
    pub edits: Vec<crate::plant::attribute::AttributeEdit>,
}

impl Variant {
    /// Whether it changes nothing: the plain file.
    pub fn is_none(&self) -> bool {
        self.payloads.is_empty()
            && self.mechanisms.is_ideal()
            && self.resonance.is_none()
            && self.plant.lock.is_empty()
            && self.edits.is_empty()
    }
}

/// Builds the variant `v` of the model file at `path` with MjSpec and compiles it (through
/// [`crate::plant::model::compile`], which checks the file first). `v`'s settings are checked with
/// the scenario; here only the elements they need are looked for.
pub(crate) fn edit(path: &Path, v: &Variant) -> Result<MjModel, LoadError> {
    debug_assert!(
        v.mechanisms.validate().is_ok(),
        "mechanisms are checked with the scenario"
    );
    let missing = |key: &str, element: &'static str, name: &str, purpose: &'static str| LoadError::MissingElement {
        key: key.into(),
        element,
        name: name.into(),
        purpose,
    };
    let mut spec = MjSpec::from_xml(path).map_err(LoadError::Edit)?;
    crate::plant::attribute::apply_all(&mut spec, &v.edits)?;
    lock_and_load(&mut spec, v, &missing)?;
    let m = &v.mechanisms;
    let names = &v.plant;
    // Y's direction after the squareness error: its axis turned about z by α (for the
    // default model's (0, 1, 0): (−sin α, cos α, 0)). The resonant mount slides along it.
    let mut y_axis = [0.0, 1.0, 0.0];
    if m.squareness != 0.0 || v.resonance.is_some() {
        let key = if m.squareness != 0.0 {
            "mechanisms.squareness"
        } else {
            "effects.resonance"
        };
        let j = spec
            .joint_mut(&names.y.joint)
            .ok_or_else(|| missing(key, "joint", &names.y.joint, " to move along"))?;
        let a = *j.axis_mut();
        let (s, c) = m.squareness.sin_cos();
        y_axis = if m.squareness != 0.0 {
            [a[0] * c - a[1] * s, a[0] * s + a[1] * c, a[2]]
        } else {
            a
        };
        *j.axis_mut() = y_axis;
    }
    if let Some(yaw) = m.yaw {
        let x_carriage = v.x_carriage.as_deref().unwrap_or(mjcf::X_CARRIAGE);
        let pivot = match yaw.pivot {
            Some(p) => p,
            None => {
                let b = spec
                    .body_mut(x_carriage)
                    .ok_or_else(|| missing("mechanisms.yaw", "body", x_carriage, ""))?;
                *b.ipos_mut()
            }
        };
        let b = spec
            .body_mut(x_carriage)
            .ok_or_else(|| missing("mechanisms.yaw", "body", x_carriage, ""))?;
        // Added after the body's slide `x`: MuJoCo composes a body's joints in order, so
        // the carriage first slides, then yaws about the pivot.
        let h = b.add_joint();
        h.set_name(mjcf::YAW_JOINT).map_err(LoadError::Edit)?;
        h.set_type(mjtJoint::mjJNT_HINGE);
        *h.axis_mut() = [0.0, 0.0, 1.0];
        *h.pos_mut() = pivot;
        h.stiffness_mut()[0] = yaw.stiffness;
        h.damping_mut()[0] = yaw.damping;
        h.set_frictionloss(0.0);
        h.set_armature(0.0);
        h.set_limited(mjtLimited::mjLIMITED_FALSE);
    }
    if let Some(r) = v.resonance {
        // The load's own mass from the spec: the spring is set for its natural frequency.
        let b = spec.body_mut(&names.payload_body).ok_or_else(|| {
            missing(
                "effects.resonance",
                "body",
                &names.payload_body,
                " to mount compliantly",
            )
        })?;
        let mass = b.mass();
        let w = std::f64::consts::TAU * r.frequency_hz;
        let (k, c) = (mass * w * w, 2.0 * r.damping_ratio * mass * w);
        let axis = y_axis;
        let j = b.add_joint();
        j.set_name(mjcf::LOAD_MOUNT_JOINT).map_err(LoadError::Edit)?;
        j.set_type(mjtJoint::mjJNT_SLIDE);
        *j.axis_mut() = axis;
        j.stiffness_mut()[0] = k;
        j.damping_mut()[0] = c;
        j.set_frictionloss(0.0);
        j.set_armature(0.0);
        j.set_limited(mjtLimited::mjLIMITED_FALSE);
    }
    if let Some(t) = m.tool_offset {
        let load_pos = *spec
            .body_mut(&names.payload_body)
            .ok_or_else(|| missing("mechanisms.tool_offset", "body", &names.payload_body, ""))?
            .pos_mut();
        let s = spec
            .site_mut(&names.tool_site)
            .ok_or_else(|| missing("mechanisms.tool_offset", "site", &names.tool_site, ""))?;
        // The site lives on the load body; the offset is given from the Y carriage.
        *s.pos_mut() = [t[0] - load_pos[0], t[1] - load_pos[1], t[2] - load_pos[2]];
    }
    spec.compile().map_err(LoadError::Compile)
}

/// The variant's first edits: the joints `plant.lock` names deleted (their bodies welded to
/// their parents), then each payload added as a body of its own on its carrier.
fn lock_and_load(
    spec: &mut MjSpec,
    v: &Variant,
    missing: &impl Fn(&str, &'static str, &str, &'static str) -> LoadError,
) -> Result<(), LoadError> {
    for (i, name) in v.plant.lock.iter().enumerate() {
        let j = spec
            .joint_mut(name)
            .ok_or_else(|| missing(&format!("plant.lock[{i}]"), "joint", name, " to lock"))?;
        // SAFETY: the joint is deleted once (a name is looked up afresh each time), and no
        // handle of the spec outlives the call.
        #[allow(unsafe_code)]
        unsafe { j.delete() }.map_err(LoadError::Edit)?;
    }
    for (i, p) in v.payloads.iter().enumerate() {
        let parent = spec
            .body_mut(&p.body)
            .ok_or_else(|| missing(&format!("payloads[{i}]"), "body", &p.body, " to carry the payload"))?;
        let b = parent.add_body();
        b.set_name(&format!("payload_{i}")).map_err(LoadError::Edit)?;
        *b.pos_mut() = p.offset;
        b.set_mass(p.mass);
        // A 5 cm solid of that mass: its rotational inertia matters to no slide joint (and
        // little to the yaw hinge, next to m·r² of the payload's offset from the pivot).
        let j = 0.4 * p.mass * 0.05 * 0.05;
        *b.inertia_mut() = [j, j, j];
        b.set_explicitinertial(true);
    }
    Ok(())
}
