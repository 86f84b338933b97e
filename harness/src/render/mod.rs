//! # Files a person reads
//!
//! Atomic writes and the output folder ([`output`]), PNG/SVG figures ([`plots`]) and
//! self-contained HTML pages ([`html`]). They know nothing of runs: the floors above give
//! them numbers, series and cells.
pub mod html;
pub mod output;
pub mod plots;
