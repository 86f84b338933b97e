//! # Judging runs
//!
//! A run's figures against a previous result folder's ([`baseline`]), specs and their bars
//! ([`check`]), what the paper publishes and its findings measured ([`paper`]), and what
//! changed between two folders or two logs ([`diff`]).
pub mod baseline;
pub mod check;
pub mod diff;
pub mod paper;
