//! The paper's performance indexes (Table I): over the last trajectory period,
//! ‖e‖₂ = RMS of the tracking error, ‖e‖∞ = its largest magnitude.
//!
//! One implementation for the MuJoCo harness, the Python module and this crate's plain
//! plant, summed in order, so that the three agree bit for bit on the same errors.
use serde::{Deserialize, Serialize};

/// RMS and largest magnitude (same unit as the input).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Norms {
    /// The root mean square (‖·‖₂ of the paper's Table I).
    pub rms: f64,
    /// The largest magnitude (‖·‖∞).
    pub max: f64,
}

impl Norms {
    /// The norms of a sequence of errors (zeros for an empty one).
    pub fn of(errors: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut sum2, mut max) = (0usize, 0.0f64, 0.0f64);
        for e in errors {
            n += 1;
            sum2 += e * e;
            max = max.max(e.abs());
        }
        Self {
            rms: if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 },
            max,
        }
    }

    /// Both figures multiplied by `k` (for example 1e6 for µm).
    pub fn scaled(self, k: f64) -> Self {
        Self {
            rms: self.rms * k,
            max: self.max * k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_and_max_of_a_known_signal() {
        let n = Norms::of([3.0, -4.0]);
        assert!((n.rms - (12.5f64).sqrt()).abs() < 1e-12);
        assert_eq!(n.max, 4.0);
        assert_eq!(Norms::of([]), Norms::default());
        assert_eq!(n.scaled(2.0).max, 8.0);
        assert!((n.scaled(1e6).rms - 1e6 * (12.5f64).sqrt()).abs() < 1e-6);
    }
}
