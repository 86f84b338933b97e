//! The suite's end-to-end tests, one binary (as ripgrep and uv do: one link, and every test
//! in one pool of threads): a module per area, and what they share in [`support`] (the
//! command line as a user runs it, [`support::Suite`], and the repository's files).
//!
//! Run one area with `cargo test --test it AREA::` (`cargo test --test it fit::`).

// The per-thread counting allocator of the allocation tests (rust-ctrl's tests use the same
// file): this binary's global allocator, counting only on the thread that asks.
#[allow(unsafe_code)]
#[path = "../../rust-ctrl/tests/support/counting_alloc.rs"]
mod counting_alloc;
mod support;

mod any_stage;
mod architecture;
mod bad_input;
mod broken_controllers;
mod cli_outputs;
mod contained;
mod cross_axis;
mod differential_logs;
mod docs;
mod docs_figures;
mod escape;
mod fit;
mod fmu;
mod fmu_export;
mod fmu_export_cycles;
mod foundation;
mod hardware_effects;
mod load_variants;
mod loop_alloc;
mod mcap_logs;
mod no_rebuild;
mod outputs_unchanged;
mod own_stage;
mod paper_findings;
mod plant_stepped;
mod python_bindings;
mod python_kind;
mod regression_gate;
mod subtle_defects;
mod sweeps;
