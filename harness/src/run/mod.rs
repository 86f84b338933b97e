//! # Running experiments
//!
//! Every (experiment, controller) pair as one closed-loop run, in parallel ([`runner`]),
//! each writing its MCAP log as it goes ([`mcaplog`], which also reads logs back); the runs
//! of foreign controllers in worker processes, with limits ([`isolate`]).
pub mod isolate;
pub mod mcaplog;
pub mod runner;
