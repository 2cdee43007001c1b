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

/// The default MDC of a hand indicator by its name (the `HandIndicators` field / JSON key), where
/// one is known: the Armeo study's time, path and speed metrics. `None`: no published MDC.
pub fn default_mdc(indicator: &str) -> Option<MinimalDetectableChange> {
    match indicator {
        "movement_duration_s"
        | "path_length_m"
        | "path_length_ratio"
        | "path_length_ratio_inverse"
        | "peak_speed_m_s"
        | "speed_metric"
        | "speed_metric_whole" => Some(ARMEO_TIME_PATH_SPEED),
        _ => None,
    }
}

/// One indicator compared between two sessions.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Indicator name.
    pub indicator: String,
    /// First session's value.
    pub before: f64,
    /// Second session's value.
    pub after: f64,
    /// Whether the change exceeds the MDC (`None` where no MDC is known).
    pub real_change: Option<bool>,
}

/// Compares every numeric indicator of two sessions, with `mdc` giving each indicator's MDC
/// (e.g. [`default_mdc`], or a lab's own).
pub fn compare(
    before: &super::hand::HandIndicators,
    after: &super::hand::HandIndicators,
    mdc: impl Fn(&str) -> Option<MinimalDetectableChange>,
) -> Vec<Comparison> {
    let (Ok(a), Ok(b)) = (serde_json::to_value(before), serde_json::to_value(after)) else {
        return Vec::new();
    };
    let (Some(a), Some(b)) = (a.as_object().cloned(), b.as_object().cloned()) else {
        return Vec::new();
    };
    a.iter()
        .filter_map(|(k, va)| {
            let (x, y) = (va.as_f64()?, b.get(k)?.as_f64()?);
            Some(Comparison {
                indicator: k.clone(),
                before: x,
                after: y,
                real_change: mdc(k).map(|m| m.exceeded(x, y)),
            })
        })
        .collect()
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
        assert_eq!(
            default_mdc("movement_duration_s"),
            Some(ARMEO_TIME_PATH_SPEED)
        );
        assert_eq!(default_mdc("sparc"), None);
    }
}
