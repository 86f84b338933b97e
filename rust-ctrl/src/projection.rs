//! Box parameter sets Ω and the projection (10) onto them.
//!
//! Assumption 2 gives Ω as a box `θ_min ≤ θ ≤ θ_max`. In discrete time the projection-type
//! law (10) is implemented as "integrate, then clamp each component onto its interval",
//! the Euclidean-nearest point of the box. It keeps property P1 (θ̂ ∈ Ω always) exactly;
//! P2 (11) is a continuous-time property of the Γ-weighted projection used in the proof.
//! For a box and a well-conditioned Γ the two agree whenever no bound is active, and the
//! clamp is what a real-time implementation does.
use crate::error::{ParamError, check};
use nalgebra::SVector;

/// A box `[min, max]` in `R^N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxSet<const N: usize> {
    /// The lower corner.
    pub min: SVector<f64, N>,
    /// The upper corner.
    pub max: SVector<f64, N>,
}

impl<const N: usize> BoxSet<N> {
    /// Validates finiteness and `min ≤ max`; `names` label the components in errors.
    pub fn new(min: [f64; N], max: [f64; N], names: &[&str; N], prefix: &str) -> Result<Self, ParamError> {
        for i in 0..N {
            check::finite(&format!("{prefix}.theta_min[{}]", names[i]), min[i])?;
            check::finite(&format!("{prefix}.theta_max[{}]", names[i]), max[i])?;
            if min[i] > max[i] {
                return Err(ParamError::BoundsOrder {
                    field: format!("{prefix}.{}", names[i]),
                    min: min[i],
                    max: max[i],
                });
            }
        }
        Ok(Self {
            min: SVector::from(min),
            max: SVector::from(max),
        })
    }

    /// Componentwise clamp onto the box.
    #[inline]
    pub fn project(&self, theta: &mut SVector<f64, N>) {
        for i in 0..N {
            theta[i] = theta[i].clamp(self.min[i], self.max[i]);
        }
    }

    /// Whether `theta` lies in the box (its faces included).
    #[inline]
    pub fn contains(&self, theta: &SVector<f64, N>) -> bool {
        (0..N).all(|i| theta[i] >= self.min[i] && theta[i] <= self.max[i])
    }

    /// Error if `theta` is outside the box, naming the first offending component.
    pub fn check_inside(&self, theta: &[f64; N], names: &[&str; N], field: &str) -> Result<(), ParamError> {
        for i in 0..N {
            check::finite(&format!("{field}[{}]", names[i]), theta[i])?;
            if theta[i] < self.min[i] || theta[i] > self.max[i] {
                return Err(ParamError::OutsideBounds {
                    field: format!("{field}[{}]", names[i]),
                    value: theta[i],
                    min: self.min[i],
                    max: self.max[i],
                });
            }
        }
        Ok(())
    }
}

/// Fast adaptation (18) of `d̂_c` with projection onto `|d̂_c| ≤ d_cM`, one Euler step.
///
/// (18) stops integrating when `|d̂_c| = d_cM` and `d̂_c·s > 0`; integrating and clamping
/// is the same law in discrete time.
#[inline]
pub fn dc_step(d_c: f64, gamma: f64, s: f64, ts: f64, d_cm: f64) -> f64 {
    (d_c + ts * gamma * s).clamp(-d_cm, d_cm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const NAMES: [&str; 6] = ["B", "A", "m_r", "m_r*b_r", "m_l", "m_l*b_l"];

    /// The box is closed: its bounds are inside, a point beyond any one bound of any one
    /// component is not (so that `contains` returning true, `&&` for `||`, or `<` for `<=`
    /// in `check_inside` fails).
    #[test]
    fn the_box_is_closed_and_every_side_counts() {
        let lo = [0.7, 0.1, 1.2, 1.4, 1.2, -1.8];
        let hi = [1.0, 0.4, 1.7, 1.9, 1.9, -1.2];
        let o = BoxSet::new(lo, hi, &NAMES, "C3").unwrap();
        assert!(o.contains(&SVector::from(lo)) && o.contains(&SVector::from(hi)));
        assert!(o.check_inside(&lo, &NAMES, "theta0").is_ok());
        assert!(o.check_inside(&hi, &NAMES, "theta0").is_ok());
        for i in 0..6 {
            for (base, step) in [(lo, -1e-9), (hi, 1e-9)] {
                let mut x = base;
                x[i] += step;
                assert!(!o.contains(&SVector::from(x)), "component {i} beyond its bound");
                let err = o.check_inside(&x, &NAMES, "theta0").unwrap_err().to_string();
                assert!(err.contains(&format!("theta0[{}]", NAMES[i])), "{err}");
            }
        }
    }

    fn omega() -> BoxSet<6> {
        BoxSet::new(
            [0.7, 0.1, 1.2, 1.4, 1.2, -1.8],
            [1.0, 0.4, 1.7, 1.9, 1.9, -1.2],
            &NAMES,
            "c3",
        )
        .unwrap()
    }

    #[test]
    fn min_above_max_is_named() {
        let e = BoxSet::new([1.0, 0.0], [0.5, 1.0], &["B", "A"], "c3").unwrap_err();
        assert_eq!(
            e,
            ParamError::BoundsOrder {
                field: "c3.B".into(),
                min: 1.0,
                max: 0.5
            }
        );
    }

    proptest! {
        #[test]
        fn projection_keeps_theta_in_omega(raw in proptest::array::uniform6(-10.0f64..10.0)) {
            let o = omega();
            let mut t = SVector::from(raw);
            o.project(&mut t);
            prop_assert!(o.contains(&t));
        }

        #[test]
        fn dc_stays_in_its_bound(d0 in -2.0f64..2.0, s in -1e3f64..1e3, n in 1usize..200) {
            let mut d = d0;
            for _ in 0..n { d = dc_step(d, 1000.0, s, 2e-4, 2.0); }
            prop_assert!(d.abs() <= 2.0);
        }
    }
}
