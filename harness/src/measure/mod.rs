//! # What a run is measured by, and against what truth
//!
//! Above the plant, below the files: the truth of each estimate by its name, the set Ω it
//! must stay in and Lemma 2's bound ([`truth`]); the tool-point, induced and contour errors
//! of a two-axis run and their first-order estimates ([`crossaxis`]); every figure of a run
//! under one name ([`metrics::Metric`]).
pub mod crossaxis;
pub mod metrics;
pub mod truth;
