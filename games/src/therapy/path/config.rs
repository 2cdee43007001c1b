//! The path exercise's parameters: its mode, its points, speeds, repetitions and series, checked.

use crate::clock::ConfigError;
use crate::therapy::{ImpedanceConfig, V3};
use rehab_physics::{CubicSplinePath, SplineLimits};
use serde::{Deserialize, Serialize};

/// How a repetition is rendered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathMode {
    /// The device moves the limb (S = I, high K_d).
    Passive,
    /// The device helps along the reference (S = I, low K_d).
    ActiveAssisted,
    /// The device is transparent (S = 0, F_d = 0); the reference is shown.
    Active,
}

impl PathMode {
    pub(super) fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::ActiveAssisted => "active_assisted",
            Self::Active => "active",
        }
    }
}

/// Parameters of a path exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathExerciseConfig {
    /// A name for the path (a taught path's name), shown to the therapist.
    pub name: String,
    /// Via points, m, from the rest position (the first) outward (2–50 points).
    pub via_points: Vec<[f64; 3]>,
    /// Speed along the path, m/s (NeReBot's 0.005–0.06). Default 0.03 m/s.
    pub speed: f64,
    /// Acceleration limit, m/s² (0.01–2). Default 0.1 m/s² (GAP).
    pub max_acceleration: f64,
    /// Repetitions per series, each out and back (1–50). Default 3.
    pub repetitions: u32,
    /// Series (1–10). Default 1.
    pub series: u32,
    /// Pause at the rest position between repetitions, s (0–60). Default 1 s.
    pub rest_time: f64,
    /// Break between series, s (0–600). Default 30 s.
    pub break_time: f64,
    /// Range increase per series: each series' path is the first's scaled about the rest
    /// position by 1 + this × the series' index (0–0.5). Default 0.
    pub range_increase: f64,
    /// Mode of each series' first repetition. Default passive (001: "first run passive").
    pub first_repetition: PathMode,
    /// Mode of the later repetitions. Default passive.
    pub mode: PathMode,
    /// K_d of active-assisted repetitions, N/m (0–5 000). Default 300 N/m (GAP).
    pub assist_stiffness: f64,
    /// The device's tracking tolerance, m (0.001–0.1): a repetition whose hand strays farther from
    /// the reference is reported. Default 0.01 m.
    pub tracking_tolerance: f64,
    /// The law of passive repetitions; default K_d = 3 000 N/m on every axis.
    pub impedance: ImpedanceConfig,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for PathExerciseConfig {
    fn default() -> Self {
        Self {
            name: "path".into(),
            via_points: vec![[0.0, 0.0, 0.0], [0.0, 0.1, 0.0]],
            speed: 0.03,
            max_acceleration: 0.1,
            repetitions: 3,
            series: 1,
            rest_time: 1.0,
            break_time: 30.0,
            range_increase: 0.0,
            first_repetition: PathMode::Passive,
            mode: PathMode::Passive,
            assist_stiffness: 300.0,
            tracking_tolerance: 0.01,
            impedance: ImpedanceConfig::default(),
            dt: 0.001,
        }
    }
}

pub(super) const GAME: &str = "path";
/// The approach to the rest position is skipped when the hand is this close, m.
pub(super) const APPROACH_SKIP: f64 = 0.005;

impl PathExerciseConfig {
    /// Checks every field, and that the spline can be built through the points.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("via_points", self.via_points.len() as f64, 2.0, 50.0)?;
        for p in &self.via_points {
            for c in p {
                range("via_points", *c, -1.0, 1.0)?;
            }
        }
        range("speed", self.speed, 0.005, 0.06)?;
        range("max_acceleration", self.max_acceleration, 0.01, 2.0)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("series", f64::from(self.series), 1.0, 10.0)?;
        range("rest_time", self.rest_time, 0.0, 60.0)?;
        range("break_time", self.break_time, 0.0, 600.0)?;
        range("range_increase", self.range_increase, 0.0, 0.5)?;
        range("assist_stiffness", self.assist_stiffness, 0.0, 5_000.0)?;
        range("tracking_tolerance", self.tracking_tolerance, 0.001, 0.1)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        if self.name.is_empty() || self.name.len() > 64 {
            return Err(ConfigError {
                game: GAME,
                field: "name",
                value: self.name.clone(),
                message: "expected 1 to 64 characters".into(),
            });
        }
        self.impedance.validate(GAME)?;
        self.strokes().map(|_| ())
    }

    pub(super) fn limits(&self) -> SplineLimits {
        SplineLimits {
            max_speed: self.speed,
            max_acceleration: self.max_acceleration,
            ..SplineLimits::default()
        }
    }

    /// The via points of series `k` (0-based), scaled about the rest position.
    pub fn series_points(&self, k: u32) -> Vec<[f64; 3]> {
        let scale = 1.0 + self.range_increase * f64::from(k);
        let rest = self.via_points.first().copied().unwrap_or_default();
        self.via_points
            .iter()
            .map(|p| <[f64; 3]>::from(V3::from(rest) + (V3::from(*p) - V3::from(rest)) * scale))
            .collect()
    }

    /// Out and back splines for every series.
    pub(super) fn strokes(
        &self,
    ) -> Result<Vec<(CubicSplinePath<3>, CubicSplinePath<3>)>, ConfigError> {
        let spline = |points: Vec<[f64; 3]>| {
            CubicSplinePath::new(points, self.limits()).map_err(|e| ConfigError {
                game: GAME,
                field: "via_points",
                value: format!("{:?}", self.via_points),
                message: e.to_string(),
            })
        };
        (0..self.series)
            .map(|k| {
                let out = self.series_points(k);
                let mut back = out.clone();
                back.reverse();
                Ok((spline(out)?, spline(back)?))
            })
            .collect()
    }
}
