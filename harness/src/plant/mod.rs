//! # The plant: MuJoCo's gantry and the closed loop around it
//!
//! The lowest floor of the harness, resting only on [`crate::error`]. It knows MuJoCo, the
//! MJCF's names, the hardware effects and the tick; it knows nothing of scenario files,
//! specs or reports. Bottom up:
//!
//! | module | job |
//! |--------|-----|
//! | [`mjcf`] | the names looked for in a model, the scenario's axis map ([`mjcf::PlantMap`]) |
//! | [`effects`] | the hardware effects' settings and forces (cogging, friction shapes, DAC, amplifier, …) |
//! | [`attribute`] | one numeric attribute of a named element, set by MjSpec (what `fit` identifies) |
//! | [`variant`] | model variants by MjSpec editing: payloads, squareness, yaw, tool offset, mount |
//! | [`model`] | compiling the MJCF, resolving the axes once, the ground truth of each axis |
//! | [`settings`] | one run's loop settings ([`LoopSpec`]), checked once |
//! | [`trace`] | what a run records and returns ([`Tick`], [`RunResult`]) |
//! | [`sink`] | where each tick goes as it happens ([`TickSink`]) |
//! | [`period`] | one control period of Y's plant and the divergence checks after it |
//! | [`closed_loop`] | the closed loop of one or both axes ([`AxisLoop`]) |
//! | [`stepped`] | the plant stepped from outside, the controller taken out (the gantry as an FMU) |
//! | [`replay`] | recorded commands replayed open loop from a given state, segment by segment (`fit`) |
pub mod attribute;
pub mod closed_loop;
pub mod effects;
pub mod mjcf;
pub mod model;
pub mod period;
pub mod replay;
pub mod settings;
pub mod sink;
pub mod stepped;
pub mod trace;
pub mod variant;

pub use closed_loop::{AxisLoop, NEVER_STOP};
pub use settings::{LoopSpec, MAX_STEPS, MAX_WINDOW, X_SEED_SALT, XLoopSpec};
pub use sink::{NoSink, Pose, Tee, TickSink};
pub use stepped::{AxisSignals, PlantOutputs, SteppedPlant};
pub use trace::{MassRange, RunResult, Saturation, TRACE_CAP, ThetaExtent, Tick, XResult, XTick};
