//! # Studies of many runs
//!
//! Parameter sweeps, grid or seeded random, in shards and merged ([`sweep`]), and the
//! hardware-effects ablation of Table I ([`ablation`]).
pub mod ablation;
pub mod sweep;
