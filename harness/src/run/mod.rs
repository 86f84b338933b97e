//! # Running experiments
//!
//! Every (experiment, controller) pair as one closed-loop run, in parallel ([`runner`]),
//! each writing its MCAP log as it goes ([`mcaplog`], which also reads logs back). A run
//! gives a [`outcome::RunOutcome`], or a [`outcome::FailedRun`] with its status; one run in
//! this process is [`single::run_here`]; the runs of foreign controllers go to worker
//! processes with limits ([`isolate`]). Modules in order of use: `outcome` ← `single` ←
//! `isolate` ← `runner`.
pub mod isolate;
pub mod mcaplog;
pub mod outcome;
pub mod runner;
pub mod single;
