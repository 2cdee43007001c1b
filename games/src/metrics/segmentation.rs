//! Segmentation of a recording into movements.
//!
//! Two rules, and the result says which one produced it:
//! - [`SegmentationRule::PeakFraction`]: a movement spans the samples where the speed is at or above a
//!   fraction (default 10 %) of that movement's own peak speed;
//! - [`SegmentationRule::InMotion`]: the InMotion2 rule (spec `control.md` §7): onset when the hand is
//!   more than 5 cm from the start, offset once the speed stays below 5 % of the peak for 15
//!   consecutive samples.
//!
//! A recording with several movements is first split at rests (speed below `rest_speed` for at least
//! `min_rest`), then each part is segmented by the rule.

use super::MetricError;
use super::trajectory::{Trajectory, norm, sub};

/// Which rule found a movement's onset and offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentationRule {
    /// Speed ≥ `fraction` × peak speed.
    PeakFraction {
        /// Fraction of peak speed, 0–1. Default 0.1.
        fraction: f64,
    },
    /// InMotion2: onset at `onset_distance` from the start; offset when speed < `offset_fraction` ×
    /// peak for `offset_samples` consecutive samples.
    InMotion {
        /// m. Default 0.05.
        onset_distance: f64,
        /// Default 0.05.
        offset_fraction: f64,
        /// Default 15.
        offset_samples: usize,
    },
}

impl Default for SegmentationRule {
    fn default() -> Self {
        Self::PeakFraction { fraction: 0.1 }
    }
}

impl SegmentationRule {
    /// The InMotion2 rule with its published numbers.
    pub fn inmotion() -> Self {
        Self::InMotion {
            onset_distance: 0.05,
            offset_fraction: 0.05,
            offset_samples: 15,
        }
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Self::PeakFraction { fraction } => format!("speed ≥ {:.0} % of peak", fraction * 100.0),
            Self::InMotion {
                onset_distance,
                offset_fraction,
                offset_samples,
            } => format!(
                "InMotion: onset {:.0} mm from start, offset speed < {:.0} % of peak for {offset_samples} samples",
                onset_distance * 1000.0,
                offset_fraction * 100.0
            ),
        }
    }
}

/// One movement found in a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Movement {
    /// First sample of the movement.
    pub onset: usize,
    /// Last sample of the movement (inclusive).
    pub offset: usize,
    /// Sample of peak speed.
    pub peak: usize,
    /// Peak speed, m/s.
    pub peak_speed: f64,
    /// The rule that found it.
    pub rule: SegmentationRule,
}

impl Movement {
    /// Duration from onset to offset, s.
    pub fn duration(&self, trajectory: &Trajectory) -> f64 {
        trajectory.time()[self.offset] - trajectory.time()[self.onset]
    }
}

/// Finds the single movement in `range` of `speed`.
fn segment_one(
    trajectory: &Trajectory,
    speed: &[f64],
    range: std::ops::Range<usize>,
    rule: SegmentationRule,
) -> Option<Movement> {
    let part = &speed[range.clone()];
    let (peak_rel, peak_speed) =
        part.iter().enumerate().fold(
            (0, 0.0),
            |(bi, bv), (i, v)| if *v > bv { (i, *v) } else { (bi, bv) },
        );
    if peak_speed <= 0.0 {
        return None;
    }
    let peak = range.start + peak_rel;
    let (onset, offset) = match rule {
        SegmentationRule::PeakFraction { fraction } => {
            let threshold = fraction * peak_speed;
            let mut onset = peak;
            while onset > range.start && speed[onset - 1] >= threshold {
                onset -= 1;
            }
            let mut offset = peak;
            while offset + 1 < range.end && speed[offset + 1] >= threshold {
                offset += 1;
            }
            (onset, offset)
        }
        SegmentationRule::InMotion {
            onset_distance,
            offset_fraction,
            offset_samples,
        } => {
            let start = trajectory.position()[range.start];
            let onset = (range.start..range.end)
                .find(|&i| norm(&sub(&trajectory.position()[i], &start)) > onset_distance)?;
            let threshold = offset_fraction * peak_speed;
            let mut run = 0;
            let mut offset = range.end - 1;
            for i in peak.max(onset)..range.end {
                if speed[i] < threshold {
                    run += 1;
                    if run >= offset_samples {
                        offset = i + 1 - offset_samples;
                        break;
                    }
                } else {
                    run = 0;
                }
            }
            (onset, offset)
        }
    };
    (offset > onset).then_some(Movement {
        onset,
        offset,
        peak,
        peak_speed,
        rule,
    })
}

