//! Hand-movement indicators of one reach from `start` toward `target` (004 §3.1.3 and ch. 5;
//! spec `metrics.md`). The movement window is the segmentation's onset..offset (10 % of peak speed
//! by default); "whole" means every sample of the recording.

use super::MetricError;
use super::segmentation::{Movement, SegmentationRule, segment_movement};
use super::smoothness::{
    SparcParams, dimensionless_jerk, log_dimensionless_jerk, normalised_jerk, sparc,
};
use super::trajectory::{Trajectory, dot, norm, sub};
use serde::Serialize;

/// Options of the hand indicators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandOptions {
    /// Segmentation rule. Default 10 % of peak speed.
    pub rule: SegmentationRule,
    /// Distance to the target at the end that counts as reached, m. Default 0.01 m (GAP: 004 gives
    /// success rates, not the tolerance).
    pub success_tolerance: f64,
    /// A speed peak counts when the speed dips by at least this fraction of the peak speed on both
    /// sides. Default 0.05.
    pub peak_prominence: f64,
    /// SPARC parameters.
    pub sparc: SparcParams,
}

impl Default for HandOptions {
    fn default() -> Self {
        Self {
            rule: SegmentationRule::default(),
            success_tolerance: 0.01,
            peak_prominence: 0.05,
            sparc: SparcParams::default(),
        }
    }
}

/// Every hand-movement and smoothness indicator of one reach. Field names carry their units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandIndicators {
    /// How the movement window was found.
    pub segmentation: String,
    /// Angle between the target direction and the direction travelled from onset to peak speed, rad.
    pub aiming_angle_rad: f64,
    /// Mean distance to the straight start–target path over the window, divided by the desired
    /// path length (0 = on the path).
    pub nmd_by_path_length: f64,
    /// The same mean distance divided by the maximum deviation (0 when there is none).
    pub nmd_by_max_deviation: f64,
    /// Area between the actual path and the straight path, m².
    pub area_m2: f64,
    /// Mean speed / peak speed within the window (perfect minimum jerk: 0.638).
    pub speed_metric: f64,
    /// Mean speed / peak speed over the whole recording (perfect minimum jerk: 0.533).
    pub speed_metric_whole: f64,
    /// Fraction of samples with speed above 10 % of peak (higher is better, 004 ch. 5).
    pub mapr: f64,
    /// 1 − MAPR: the fraction of the recording spent (nearly) at rest (004 ch. 6).
    pub pause_fraction: f64,
    /// |peak/mean − 1.875| over the whole recording (perfect minimum jerk: 0).
    pub drv: f64,
    /// |peak/mean − 1.875| within the window (perfect minimum jerk: 0.307).
    pub drv_window: f64,
    /// Whether the hand ended within the success tolerance of the target.
    pub success: bool,
    /// Distance from the last sample to the target, m.
    pub final_distance_m: f64,
    /// Onset to offset, s.
    pub movement_duration_s: f64,
    /// Length of the actual path in the window, m.
    pub path_length_m: f64,
    /// Actual path length / desired (straight) length (≥ 1 for a reach that arrives).
    pub path_length_ratio: f64,
    /// Desired / actual path length (004 ch. 6 reports this one; ≤ 1).
    pub path_length_ratio_inverse: f64,
    /// Peak speed, m/s.
    pub peak_speed_m_s: f64,
    /// Number of speed peaks in the window.
    pub n_speed_peaks: usize,
    /// Largest distance from the straight path in the window, m.
    pub max_perpendicular_deviation_m: f64,
    /// Spectral arc length of the window's speed profile.
    pub sparc: f64,
    /// Dimensionless jerk of the window's speed profile.
    pub dlj: f64,
    /// Log dimensionless jerk.
    pub ldlj: f64,
    /// Normalised jerk of the window's path.
    pub normalised_jerk: f64,
    /// Mean force magnitude over the window, N (when force was recorded).
    pub mean_force_n: Option<f64>,
    /// Mean force along the target direction (UMF), N.
    pub useful_mean_force_n: Option<f64>,
    /// Peak force along the target direction (UPF), N.
    pub useful_peak_force_n: Option<f64>,
}

