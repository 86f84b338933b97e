//! The names the harness looks for in an MJCF, in one place. `models/gantry.xml` uses them;
//! a model of one's own must too (a joint, an actuator, a body or site by these names).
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
pub const Y_JOINT: &str = "y";
pub const Y_MOTOR: &str = "y_motor";
pub const X_JOINT: &str = "x";
pub const X_MOTOR: &str = "x_motor";
pub const X_CARRIAGE: &str = "x_carriage";
pub const Y_CARRIAGE: &str = "y_carriage";
pub const LOAD: &str = "load";
pub const TOOL_SITE: &str = "tool";
/// The yaw hinge a variant with `mechanisms.yaw` adds to the X carriage.
pub const YAW_JOINT: &str = "x_yaw";
/// The slide a variant with `effects.resonance` mounts the load on.
pub const LOAD_MOUNT_JOINT: &str = "load_mount";
