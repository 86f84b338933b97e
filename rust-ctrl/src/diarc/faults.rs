//! Deliberate defects of C3, to show that the suite's specs catch broken controllers.
//!
//! With the `faults` feature (the suite's tests turn it on) and in rust-ctrl's own tests,
//! [`Faults`] is the set of defects a test switches on with `Diarc::with_faults`. Without it,
//! as in every release build, `Faults` is a zero-sized type whose every query is a constant
//! `false` and whose every hook does nothing: `step()` compiles to the paper's law alone, no
//! field read and no branch for a defect (`cargo bench -p rust-ctrl`, `c3_step`).
use nalgebra::SVector;

use crate::estimator::Sample;
use crate::law::Terms;

#[cfg(any(test, feature = "faults"))]
pub use on::Faults;

#[cfg(not(any(test, feature = "faults")))]
pub(crate) use off::Faults;

#[cfg(any(test, feature = "faults"))]
mod on {
    use super::*;
    use crate::s_f;

    /// Deliberate defects of C3, to show that the suite's specs catch broken controllers.
    /// Set only through `Diarc::with_faults` (feature `faults`, tests only).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub struct Faults {
        /// (4) with `−(m b)^` in place of `+(m b)^`: a sign error in the dead-zone inverse.
        pub inverse_sign: bool,
        /// θ̂ not projected onto Ω.
        pub no_projection: bool,
        /// κ₊ and κ₋ exchanged in (4)-(6).
        pub kappa_swapped: bool,
        /// No adaptation at all: θ̂ and d̂_c stay at their initial values.
        pub frozen: bool,
        /// The condition monitor ignored: every sample updates the estimator.
        pub monitor_ignored: bool,
        /// The estimator's velocity regressor `−ẋ` entered as `+ẋ`.
        pub regressor_sign: bool,
        /// `bounds()` reports no Ω (with `no_projection`: a controller that hides that its
        /// estimates leave Ω; the check takes Ω from the scenario).
        pub reports_no_bounds: bool,
        /// `S_f = sign(ẋ)` in place of `(2/π)·atan(900·ẋ)`, in the regressor and the
        /// compensation `Â·S_f(ẋ_d)` of (12).
        pub sign_friction: bool,
        /// k_s halved: a weaker robust feedback `w_ds = −(k_s/2)·s`.
        pub weak_feedback: bool,
        /// Covariance limiting off (ρ_M = ∞): forgetting never stops.
        pub no_covariance_limit: bool,
        /// The condition monitor checks only the newer of the two inputs a sample spans.
        pub monitor_newer_only: bool,
        // Defects of the kind a single-token mutant is not, each moving C3's figures by less
        // than the specs' margins; `rust-ctrl/tests/differential.rs` catches them.
        /// The regression's velocity columns taken at t_k (the backward difference) where the
        /// sample is at t_{k−1} (the central difference).
        pub velocity_at_t_k: bool,
        /// Only the friction column S_f(ẋ) taken at t_k: one column at the wrong sample time.
        pub friction_column_at_t_k: bool,
        /// The filter (26)-(29) advanced twice per sample.
        pub filter_twice: bool,
        /// The newer input counted for both halves of a sample (the older one dropped).
        pub newer_input_twice: bool,
        /// (18) integrated before the law uses d̂_c (the order within a tick): w_da2 takes
        /// this tick's `γ·s` at once instead of from the next tick on.
        pub adapt_before_law: bool,
    }

    /// sign(x) with sign(0) = 0: the `sign_friction` fault's S_f.
    fn sign(x: f64) -> f64 {
        if x == 0.0 { 0.0 } else { x.signum() }
    }

    impl Faults {
        /// The monitor checks only the newer input.
        #[inline]
        pub(crate) fn monitor_newer_only(self) -> bool {
            self.monitor_newer_only
        }

        /// The monitor is ignored.
        #[inline]
        pub(crate) fn monitor_ignored(self) -> bool {
            self.monitor_ignored
        }

        /// No adaptation.
        #[inline]
        pub(crate) fn frozen(self) -> bool {
            self.frozen
        }

        /// `bounds()` reports no Ω.
        #[inline]
        pub(crate) fn reports_no_bounds(self) -> bool {
            self.reports_no_bounds
        }

        /// The sample's defects: its velocity at t_k, or the newer input twice.
        #[inline]
        pub(crate) fn sample(self, sample: &mut Sample, ts: f64) {
            if self.velocity_at_t_k {
                sample.xdot += 0.5 * ts * sample.xddot;
            }
            if self.newer_input_twice {
                sample.u[1] = sample.u[0];
            }
        }

        /// The regressor's defects: the sign of −ẋ, sign(ẋ) in place of S_f(ẋ), or S_f at t_k.
        #[inline]
        pub(crate) fn regression(self, phi: &mut SVector<f64, 6>, sample: &Sample, ts: f64) {
            if self.regressor_sign {
                phi[0] = -phi[0];
            }
            if self.sign_friction {
                phi[1] = -sign(sample.xdot);
            }
            if self.friction_column_at_t_k {
                // The backward difference (q_k − q_{k−1})/Ts = central + Ts·ẍ/2.
                phi[1] = -s_f(sample.xdot + 0.5 * ts * sample.xddot);
            }
        }

        /// `sign_friction` in (12): Â·sign(ẋ_d) in place of Â·S_f(ẋ_d).
        #[inline]
        pub(crate) fn compensation(self, terms: &mut Terms, a_hat: f64, v_d: f64) {
            if self.sign_friction {
                let delta = a_hat * (sign(v_d) - s_f(v_d));
                terms.w_da1 += delta;
                terms.w_d += delta;
            }
        }

        /// The inverse (4) with its sign or κ± wrong; `None` without those defects.
        #[inline]
        pub(crate) fn inverse(self, th: &SVector<f64, 6>, w_d: f64, v_prev: f64) -> Option<f64> {
            if !(self.inverse_sign || self.kappa_swapped) {
                return None;
            }
            let sign = if self.inverse_sign { -1.0 } else { 1.0 };
            let plus = crate::deadzone::kappa_plus(w_d, v_prev, th[3] / th[2], th[5] / th[4]) != self.kappa_swapped;
            Some(if plus {
                (w_d + sign * th[3]) / th[2]
            } else {
                (w_d + sign * th[5]) / th[4]
            })
        }
    }
}

/// The release build's `Faults`: none, every query a constant.
#[cfg(not(any(test, feature = "faults")))]
mod off {
    use super::*;

    /// No defects (the `faults` feature is off).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub(crate) struct Faults;

    impl Faults {
        #[inline(always)]
        pub(crate) fn monitor_newer_only(self) -> bool {
            false
        }

        #[inline(always)]
        pub(crate) fn monitor_ignored(self) -> bool {
            false
        }

        #[inline(always)]
        pub(crate) fn frozen(self) -> bool {
            false
        }

        #[inline(always)]
        pub(crate) fn reports_no_bounds(self) -> bool {
            false
        }

        #[inline(always)]
        pub(crate) fn sample(self, _: &mut Sample, _: f64) {}

        #[inline(always)]
        pub(crate) fn regression(self, _: &mut SVector<f64, 6>, _: &Sample, _: f64) {}

        #[inline(always)]
        pub(crate) fn compensation(self, _: &mut Terms, _: f64, _: f64) {}

        #[inline(always)]
        pub(crate) fn inverse(self, _: &SVector<f64, 6>, _: f64, _: f64) -> Option<f64> {
            None
        }
    }
}
