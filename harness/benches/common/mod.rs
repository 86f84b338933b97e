//! What the benchmarks share (included by each with `mod common;`).
#![allow(dead_code)]
use std::path::PathBuf;
use std::sync::Arc;

use harness::plant::LoopSpec;
use harness::plant::model::{Gantry, Substeps};
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment, Overrides};

/// A path in the repository (`models/gantry.xml`, `scenarios/exp1.toml`).
pub fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

/// The built-in controllers and the repository's model as the default.
pub fn context() -> Context {
    Context::new(Registry::builtin(), repo("models/gantry.xml"))
}

/// A scenario of the repository, loaded.
pub fn experiment(rel: &str) -> Arc<Experiment> {
    Arc::new(Experiment::load(&repo(rel), &context(), &Overrides::default()).unwrap())
}

/// The middle value (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The default model at one substep and Exp. I's loop settings: the closed-loop benchmarks' plant.
pub fn paper_plant() -> (Gantry, LoopSpec) {
    (
        Gantry::load(&repo("models/gantry.xml"), 2e-4, Substeps::Count(1)).unwrap(),
        LoopSpec::paper(),
    )
}
