//! Minimal detectable change: whether a difference between two sessions exceeds measurement
//! noise. Each indicator can carry an MDC, absolute (in its unit) or relative (a fraction of the
//! first session's value).
//!
//! Default: the Armeo reliability study reports MDCs of 42.6–102.8 % for time, path and speed
//! metrics, after a familiarisation session (spec `metrics.md`); the default here is the lower
//! end, 42.6 %, for those metrics. It is a property of the population and device of that study:
//! labs should measure their own and set it.

/// An MDC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MinimalDetectableChange {
    /// In the indicator's unit.
    Absolute(f64),
    /// As a fraction of the first value (0.426 = 42.6 %).
    Relative(f64),
}

/// Armeo study's lower bound for time, path and speed metrics.
pub const ARMEO_TIME_PATH_SPEED: MinimalDetectableChange = MinimalDetectableChange::Relative(0.426);

impl MinimalDetectableChange {
    /// Whether `after` differs from `before` by more than this MDC.
    pub fn exceeded(&self, before: f64, after: f64) -> bool {
        let change = (after - before).abs();
        match *self {
            Self::Absolute(mdc) => change > mdc,
            Self::Relative(fraction) => change > fraction * before.abs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_and_absolute() {
        assert!(!ARMEO_TIME_PATH_SPEED.exceeded(2.0, 2.8));
        assert!(ARMEO_TIME_PATH_SPEED.exceeded(2.0, 1.0));
        assert!(MinimalDetectableChange::Absolute(0.1).exceeded(0.5, 0.65));
        assert!(!MinimalDetectableChange::Absolute(0.1).exceeded(0.5, 0.55));
    }
}
