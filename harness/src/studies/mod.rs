//! # Studies of many runs
//!
//! Parameter sweeps, grid or seeded random, in shards and merged ([`sweep`]), and the
//! hardware-effects ablation of Table I ([`ablation`]), and the plant fitted to recorded
//! runs by replaying them ([`fit`]).
pub mod ablation;
pub mod fit;
pub mod sweep;
