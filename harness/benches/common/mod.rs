//! What the benchmarks share (included by each with `mod common;`).
#![allow(dead_code)]
use harness::model::{Gantry, Substeps};
use harness::sim::LoopSpec;

/// The middle value (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The default model at one substep and Exp. I's loop settings: the closed-loop benchmarks' plant.
pub fn paper_plant() -> (Gantry, LoopSpec) {
    (
        Gantry::load(&harness::default_model_path(), 2e-4, Substeps::Count(1)).unwrap(),
        LoopSpec::paper(),
    )
}
