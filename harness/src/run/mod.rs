//! # Running experiments
//!
//! Every (experiment, controller) pair as one closed-loop run, in parallel ([`runner`]),
//! each writing its MCAP log as it goes ([`mcaplog`], which also reads logs back).
pub mod mcaplog;
pub mod runner;
