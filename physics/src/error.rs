//! The one error type for parameters that are out of their documented range.

use std::borrow::Cow;
use std::fmt;

/// A value outside the range its field accepts (or not a finite number), naming the field, the
/// value with its unit, and the accepted range.
///
/// The one "field out of range" error of the project: the physics parameters, the games'
/// configurations, the device's profiles and protocol, and the clinic's records all check ranges
/// with [`OutOfRange::check`] and word the refusal with [`OutOfRange::reason`] in their own error
/// (which adds where the field was: the game, the message, the file).
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfRange {
    /// The field, as written in its file or struct (`axes[1].mass`, `radius`).
    pub field: Cow<'static, str>,
    /// The value given.
    pub value: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound (may be infinite).
    pub max: f64,
    /// Whether the lower bound itself is excluded.
    pub min_exclusive: bool,
    /// SI unit of the value, for the message (empty for a pure number).
    pub unit: &'static str,
}

impl OutOfRange {
    /// `Ok(value)` when `value` is finite and in `[min, max]`, else the error naming `field`.
    pub fn check(
        field: impl Into<Cow<'static, str>>,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    ) -> Result<f64, Self> {
        if value.is_finite() && value >= min && value <= max {
            Ok(value)
        } else {
            Err(Self {
                field: field.into(),
                value,
                min,
                max,
                min_exclusive: false,
                unit,
            })
        }
    }

    /// `Ok(value)` when `value` is finite and in `(0, max]`, else the error naming `field`.
    pub fn check_positive(
        field: impl Into<Cow<'static, str>>,
        value: f64,
        max: f64,
        unit: &'static str,
    ) -> Result<f64, Self> {
        if value.is_finite() && value > 0.0 && value <= max {
            Ok(value)
        } else {
            Err(Self {
                field: field.into(),
                value,
                min: 0.0,
                max,
                min_exclusive: true,
                unit,
            })
        }
    }

    /// What is accepted, as the message says it: `[0.005, 0.06] m/s`, `(0, inf] kg`.
    pub fn expected(&self) -> String {
        let open = if self.min_exclusive { "(" } else { "[" };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{open}{}, {}]{unit}", self.min, self.max)
    }

    /// Why the value is refused, for an error that names the field and the value itself:
    /// `out of range: expected [0, 5]` or `not a finite number`.
    pub fn reason(&self) -> String {
        if self.value.is_finite() {
            format!("out of range: expected {}", self.expected())
        } else {
            "not a finite number".to_owned()
        }
    }

    /// The value and why it is refused, for an error that names the field itself:
    /// `6 is out of range: expected [0, 5]`, `NaN is not a finite number`.
    pub fn value_and_reason(&self) -> String {
        let unit = if self.unit.is_empty() || !self.value.is_finite() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{}{unit} is {}", self.value, self.reason())
    }
}

impl fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value.is_finite() {
            write!(f, "{} = {}", self.field, self.value_and_reason())
        } else {
            write!(
                f,
                "{} must be a finite number, got {}",
                self.field, self.value
            )
        }
    }
}

impl std::error::Error for OutOfRange {}

/// A parameter given to a constructor is outside its documented range.
///
/// The message names the parameter, its value with its unit, and the accepted range, so a
/// therapist's or engineer's configuration error can be fixed from the message alone.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// The value is NaN, infinite, or outside its range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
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
    Ok(OutOfRange::check(name, value, min, max, unit)?)
}

/// Checks `0 < value <= max` and finiteness; returns the value.
pub(crate) fn positive(
    name: &'static str,
    value: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64, ParameterError> {
    Ok(OutOfRange::check_positive(name, value, max, unit)?)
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
