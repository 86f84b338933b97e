//! # Presenting results
//!
//! summary.json ([`summary`]) and everything else a result folder holds: Table I and the
//! estimates as text, the figures and report.html ([`report`]).
pub mod report;
pub mod summary;
