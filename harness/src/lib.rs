//! # harness: the MuJoCo side of the gantry suite, as a library
//!
//! The harness runs controllers against MuJoCo's model of the paper's gantry and measures
//! them: the paper's Table I, the estimates against the model's truth, the cross-axis
//! errors at the tool point, specs with pass/fail bars, sweeps, the hardware-effects
//! ablation, MCAP logs. The command line (`gantry-suite`) is one client of it; a program of
//! your own is another.
//!
//! ## Validate your own controller
//!
//! A controller is anything that implements [`rust_ctrl::Controller`]. Register it in a
//! [`rust_ctrl::Registry`] under a kind name, and every scenario, spec and sweep can name
//! that kind in `[[controllers]] kind = "…"` like a built-in one:
//!
//! ```no_run
//! use std::path::Path;
//! use harness::check::{self, Spec};
//! use harness::experiment::Context;
//! use harness::runner::RunOptions;
//! use rust_ctrl::{Pd, PdParams, Registry};
//!
//! let mut registry = Registry::builtin(); // c1 … c5 and pd
//! registry
//!     .register("my-pd", "MyPD", |a| Ok(Pd::new(a.name, a.overlay(PdParams { k_p: 2e4, ..PdParams::default() })?)?))
//!     .unwrap();
//! let ctx = Context::new(registry, "models/gantry.xml");
//! let spec = Spec::load(Path::new("my_spec.toml"), &ctx)?; // its scenarios say kind = "my-pd"
//! let checked = check::evaluate(&spec, &RunOptions::default())?;
//! print!("{}", check::summary_text(&spec, &checked.bars));
//! # Ok::<(), harness::HarnessError>(())
//! ```
//!
//! The workspace's `examples/own-controller/` does this for a PID with feed-forward and
//! friction compensation, through the suite's whole command line (`gantry_suite::main_with`).
//!
//! ## One control tick (Ts = 0.2 ms), as in the paper's experiments
//!
//! ```text
//! r(t) = (x_d, ẋ_d, ẍ_d)            MuJoCo qpos ──► sensor: round to 0.5 µm, ẋ = Δq/Ts
//!      └──────► controller.step(r, measurement) ──► v
//!               dead-zone D(v) (2), simulated, unknown to the controller ──► w = ctrl (V)
//!               mj_step × substeps (physics dt = Ts/substeps), warnings checked
//!               record {t, r, true state, measured, v, w, breakdown} ──► trace, MCAP
//! ```
//!
//! ## From a scenario file to `mj_step`, downward only
//!
//! ```text
//! scenario.toml ─ scenario::from_toml ─► ScenarioFile
//!               ─ experiment::Experiment::from_file ─► Experiment   (checked once: keys, loop
//!                    model::compile (variant::edit) ─► Gantry          settings, model, travel,
//!                    registry.plan ─► ControllerPlan per controller    plans, truth)
//! runner::run(&[Experiment], &RunOptions) ─► per (experiment, controller), in parallel:
//!                    plan.build() ─► sim::AxisLoop::run_axes ─► rust_ctrl::tick::TickCore, mj_step
//!                    (mcaplog::McapSink as the tick sink) ─► RunOutcome
//! metrics::Metric ─► check (bars), sweep (columns), summary, report, paper (findings)
//! ```
//!
//! | module         | what it holds                                                        |
//! |----------------|----------------------------------------------------------------------|
//! | [`scenario`]   | scenario files as written (the schema)                               |
//! | [`experiment`] | a scenario parsed once into everything a run needs; the truth by name |
//! | [`model`]      | compiling the MJCF, resolving names once, the ground truth θ         |
//! | [`variant`]    | model variants by MjSpec editing: payloads, squareness, yaw, tool     |
//! | [`fmu`]        | FMI 2.0 and 3.0 co-simulation FMUs as controllers (`kind = "fmu"`)  |
//! | [`mjcf`]       | the names the harness looks for in a model                           |
//! | [`effects`]    | hardware effects: cogging, ripple, delay, noise, f_u(t), resonance, friction (atan, LuGre), DAC, amplifier, force constant, encoder interpolation |
//! | [`sim`]        | the closed loop of one or both axes, its trace, divergence checks     |
//! | [`crossaxis`]  | tool-point and contour errors, the mechanisms' analytic estimates     |
//! | [`runner`]     | runs every (experiment, controller) pair in parallel                 |
//! | [`metrics`]    | every figure of a run under one name ([`metrics::Metric`])            |
//! | [`paper`]      | what the paper publishes: Table I, Fig. 5, its findings measured      |
//! | [`check`]      | validation specs: bars, pass/fail, JUnit XML                          |
//! | [`diff`]       | what changed between two result folders or two logs               |
//! | [`baseline`]   | a run's figures against a previous result folder's (`check --baseline`, `diff`) |
//! | [`sweep`]      | parameter sweeps: grid or seeded random, shards and merge             |
//! | [`ablation`]   | Table I under each hardware effect and the hardware-like profile     |
//! | [`summary`]    | summary.json                                                         |
//! | [`report`]     | Table I and the estimates as text, the figures, report.html           |
//! | [`plots`]      | PNG/SVG figures                                                      |
//! | [`mcaplog`]    | MCAP logs: writing during a run, reading back for `review`          |
//! | [`output`]     | atomic file writes, the output folder                                 |
//! | [`error`]      | typed errors that name file, key and value                            |
//!
//! The library prints nothing and keeps no process-wide state: a run's logging, thread
//! pool, stop flag and progress callback come in [`runner::RunOptions`]; warnings come back
//! as values ([`experiment::Experiment::warnings`]).

pub mod ablation;
pub mod baseline;
pub mod check;
pub mod crossaxis;
pub mod diff;
pub mod effects;
pub mod error;
pub mod experiment;
pub mod fmu;
pub mod html;
pub mod mcaplog;
pub mod metrics;
pub mod mjcf;
pub mod model;
pub mod output;
pub mod paper;
pub mod plant;
pub mod plots;
pub mod report;
pub mod runner;
pub mod scaffold;
pub mod scenario;
pub mod sim;
pub mod summary;
pub mod sweep;
pub mod variant;

pub use error::HarnessError;
pub use experiment::{Context, Experiment, Overrides};
/// The MuJoCo bindings the harness is built on (for tests and tools that inspect a model).
pub use mujoco_rs;
/// The controllers' crate, for a user's own controller.
pub use rust_ctrl;

/// The suite's version.
pub const SUITE_VERSION: &str = env!("CARGO_PKG_VERSION");
/// The MuJoCo release the suite links (through mujoco-rs).
pub const MUJOCO_VERSION: &str = "3.17.0";
/// The mujoco-rs release the suite is built on.
pub const MUJOCO_RS_VERSION: &str = "7.0.0";
