//! Parameter errors, each naming the field and the offending value.
use thiserror::Error;

/// A parameter out of range: `field` is its path under the controller's name
/// (`C3.theta0[m_r]`, `C3.ls.tau_f`).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// NaN or infinite.
    #[error("{field} = {value} is not a finite number")]
    NonFinite {
        /// The field's path.
        field: String,
        /// Its value.
        value: f64,
    },
    /// Must be positive.
    #[error("{field} = {value} must be > 0")]
    NotPositive {
        /// The field's path.
        field: String,
        /// Its value.
        value: f64,
    },
    /// Must be negative.
    #[error("{field} = {value} must be < 0")]
    NotNegative {
        /// The field's path.
        field: String,
        /// Its value.
        value: f64,
    },
    /// Must not be negative.
    #[error("{field} = {value} must be >= 0")]
    Negative {
        /// The field's path.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A box's lower bound above its upper one.
    #[error("bounds of {field}: min {min} > max {max}")]
    BoundsOrder {
        /// The bounded field's path.
        field: String,
        /// Its lower bound.
        min: f64,
        /// Its upper bound.
        max: f64,
    },
    /// A value outside its bounds.
    #[error("{field} = {value} lies outside its bounds [{min}, {max}]")]
    OutsideBounds {
        /// The field's path.
        field: String,
        /// Its value.
        value: f64,
        /// The lower bound.
        min: f64,
        /// The upper bound.
        max: f64,
    },
    /// A matrix that must be positive definite.
    #[error("{field} is not positive definite")]
    NotPositiveDefinite {
        /// The matrix's path.
        field: String,
    },
    /// A list of the wrong length.
    #[error("{field} has length {len}, expected {expected}")]
    WrongLength {
        /// The list's path.
        field: String,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
}

/// Small validation helpers shared by the parameter types.
pub(crate) mod check {
    use super::ParamError;

    pub fn finite(field: &str, value: f64) -> Result<f64, ParamError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ParamError::NonFinite {
                field: field.into(),
                value,
            })
        }
    }

    pub fn positive(field: &str, value: f64) -> Result<f64, ParamError> {
        finite(field, value)?;
        if value > 0.0 {
            Ok(value)
        } else {
            Err(ParamError::NotPositive {
                field: field.into(),
                value,
            })
        }
    }

    pub fn non_negative(field: &str, value: f64) -> Result<f64, ParamError> {
        finite(field, value)?;
        if value >= 0.0 {
            Ok(value)
        } else {
            Err(ParamError::Negative {
                field: field.into(),
                value,
            })
        }
    }

    pub fn negative(field: &str, value: f64) -> Result<f64, ParamError> {
        finite(field, value)?;
        if value < 0.0 {
            Ok(value)
        } else {
            Err(ParamError::NotNegative {
                field: field.into(),
                value,
            })
        }
    }

    pub fn all_finite(field: &str, values: &[f64]) -> Result<(), ParamError> {
        for (i, &v) in values.iter().enumerate() {
            finite(&format!("{field}[{i}]"), v)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::ParamError;
    use super::check;

    /// The edges: 0 is not negative, a NaN anywhere in a list is named by its index.
    #[test]
    fn the_checks_hold_at_their_edges() {
        assert!(matches!(check::negative("x", 0.0), Err(ParamError::NotNegative { .. })));
        assert_eq!(check::negative("x", -1e-300), Ok(-1e-300));
        assert_eq!(check::all_finite("v", &[1.0, 2.0]), Ok(()));
        assert!(
            matches!(check::all_finite("v", &[1.0, f64::NAN]), Err(ParamError::NonFinite { field, .. }) if field == "v[1]")
        );
    }
}
