//! The one error type for parameters that are out of their documented range.

/// A parameter given to a constructor is outside its documented range.
///
/// The message names the parameter, its value with its unit, and the accepted range, so a
/// therapist's or engineer's configuration error can be fixed from the message alone.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// The value is NaN or infinite.
    #[error("{name} must be a finite number, got {value}")]
    NotFinite {
        /// Parameter name as written in the parameter struct.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The value is finite but outside `[min, max]` (or `(min, max]` where `min_exclusive`).
    #[error("{name} = {value} {unit} is out of range: expected {}{min}, {max}] {unit}", if *min_exclusive { "(" } else { "[" })]
    OutOfRange {
        /// Parameter name as written in the parameter struct.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound (may be infinite).
        max: f64,
        /// Whether the lower bound itself is excluded.
        min_exclusive: bool,
        /// SI unit of the value, for the message.
        unit: &'static str,
    },
    /// Two or more parameters are individually valid but inconsistent with each other.
    #[error("{0}")]
    Inconsistent(String),
}

impl ParameterError {
    /// Checks `0 < value < ∞`; returns the value. For other crates' parameter structs.
    pub fn check_positive(name: &'static str, value: f64, unit: &'static str) -> Result<f64, Self> {
        positive(name, value, f64::INFINITY, unit)
    }

    /// Checks `0 ≤ value < ∞`; returns the value.
    pub fn check_non_negative(
        name: &'static str,
        value: f64,
        unit: &'static str,
    ) -> Result<f64, Self> {
        non_negative(name, value, unit)
    }

    /// Checks `min ≤ value ≤ max`; returns the value.
    pub fn check_range(
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    ) -> Result<f64, Self> {
        in_range(name, value, min, max, unit)
    }
}

/// Checks `min <= value <= max` and finiteness; returns the value.
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64, ParameterError> {
    if !value.is_finite() {
        return Err(ParameterError::NotFinite { name, value });
    }
    if value < min || value > max {
        return Err(ParameterError::OutOfRange {
            name,
            value,
            min,
            max,
            min_exclusive: false,
            unit,
        });
    }
    Ok(value)
}

/// Checks `0 < value <= max` and finiteness; returns the value.
pub(crate) fn positive(
    name: &'static str,
    value: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64, ParameterError> {
    if !value.is_finite() {
        return Err(ParameterError::NotFinite { name, value });
    }
    if value <= 0.0 || value > max {
        return Err(ParameterError::OutOfRange {
            name,
            value,
            min: 0.0,
            max,
            min_exclusive: true,
            unit,
        });
    }
    Ok(value)
}

/// Checks `0 <= value` and finiteness; returns the value.
pub(crate) fn non_negative(
    name: &'static str,
    value: f64,
    unit: &'static str,
) -> Result<f64, ParameterError> {
    in_range(name, value, 0.0, f64::INFINITY, unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_parameter_value_and_range() {
        let err = positive("mass", -1.0, f64::INFINITY, "kg").unwrap_err();
        assert_eq!(
            err.to_string(),
            "mass = -1 kg is out of range: expected (0, inf] kg"
        );
        let err = in_range("speed", 0.1, 0.005, 0.06, "m/s").unwrap_err();
        assert_eq!(
            err.to_string(),
            "speed = 0.1 m/s is out of range: expected [0.005, 0.06] m/s"
        );
        let err = non_negative("damping", f64::NAN, "N·s/m").unwrap_err();
        assert_eq!(err.to_string(), "damping must be a finite number, got NaN");
    }
}
