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
//! use harness::judge::check::{self, Spec};
//! use harness::run::runner::RunOptions;
//! use harness::setup::experiment::Context;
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
//! scenario.toml ─ setup::scenario::from_toml ─► ScenarioFile
//!               ─ setup::experiment::Experiment::from_file ─► Experiment   (checked once: keys,
//!                    plant::model::compile (plant::variant::edit) ─► Gantry   loop settings, model,
//!                    registry.plan ─► ControllerPlan per controller           travel, plans, truth)
//! run::runner::run(&[Experiment], &RunOptions) ─► per (experiment, controller), in parallel:
//!                    plan.build() ─► plant::AxisLoop::run_axes ─► rust_ctrl::tick::TickCore, mj_step
//!                    (run::mcaplog::McapSink as the tick sink) ─► RunOutcome
//! measure::metrics::Metric ─► judge (bars, baselines, findings), studies (columns), present
//! ```
//!
//! ## The floors
//!
//! The crate's folders are its layers, bottom first; a module uses only modules of its own
//! folder or of lower ones (`tests/it/architecture.rs` checks it):
//!
//! | floor | folder | job |
//! |-------|--------|-----|
//! | 0 | [`error`] | typed errors that name file, key and value, the step and time of a run |
//! | 1 | [`plant`] | MuJoCo's gantry: the MJCF's names, effects, variants, the model and its truth, the closed loop, the stepped plant |
//! | 2 | [`measure`] | the truth by an estimate's name, Ω and Lemma 2; cross-axis errors; every figure of a run ([`measure::metrics::Metric`]) |
//! | 3 | [`setup`] | scenario files, experiments parsed once, `init`'s scaffold |
//! | 4 | [`run`] | runs in parallel, MCAP logs written and read |
//! | 5 | [`render`] | atomic files, figures, HTML pages |
//! | 6 | [`judge`] | baselines, specs and bars, the paper's numbers and findings, diffs |
//! | 7 | [`present`] | summary.json, Table I as text, report.html |
//! | 8 | [`studies`] | sweeps and the ablation |
//!
//! The library prints nothing and keeps no process-wide state: a run's logging, thread
//! pool, stop flag and progress callback come in [`run::runner::RunOptions`]; warnings come back
//! as values ([`setup::experiment::Experiment::warnings`]).

#![warn(missing_docs)]

pub mod error;
pub mod judge;
pub mod measure;
pub mod plant;
pub mod present;
pub mod render;
pub mod run;
pub mod setup;
pub mod studies;

pub use error::{Failure, HarnessError, RunStatus};
/// The MuJoCo bindings the harness is built on (for tests and tools that inspect a model).
pub use mujoco_rs;
/// The controllers' crate, for a user's own controller.
pub use rust_ctrl;
pub use setup::experiment::{Context, Experiment, Overrides};

/// The suite's version.
pub const SUITE_VERSION: &str = env!("CARGO_PKG_VERSION");
/// The MuJoCo release the suite links (through mujoco-rs).
pub const MUJOCO_VERSION: &str = "3.17.0";
/// The mujoco-rs release the suite is built on.
pub const MUJOCO_RS_VERSION: &str = "7.0.0";
