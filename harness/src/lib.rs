//! # harness: the MuJoCo side of the gantry suite
//!
//! One control tick (Ts = 0.2 ms), as in the paper's experiments:
//!
//! ```text
//! r(t) = (x_d, ẋ_d, ẍ_d)            MuJoCo qpos ──► encoder: round to 0.5 µm, ẋ = Δq/Ts
//!      └──────► controller.step(r, measurement) ──► v
//!               dead-zone D(v) (2), simulated, unknown to the controller ──► w = ctrl (V)
//!               mj_step × substeps (physics dt = Ts/substeps), warnings checked
//!               record {t, r, true state, measured, v, w, breakdown}
//! ```
//!
//! | module       | what it holds                                                        |
//! |--------------|----------------------------------------------------------------------|
//! | [`model`]    | loading the MJCF, resolving names once, the ground truth θ            |
//! | [`sensor`]   | the encoder with optional seeded noise                                |
//! | [`sim`]      | the closed loop (Y, or both axes), its trace, divergence checks       |
//! | [`effects`]  | hardware effects: cogging, ripple, delay, noise, f_u(t), resonance  |
//! | [`ablation`] | Table I under each effect and the hardware-like profile            |
//! | [`variant`]  | model variants by MjSpec editing: payloads, squareness, yaw, tool     |
//! | [`crossaxis`]| tool-point and contour errors, the mechanisms' analytic estimates     |
//! | [`sweep`]    | parameter sweeps: grid or seeded random, shards and merge             |
//! | [`scenario`] | TOML scenario files: model, dead-zone, trajectory, controllers      |
//! | [`runner`]   | runs every (scenario, controller) pair in parallel; summaries        |
//! | [`plots`]    | PNG/SVG figures (the paper's Figs. 4-9 and per-scenario ones)         |
//! | [`report`]   | Table I, the estimates, summary.json and the HTML report              |
//! | [`mcaplog`]  | MCAP logs: writing during a run, reading back for `review`          |
//! | [`mcapw`]    | the minimal MCAP writer behind it (compression on a background thread) |
//! | [`proto`]    | protobuf schemas and encoders of the log's messages                 |
//! | [`metrics`]  | the paper's ‖e‖₂ and ‖e‖∞ over the last period                        |
//! | [`check`]    | validation specs: bars, pass/fail, JUnit XML                          |
//! | [`cli`]      | the command line (`compare`, …)                                       |
//! | [`error`]    | typed errors that name file, key and value                            |

pub mod ablation;
pub mod check;
pub mod cli;
pub mod crossaxis;
pub mod effects;
pub mod error;
pub mod mcaplog;
pub mod mcapw;
pub mod metrics;
pub mod model;
pub mod plots;
pub mod proto;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod sensor;
pub mod sim;
pub mod sweep;
pub mod variant;

pub use error::HarnessError;
/// The MuJoCo bindings the harness is built on (for tests and tools that inspect a model).
pub use mujoco_rs;

/// Path of the repository's default model, `models/gantry.xml`.
pub fn default_model_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("models")
        .join("gantry.xml")
}
