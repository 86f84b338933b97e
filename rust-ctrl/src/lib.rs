//! # rust-ctrl: the controllers of the gantry suite, in pure Rust
//!
//! The paper (Hu, Yao, Wang, "Adaptive Robust Precision Motion Control of Systems With
//! Unknown Input Dead-Zones") controls the Y axis of a linear-motor gantry, modelled as
//!
//! ```text
//! ẍ = E·w − B·ẋ − A·S_f(ẋ) + f_u,    w = D(v)                                  (1)
//! ```
//!
//! where `v` is the controller's output (V), `D` an unknown dead-zone (2), `w` the motor
//! voltage, `S_f(ẋ) = (2/π)·atan(900·ẋ)` the assumed Coulomb shape. With `E` folded into
//! the dead-zone slopes the unknowns are `θ = [B, A, m_r, m_r·b_r, m_l, m_l·b_l]` (6).
//!
//! | module        | what it holds                                                          |
//! |---------------|------------------------------------------------------------------------|
//! | [`interface`] | the per-tick I/O every controller shares, and the [`Controller`] trait |
//! | [`deadzone`]  | the dead-zone `D` (2) and its inverse `D_I` (4)-(6)                     |
//! | [`projection`]| box sets Ω and the projection that keeps estimates inside them (10)    |
//! | [`estimator`] | filtered least squares with forgetting, covariance limit, monitor (30)-(31) |
//! | [`diarc`]     | C3: desired-compensation DIARC with adaptive dead-zone inverse (14)-(18) |
//! | [`lumped`]    | C1, C2, C4: the same DIARC adapting `[B, A, E, f_N]` with no / fixed inverse |
//! | [`robust`]    | C5: the robust adaptive law (40) of the paper's reference \[18\]         |
//! | [`pd`]        | a PD with feedforward, for holding an axis and for plumbing tests       |
//! | [`reference`](mod@reference) | trajectory (35) and other references with analytic derivatives        |
//! | [`sensor`]    | the encoder (0.5 µm, backward difference) and the simulated sensor's noise and filters |
//! | [`tick`]      | one control tick: sensor → controller → dead-zone → delay, for every loop |
//! | [`registry`]  | controller kinds by name → constructors, with the parameter overlay; open |
//! | [`norms`]     | the paper's ‖e‖₂ and ‖e‖∞                                              |
//! | [`ode`]       | a plain discrete plant of (1) (no MuJoCo), for the crate's tests and examples |
//!
//! Dimensions: the dead-zone DIARC estimates `N = 6` parameters (`SVector<f64, 6>`,
//! covariance `SMatrix<f64, 6, 6>`); C1/C2/C4 estimate `N = 4` (`[B, A, E, f_N]`); C5
//! adapts `θ_p = [B, A]` (2), `ê` and `D̂`. Units: metres, seconds, volts.
//!
//! Every controller is built by `new(name, params) -> Result<_, ParamError>`, which validates
//! once (errors name the field under `name`: `C3.k_s`); `step()` then allocates nothing and
//! never panics on finite input.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod deadzone;
pub mod diarc;
pub mod error;
pub mod estimator;
pub mod interface;
mod law;
pub mod lumped;
pub mod norms;
pub mod ode;
pub mod pd;
pub mod projection;
pub mod reference;
pub mod registry;
pub mod robust;
pub mod sensor;
pub mod tick;

pub use deadzone::DeadZone;
#[cfg(any(test, feature = "faults"))]
pub use diarc::Faults;
pub use diarc::{Diarc, DiarcParams};
pub use error::ParamError;
pub use interface::{Breakdown, Controller, Input, Measurement, Output, Reference, Update};
pub use lumped::{InverseMode, LumpedDiarc, LumpedParams};
pub use norms::Norms;
pub use pd::{Pd, PdParams};
pub use registry::{BuildArgs, BuildError, KindFacts, Plan, Registry};
pub use robust::{RobustAdaptive, RobustParams};

/// The controller's Coulomb friction shape `S_f(ẋ) = (2/π)·atan(900·ẋ)`.
///
/// The paper says only that `S_f` is "known" and continuous; this is the shape of the
/// authors' gantry papers, recorded here as an assumption. MuJoCo's `frictionloss` is a
/// different (constraint-based) Coulomb law; the difference is part of `f_u`.
#[inline]
pub fn s_f(xdot: f64) -> f64 {
    std::f64::consts::FRAC_2_PI * (900.0 * xdot).atan()
}

/// Sample period of the paper's dSPACE loop, Ts = 0.2 ms.
pub const TS_PAPER: f64 = 2e-4;
