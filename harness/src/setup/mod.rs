//! # From files to experiments
//!
//! A scenario file's schema ([`scenario`]), the scenario parsed and checked once into
//! everything a run needs ([`experiment::Experiment`]), and `init`'s scenario and spec for a
//! model of one's own ([`scaffold`]), and the columns of a CSV by name ([`table`]: a
//! recorded reference, a recording to fit).
pub mod experiment;
pub mod scaffold;
pub mod scenario;
pub mod table;