fn count_peaks(speed: &[f64], prominence: f64) -> usize {
    // Hysteresis: a peak counts once the speed has fallen `prominence` below it.
    let mut peaks = 0;
    let mut rising = true;
    let mut extreme = speed.first().copied().unwrap_or(0.0);
    for &v in speed {
        if rising {
            if v > extreme {
                extreme = v;
            } else if v < extreme - prominence {
                peaks += 1;
                rising = false;
                extreme = v;
            }
        } else if v < extreme {
            extreme = v;
        } else if v > extreme + prominence {
            rising = true;
            extreme = v;
        }
    }
    // A last peak the recording ends on (or a single-peaked window).
    if rising && extreme > 0.0 {
        peaks + 1
    } else {
        peaks
    }
}

/// Computes every indicator of the reach in `trajectory` from `start` to `target` (m).
pub fn hand_indicators(
    trajectory: &Trajectory,
    start: [f64; 3],
    target: [f64; 3],
    options: &HandOptions,
) -> Result<HandIndicators, MetricError> {
    let movement: Movement = segment_movement(trajectory, options.rule)?;
    let desired = sub(&target, &start);
    let desired_length = norm(&desired);
    if desired_length <= 0.0 {
        return Err(MetricError::Parameter("start and target coincide".into()));
    }
    let direction = desired.map(|x| x / desired_length);
    let speed = trajectory.speed();
    let position = trajectory.position();
    let window = movement.onset..movement.offset + 1;
    if window.len() < 4 {
        return Err(MetricError::TooFewSamples {
            metric: "hand indicators (movement window)",
            needed: 4,
            got: window.len(),
        });
    }
    let fs = trajectory.sample_rate();

    // Aiming: direction travelled from onset to the peak-speed point.
    let travel = sub(&position[movement.peak], &position[movement.onset]);
    let travel_length = norm(&travel);
    let aiming_angle_rad = if travel_length > 0.0 {
        (dot(&travel, &direction) / travel_length)
            .clamp(-1.0, 1.0)
            .acos()
    } else {
        0.0
    };

    // Distances to the straight path.
    let along = |p: &[f64; 3]| dot(&sub(p, &start), &direction);
    let perpendicular = |p: &[f64; 3]| {
        let rel = sub(p, &start);
        let a = dot(&rel, &direction);
        norm(&sub(&rel, &direction.map(|d| d * a)))
    };
    let deviations: Vec<f64> = position[window.clone()].iter().map(perpendicular).collect();
    let mean_deviation = deviations.iter().sum::<f64>() / deviations.len() as f64;
    let max_deviation = deviations.iter().cloned().fold(0.0, f64::max);
    let area_m2 = position[window.clone()]
        .windows(2)
        .zip(deviations.windows(2))
        .map(|(p, d)| (along(&p[1]) - along(&p[0])).abs() * 0.5 * (d[0] + d[1]))
        .sum();

    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let peak_speed = movement.peak_speed;
    let window_speed = &speed[window.clone()];
    let mean_window = mean(window_speed);
    let mean_whole = mean(&speed);
    let above = speed.iter().filter(|v| **v > 0.1 * peak_speed).count();
    let mapr = above as f64 / speed.len() as f64;
    let path_length_m: f64 = position[window.clone()]
        .windows(2)
        .map(|w| norm(&sub(&w[1], &w[0])))
        .sum();
    let final_distance_m = norm(&sub(&position[position.len() - 1], &target));

    let (mean_force_n, useful_mean_force_n, useful_peak_force_n) = match trajectory.force() {
        Some(f) => {
            let fw = &f[window.clone()];
            let n = fw.len() as f64;
            let mean_vec = fw.iter().fold([0.0; 3], |a, x| {
                [a[0] + x[0] / n, a[1] + x[1] / n, a[2] + x[2] / n]
            });
            (
                Some(fw.iter().map(norm).sum::<f64>() / n),
                Some(dot(&mean_vec, &direction)),
                Some(
                    fw.iter()
                        .map(|x| dot(x, &direction))
                        .fold(f64::NEG_INFINITY, f64::max),
                ),
            )
        }
        None => (None, None, None),
    };
    let dlj = dimensionless_jerk(window_speed, fs)?;
    Ok(HandIndicators {
        segmentation: options.rule.describe(),
        aiming_angle_rad,
        nmd_by_path_length: mean_deviation / desired_length,
        nmd_by_max_deviation: if max_deviation > 0.0 {
            mean_deviation / max_deviation
        } else {
            0.0
        },
        area_m2,
        speed_metric: mean_window / peak_speed,
        speed_metric_whole: mean_whole / peak_speed,
        mapr,
        pause_fraction: 1.0 - mapr,
        drv: (peak_speed / mean_whole - 1.875).abs(),
        drv_window: (peak_speed / mean_window - 1.875).abs(),
        success: final_distance_m <= options.success_tolerance,
        final_distance_m,
        movement_duration_s: movement.duration(trajectory),
        path_length_m,
        path_length_ratio: path_length_m / desired_length,
        path_length_ratio_inverse: if path_length_m > 0.0 {
            desired_length / path_length_m
        } else {
            0.0
        },
        peak_speed_m_s: peak_speed,
        n_speed_peaks: count_peaks(window_speed, options.peak_prominence * peak_speed),
        max_perpendicular_deviation_m: max_deviation,
        sparc: sparc(window_speed, fs, options.sparc)?,
        dlj,
        ldlj: log_dimensionless_jerk(window_speed, fs)?,
        normalised_jerk: normalised_jerk(&position[window], fs)?,
        mean_force_n,
        useful_mean_force_n,
        useful_peak_force_n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_physics::MinimumJerk;

    fn reach(samples: impl Fn(f64) -> [f64; 3], duration: f64, fs: f64) -> Trajectory {
        let n = (duration * fs).round() as usize;
        let time: Vec<f64> = (0..=n).map(|i| i as f64 / fs).collect();
        let position = time.iter().map(|t| samples(*t)).collect();
        Trajectory::new(time, position, None).unwrap()
    }

    fn minimum_jerk_reach() -> Trajectory {
        let mj = MinimumJerk::new([0.0, 0.0, 0.0], [0.14, 0.0, 0.0], 2.0).unwrap();
        reach(|t| mj.sample(t).0, 2.0, 1000.0)
    }

    /// Spec `metrics.md` perfect-movement values.
    #[test]
    fn perfect_minimum_jerk_reach() {
        let h = hand_indicators(
            &minimum_jerk_reach(),
            [0.0; 3],
            [0.14, 0.0, 0.0],
            &HandOptions::default(),
        )
        .unwrap();
        assert!(h.aiming_angle_rad.abs() < 1e-9, "{}", h.aiming_angle_rad);
        assert!(h.nmd_by_path_length.abs() < 1e-12 && h.area_m2.abs() < 1e-12);
        assert!(
            (h.speed_metric_whole - 0.533).abs() < 1e-3,
            "{}",
            h.speed_metric_whole
        );
        assert!((h.speed_metric - 0.638).abs() < 1e-3, "{}", h.speed_metric);
        assert!(h.drv.abs() < 2e-3, "{}", h.drv);
        assert!((h.drv_window - 0.307).abs() < 2e-3, "{}", h.drv_window);
        assert_eq!(h.n_speed_peaks, 1);
        assert!(h.success);
        assert!(
            (h.movement_duration_s / 2.0 - 0.827).abs() < 2e-3,
            "{}",
            h.movement_duration_s
        );
        // Between the 10 % speed points the reach covers 1 − 2·s(0.0865) = 98.87 % of its length.
        assert!(
            (h.path_length_ratio - 0.9887).abs() < 1e-3,
            "{}",
            h.path_length_ratio
        );
        assert!((h.peak_speed_m_s - 1.875 * 0.14 / 2.0).abs() < 1e-6);
    }

    /// A stroke-like reach: two sub-movements with a pause, a heading error and a shortfall.
    #[test]
    fn stroke_like_reach_moves_every_indicator_the_expected_way() {
        let a = MinimumJerk::new([0.0, 0.0, 0.0], [0.06, 0.03, 0.0], 1.5).unwrap();
        let b = MinimumJerk::new([0.06, 0.03, 0.0], [0.12, 0.01, 0.0], 1.5).unwrap();
        let stroke = reach(
            |t| {
                let tremor = 0.0001 * (2.0 * std::f64::consts::PI * 6.0 * t).sin();
                let mut p = if t < 1.5 {
                    a.sample(t).0
                } else if t < 2.3 {
                    a.sample(1.5).0
                } else {
                    b.sample(t - 2.3).0
                };
                p[1] += tremor;
                p
            },
            4.0,
            1000.0,
        );
        // The window is the whole recording, so both sub-movements and the pause are in it.
        let opts = HandOptions {
            rule: SegmentationRule::PeakFraction { fraction: 0.0 },
            ..HandOptions::default()
        };
        let healthy =
            hand_indicators(&minimum_jerk_reach(), [0.0; 3], [0.14, 0.0, 0.0], &opts).unwrap();
        let s = hand_indicators(&stroke, [0.0; 3], [0.14, 0.0, 0.0], &opts).unwrap();
        assert!(
            s.aiming_angle_rad > 0.3,
            "heading error {}",
            s.aiming_angle_rad
        );
        assert!(s.nmd_by_path_length > healthy.nmd_by_path_length && s.area_m2 > healthy.area_m2);
        assert!(s.speed_metric < healthy.speed_metric);
        assert!(s.mapr < healthy.mapr && s.pause_fraction > healthy.pause_fraction);
        assert!(s.drv > healthy.drv);
        assert!(!s.success, "shortfall of {} m", s.final_distance_m);
        assert!(s.n_speed_peaks >= 2);
        assert!(s.sparc < healthy.sparc && s.ldlj < healthy.ldlj);
        assert!(s.max_perpendicular_deviation_m > 0.01);
    }

    #[test]
    fn session_comparison_uses_the_mdc() {
        let opts = HandOptions::default();
        let first =
            hand_indicators(&minimum_jerk_reach(), [0.0; 3], [0.14, 0.0, 0.0], &opts).unwrap();
        let mut second = first.clone();
        second.movement_duration_s *= 0.5; // twice as fast: beyond a 42.6 % MDC
        second.peak_speed_m_s *= 1.1; // 10 %: within it
        let rows = crate::metrics::mdc::compare(&first, &second, crate::metrics::mdc::default_mdc);
        let row = |k: &str| rows.iter().find(|r| r.indicator == k).unwrap().real_change;
        assert_eq!(row("movement_duration_s"), Some(true));
        assert_eq!(row("peak_speed_m_s"), Some(false));
        assert_eq!(row("sparc"), None);
    }

    #[test]
    fn force_indicators_project_on_the_target_direction() {
        let mj = MinimumJerk::new([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], 1.0).unwrap();
        let n = 1000;
        let time: Vec<f64> = (0..=n).map(|i| f64::from(i) / 1000.0).collect();
        let position = time.iter().map(|t| mj.sample(*t).0).collect();
        let force = time.iter().map(|t| [3.0 + t, 4.0, 0.0]).collect();
        let traj = Trajectory::new(time, position, Some(force)).unwrap();
        let h = hand_indicators(&traj, [0.0; 3], [0.1, 0.0, 0.0], &HandOptions::default()).unwrap();
        assert!((h.useful_mean_force_n.unwrap() - 3.5).abs() < 0.01);
        assert!(h.useful_peak_force_n.unwrap() > 3.9 && h.mean_force_n.unwrap() > 5.0);
    }
}
