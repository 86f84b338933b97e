//! # Presenting results
//!
//! summary.json ([`summary`]) and everything else a result folder holds: Table I and the
//! estimates as text, the figures and report.html ([`report`]), and a check end to end for
//! every front end ([`check`]).
pub mod check;
pub mod report;
pub mod summary;
