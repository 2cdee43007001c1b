//! Movement metrics: pure functions over sampled trajectories, each exact to its published
//! definition (spec `metrics.md`; 004 ch. 3 and 5; Balasubramanian et al. 2015 for smoothness).
//!
//! - [`trajectory`]: the sampled input and its validation;
//! - [`segmentation`]: movement onset/offset, by a fraction of peak speed or the InMotion rule;
//! - [`smoothness`]: SPARC, dimensionless jerk, LDLJ, normalised jerk;
//! - [`hand`]: the hand-movement indicators of one reach;
//! - [`joints`]: range of motion, inter-joint coordination, CMC, manipulability;
//! - [`emg`]: EMG envelope, band-pass, RMS, power, median frequency, co-contraction, fatigue;
//! - [`scores`]: normalisation, the global scores C_K and C_t, levels and the adaptation laws;
//! - [`mdc`]: minimal detectable change of an indicator between sessions.

pub mod emg;
pub mod hand;
pub mod joints;
pub mod mdc;
pub mod scores;
pub mod segmentation;
pub mod smoothness;
pub mod trajectory;

/// Errors of the metrics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricError {
    /// Too few samples for the metric.
    #[error("{metric} needs at least {needed} samples, got {got}")]
    TooFewSamples {
        /// Metric name.
        metric: &'static str,
        /// Samples needed.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index}: {field} is not a finite number ({value})")]
    NotFinite {
        /// Sample index (0-based).
        index: usize,
        /// Field name.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// Time does not increase.
    #[error("sample {index}: time {time} s does not increase (previous {previous} s)")]
    TimeNotIncreasing {
        /// Sample index.
        index: usize,
        /// Its time, s.
        time: f64,
        /// The previous time, s.
        previous: f64,
    },
    /// A parameter is out of range.
    #[error("{0}")]
    Parameter(String),
    /// The movement never moves (zero peak speed) or never reaches its thresholds.
    #[error("{0}")]
    NoMovement(String),
}
