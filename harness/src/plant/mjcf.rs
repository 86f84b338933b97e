//! The names the harness looks for in an MJCF, in one place: `models/gantry.xml`'s, the
//! defaults of a scenario's `[plant]` table.
//!
//! | name | element | what the harness does with it |
//! |------|---------|-------------------------------|
//! | `y`, `y_motor` | slide joint, motor | the Y axis: the paper's axis, behind the dead-zone |
//! | `x`, `x_motor` | slide joint, motor | the X axis (a two-axis run's second loop) |
//! | `x_carriage`, `y_carriage` | bodies | where payloads ride (`carriage = "x"` / `"y"`) |
//! | `load` | body | the Y carriage's test load: the resonance's mount, the tool offset's origin |
//! | `tool` | site | the tool point of a two-axis run |
//!
//! and the names of what a variant adds: `x_yaw` (the yaw hinge), `load_mount` (the
//! resonant mount), `payload_<i>` (payload bodies).
//!
//! A model of one's own names its own in a scenario's `[plant]` table ([`PlantMap`]):
//! the driven joints and motors, the tool site and the payload body. The carriages are the
//! bodies that hold the joints; nothing else is looked up by name.
use mujoco_rs::prelude::*;

/// The Y axis's slide joint in `models/gantry.xml`.
pub const Y_JOINT: &str = "y";
/// Its motor.
pub const Y_MOTOR: &str = "y_motor";
/// The X axis's slide joint.
pub const X_JOINT: &str = "x";
/// Its motor.
pub const X_MOTOR: &str = "x_motor";
/// The body X's joint moves.
pub const X_CARRIAGE: &str = "x_carriage";
/// The body Y's joint moves.
pub const Y_CARRIAGE: &str = "y_carriage";
/// The 5 kg load on the Y carriage.
pub const LOAD: &str = "load";
/// The tool point's site.
pub const TOOL_SITE: &str = "tool";
/// The yaw hinge a variant with `mechanisms.yaw` adds to the X carriage.
pub const YAW_JOINT: &str = "x_yaw";
/// The slide a variant with `effects.resonance` mounts the load on.
pub const LOAD_MOUNT_JOINT: &str = "load_mount";

/// Names of one driven axis in the MJCF: a slide joint and the motor that drives it
/// (`y = { joint = "...", actuator = "..." }` in a scenario's `[plant]`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisNames {
    /// The slide joint.
    pub joint: String,
    /// The motor that drives it.
    pub actuator: String,
}

impl AxisNames {
    /// `models/gantry.xml`'s X axis.
    pub fn x() -> Self {
        Self {
            joint: X_JOINT.into(),
            actuator: X_MOTOR.into(),
        }
    }
    /// `models/gantry.xml`'s Y axis.
    pub fn y() -> Self {
        Self {
            joint: Y_JOINT.into(),
            actuator: Y_MOTOR.into(),
        }
    }
}

/// Which elements of an MJCF the harness drives and measures: a scenario's `[plant]` table.
///
/// The defaults are the names of `models/gantry.xml` (see [`crate::plant::mjcf`]), so a scenario
/// without a `[plant]` table runs that model as before. The X axis is optional: when `x` is
/// not given, X is the joint `x` with the motor `x_motor` if the model has a joint of that
/// name (other than Y's), and otherwise the model has no X axis (a single-axis stage: every
/// single-axis feature runs; a two-axis run, `x_axis`, is refused naming the key).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantMap {
    /// The paper's axis, behind the dead-zone.
    pub y: AxisNames,
    /// The second axis (a two-axis run's X loop); none: see above.
    pub x: Option<AxisNames>,
    /// The tool point of a two-axis run, and the site a `mechanisms.tool_offset` moves.
    pub tool_site: String,
    /// The body carrying the test load: what `effects.resonance` mounts compliantly and
    /// where `mechanisms.tool_offset` is measured from. Payloads (`carriage = "y"` or
    /// `"x"`) ride on the body that holds that axis's joint.
    pub payload_body: String,
    /// Joints no axis drives that the scenario takes out of the model: each one's body is
    /// welded to its parent where qpos0 puts it (see [`crate::plant::model::OtherJoint`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lock: Vec<String>,
}

impl Default for PlantMap {
    fn default() -> Self {
        Self {
            y: AxisNames::y(),
            x: None,
            tool_site: TOOL_SITE.into(),
            payload_body: LOAD.into(),
            lock: vec![],
        }
    }
}

impl PlantMap {
    /// Whether this is the default map (a scenario without `[plant]`).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The X axis's names in `model`: the given ones, or the default `x`/`x_motor` where the
    /// model has a joint `x` that is not Y's (see the type's comment).
    pub fn x_in(&self, model: &MjModel) -> Option<AxisNames> {
        if let Some(x) = &self.x {
            return Some(x.clone());
        }
        let d = AxisNames::x();
        (d.joint != self.y.joint && model.name_to_id(MjtObjBase::mjOBJ_JOINT, &d.joint).is_some()).then_some(d)
    }
}