/// The one movement of a single-reach recording.
pub fn segment_movement(
    trajectory: &Trajectory,
    rule: SegmentationRule,
) -> Result<Movement, MetricError> {
    let speed = trajectory.speed();
    segment_one(trajectory, &speed, 0..speed.len(), rule)
        .ok_or_else(|| MetricError::NoMovement(format!("no movement found ({})", rule.describe())))
}

/// All movements of a recording: split at rests of at least `min_rest` s below `rest_speed` m/s,
/// then segmented by `rule`.
pub fn segment_recording(
    trajectory: &Trajectory,
    rule: SegmentationRule,
    rest_speed: f64,
    min_rest: f64,
) -> Vec<Movement> {
    let speed = trajectory.speed();
    let time = trajectory.time();
    let mut movements = Vec::new();
    let mut part_start: Option<usize> = None;
    let mut rest_since: Option<usize> = None;
    for i in 0..speed.len() {
        if speed[i] >= rest_speed {
            part_start.get_or_insert(i);
            rest_since = None;
        } else if let Some(start) = part_start {
            let since = *rest_since.get_or_insert(i);
            if time[i] - time[since] >= min_rest {
                movements.extend(segment_one(
                    trajectory,
                    &speed,
                    start.saturating_sub(1)..since + 1,
                    rule,
                ));
                part_start = None;
                rest_since = None;
            }
        }
    }
    if let Some(start) = part_start {
        movements.extend(segment_one(
            trajectory,
            &speed,
            start.saturating_sub(1)..speed.len(),
            rule,
        ));
    }
    movements
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_physics::MinimumJerk;

    /// Three minimum-jerk reaches of 2 s with 1 s rests, at 200 Hz (the InMotion2 rate).
    fn three_reaches() -> Trajectory {
        let fs = 200.0;
        let legs = [
            ([0.0, 0.0, 0.0], [0.14, 0.0, 0.0]),
            ([0.14, 0.0, 0.0], [0.0, 0.0, 0.0]),
            ([0.0, 0.0, 0.0], [0.0, 0.14, 0.0]),
        ];
        let (mut time, mut position) = (Vec::new(), Vec::new());
        for (k, (a, b)) in legs.iter().enumerate() {
            let mj = MinimumJerk::new(*a, *b, 2.0).unwrap();
            for i in 0..600 {
                let t = f64::from(i) / fs;
                time.push(k as f64 * 3.0 + t);
                position.push(mj.sample(t).0);
            }
        }
        Trajectory::new(time, position, None).unwrap()
    }

    #[test]
    fn splits_a_recording_at_rests() {
        let traj = three_reaches();
        let m = segment_recording(&traj, SegmentationRule::default(), 0.002, 0.3);
        assert_eq!(m.len(), 3, "{m:?}");
        for (k, mv) in m.iter().enumerate() {
            // 10 % window of a 2 s minimum-jerk reach: 0.827·2 s, starting at 0.0865·2 s.
            assert!(
                (mv.duration(&traj) - 1.654).abs() < 0.02,
                "{k}: {}",
                mv.duration(&traj)
            );
            let onset_t = traj.time()[mv.onset] - k as f64 * 3.0;
            assert!((onset_t - 0.173).abs() < 0.01, "{k}: onset {onset_t}");
        }
    }

    #[test]
    fn inmotion_rule_onset_at_5_cm_offset_after_15_slow_samples() {
        let traj = three_reaches().slice(0..600).unwrap();
        let m = segment_movement(&traj, SegmentationRule::inmotion()).unwrap();
        let p = traj.position();
        assert!(
            p[m.onset][0] > 0.05 && p[m.onset - 1][0] <= 0.05,
            "onset at the first sample past 5 cm"
        );
        let speed = traj.speed();
        assert!(
            speed[m.offset..m.offset + 15]
                .iter()
                .all(|v| *v < 0.05 * m.peak_speed)
        );
        assert!(speed[m.offset - 1] >= 0.05 * m.peak_speed);
        assert!(m.rule.describe().starts_with("InMotion"));
    }

    #[test]
    fn no_movement_is_an_error() {
        let still = Trajectory::new(vec![0.0, 0.01, 0.02], vec![[0.0; 3]; 3], None).unwrap();
        assert!(segment_movement(&still, SegmentationRule::default()).is_err());
    }
}
