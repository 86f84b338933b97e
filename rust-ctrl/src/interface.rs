//! The per-tick interface between the harness and a controller.
//!
//! Each control tick `k` (time `t = k·Ts`) the harness hands the controller the reference
//! `r(t) = (x_d, ẋ_d, ẍ_d)` and the *measured* state (quantized position, backward-difference
//! velocity), never the true state or the true parameters. The controller returns the
//! command `v` (the input of the dead-zone, volts) with a [`Breakdown`] of how it got there,
//! which logs and metrics read directly.

/// Desired trajectory at the control instant: position (m), velocity (m/s), acceleration (m/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reference {
    /// Position (m).
    pub x: f64,
    /// Velocity (m/s).
    pub v: f64,
    /// Acceleration (m/s²).
    pub a: f64,
}

/// What the sensors report: encoder position (m) and the velocity computed from it (m/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Encoder position (m).
    pub x: f64,
    /// Its velocity estimate (m/s).
    pub v: f64,
}

/// The controller's input at one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    /// Time of the control instant (s).
    pub t: f64,
    /// The desired trajectory.
    pub reference: Reference,
    /// The measurement.
    pub measured: Measurement,
}

/// Which regression the parameter estimator used at this tick (Lemma 2's monitor).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Update {
    /// No update: the monitor found the data unsure, or the law has no estimator.
    #[default]
    None = 0,
    /// The θ_r regression (27): the samples were in `v ≥ b_r` (`w_d ≥ H`).
    Right = 1,
    /// The θ_l regression (33): the samples were in `v ≤ b_l` (`w_d ≤ −H`).
    Left = 2,
    /// A sample pair straddling both sides (a fast reversal), each half in its own region.
    Both = 3,
    /// An estimator without dead-zone sides (C1, C2, C4) updated.
    Lumped = 4,
}

impl Update {
    /// Every update kind, by its code.
    pub const ALL: [Update; 5] = [Update::None, Update::Right, Update::Left, Update::Both, Update::Lumped];
}

impl TryFrom<u8> for Update {
    type Error = u8;

    /// The update of a code (`update as u8`), or the code back when it names none.
    fn try_from(code: u8) -> Result<Self, u8> {
        Update::ALL.get(code as usize).copied().ok_or(code)
    }
}

/// Maximum number of estimated parameters any controller reports.
pub const MAX_THETA: usize = 6;

/// What a controller did at one tick, term by term (zeros where a law has no such term).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Breakdown {
    /// Adjustable model compensation `w_da1` (14).
    pub w_da1: f64,
    /// Fast adaptive compensation `w_da2 = −d̂_c` (14).
    pub w_da2: f64,
    /// Robust feedback `w_ds = −k_s·s` (14).
    pub w_ds: f64,
    /// Desired dead-zone output `w_d` (the sum), in the E-folded units of (14).
    pub w_d: f64,
    /// Sliding variable `s = ẋ̃ + λ·x̃` (12) (for C5: `z₂`).
    pub s: f64,
    /// Parameter estimates; the first `n_theta` entries are meaningful.
    pub theta: [f64; MAX_THETA],
    /// How many of `theta` are meaningful.
    pub n_theta: u8,
    /// Fast-adaptation estimate `d̂_c` (18) (for C5: `D̂`).
    pub d_c: f64,
    /// Which regression updated at this tick.
    pub update: Update,
    /// Gershgorin bound of the covariance Γ (≥ its largest eigenvalue), 0 without one.
    pub cov_bound: f64,
}

impl Breakdown {
    /// The meaningful estimates: `theta[..n_theta]`.
    #[inline]
    pub fn theta(&self) -> &[f64] {
        &self.theta[..(self.n_theta as usize).min(MAX_THETA)]
    }
}

/// The controller's output at one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Output {
    /// Command `v` (V): the input of the (unknown) dead-zone.
    pub v: f64,
    /// How it was computed, for logs and metrics.
    pub breakdown: Breakdown,
}

/// A sampled-data motion controller for one axis.
pub trait Controller: Send {
    /// Short name, for example `"C3"`.
    fn name(&self) -> &str;
    /// Names of the estimates in [`Breakdown::theta`], in order.
    fn theta_names(&self) -> &'static [&'static str];
    /// One control tick. Allocates nothing.
    fn step(&mut self, input: &Input) -> Output;
    /// Back to the state at construction (estimates at their initial values).
    fn reset(&mut self);
    /// The parameter set Ω the estimates are kept in, as `(min, max)`, if the law has one.
    fn bounds(&self) -> Option<(&[f64], &[f64])> {
        None
    }
    /// The threshold H of Lemma 2 that gates its estimation on `|w_d| ≥ H`, for a law that
    /// estimates the dead-zone (C3): the harness checks it against the bound for the
    /// controller's Ω and the scenario's dead-zone.
    fn lemma2_h(&self) -> Option<f64> {
        None
    }
    /// Why the last `step` could not give a command, for a controller that can fail (an FMU
    /// whose `doStep` returned an error): the loop, seeing a non-finite command, adds it to
    /// the error that stops the run.
    fn error(&self) -> Option<String> {
        None
    }
    /// Whether each tick's `Breakdown::update` says if its estimator updated (a law with
    /// Lemma 2's monitor: C3, and C1/C2/C4's least squares): the harness then reports how
    /// often it did (`update_fraction`) and warns when it hardly learned. A law that adapts
    /// every tick (C5's gradient law) or has no estimator says no.
    fn monitors_updates(&self) -> bool {
        false
    }
}

/// A tick's input at t = 0 with the measured state `(x, v)`, for the crate's unit tests.
#[cfg(test)]
pub(crate) fn input_at(x: f64, v: f64, reference: Reference) -> Input {
    Input {
        t: 0.0,
        reference,
        measured: Measurement { x, v },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller that says nothing of itself reports no Ω, no H and no error.
    #[test]
    fn the_trait_reports_nothing_by_default() {
        struct Plain;
        impl Controller for Plain {
            fn name(&self) -> &str {
                "plain"
            }
            fn theta_names(&self) -> &'static [&'static str] {
                &[]
            }
            fn step(&mut self, _: &Input) -> Output {
                Output::default()
            }
            fn reset(&mut self) {}
        }
        assert_eq!(Plain.bounds(), None);
        assert_eq!(Plain.lemma2_h(), None);
        assert_eq!(Plain.error(), None);
        assert!(!Plain.monitors_updates());
    }

    #[test]
    fn update_codes_round_trip() {
        for u in Update::ALL {
            assert_eq!(Update::try_from(u as u8), Ok(u));
        }
        assert_eq!(Update::try_from(5), Err(5));
    }

    #[test]
    fn the_breakdown_shows_only_its_estimates() {
        let b = Breakdown {
            theta: [1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
            n_theta: 3,
            ..Breakdown::default()
        };
        assert_eq!(b.theta(), &[1.0, 2.0, 3.0]);
        assert!(Breakdown::default().theta().is_empty());
    }
}
