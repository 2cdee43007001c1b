//! Passive, active-assisted and active exercise along a path: a taught path (via points from
//! [`super::TeachSession`]) or one given by its points, replayed through the clamped cubic spline
//! with speed and acceleration limits (NeReBot, 001; [`rehab_physics::CubicSplinePath`]), out and
//! back, in repetitions and series with breaks and a range increase per series (ELISE's passive
//! mode, 000 §4). The patient's resistance and the tracking error are measured per repetition.
//!
//! Renderings (spec `games-and-exercises.md`): passive S = I with high K_d; active-assisted S = I
//! with low K_d (the device helps along the reference, the patient does the rest); active S = 0,
//! F_d = 0 (transparent; the moving reference is only shown).

use super::{
    HicRenderer, ImpedanceConfig, LineFrame, add_scaled, dot, hand_item, norm, segment, sub,
};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Scene, SceneItem, Shape};
use rehab_physics::{AxisMode, CubicSplinePath, HapticFrame, SplineLimits};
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
    fn name(self) -> &'static str {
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

const GAME: &str = "path";
/// The approach to the rest position is skipped when the hand is this close, m.
const APPROACH_SKIP: f64 = 0.005;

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

    fn limits(&self) -> SplineLimits {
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
            .map(|p| add_scaled(rest, sub(*p, rest), scale))
            .collect()
    }

    /// Out and back splines for every series.
    fn strokes(&self) -> Result<Vec<(CubicSplinePath<3>, CubicSplinePath<3>)>, ConfigError> {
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

/// Where the exercise is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathPhase {
    /// Bringing the hand to the rest position (passive).
    Approach,
    /// Along the path, outward.
    Out,
    /// Back to the rest position.
    Back,
    /// Pause between repetitions.
    Rest,
    /// Break between series.
    Break,
    /// Over.
    Done,
}

impl PathPhase {
    fn name(self) -> &'static str {
        match self {
            Self::Approach => "approach",
            Self::Out => "out",
            Self::Back => "back",
            Self::Rest => "rest",
            Self::Break => "break",
            Self::Done => "done",
        }
    }
}

/// Per-repetition measures.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct RepetitionMeasure {
    resistance_sum: f64,
    resistance_peak: f64,
    ticks: u64,
    tracking_error_max: f64,
}

/// A path exercise.
#[derive(Debug, Clone, PartialEq)]
pub struct PathExercise {
    config: PathExerciseConfig,
    strokes: Vec<(CubicSplinePath<3>, CubicSplinePath<3>)>,
    approach: Option<CubicSplinePath<3>>,
    stiff: HicRenderer,
    assisted: HicRenderer,
    started: bool,
    time: f64,
    phase: PathPhase,
    phase_start: f64,
    series: u32,
    repetition: u32,
    repetitions_done: u32,
    measure: RepetitionMeasure,
    reference: ([f64; 3], [f64; 3], [f64; 3]),
    resistance: f64,
    worst_tracking_error: f64,
    hand_position: [f64; 3],
}

impl PathExercise {
    /// Validates the configuration and builds the splines (the only allocation).
    pub fn new(config: PathExerciseConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let strokes = config.strokes()?;
        let world = LineFrame::new([0.0; 3], [1.0, 0.0, 0.0]);
        let stiff_impedance = ImpedanceConfig {
            cross_stiffness: config.impedance.stiffness,
            ..config.impedance
        };
        let assisted_impedance = ImpedanceConfig {
            stiffness: config.assist_stiffness,
            cross_stiffness: config.assist_stiffness,
            ..config.impedance
        };
        let rest = config.via_points.first().copied().unwrap_or_default();
        Ok(Self {
            stiff: HicRenderer::new(world, &stiff_impedance, config.dt, GAME)?,
            assisted: HicRenderer::new(world, &assisted_impedance, config.dt, GAME)?,
            config,
            strokes,
            approach: None,
            started: false,
            time: 0.0,
            phase: PathPhase::Approach,
            phase_start: 0.0,
            series: 0,
            repetition: 0,
            repetitions_done: 0,
            measure: RepetitionMeasure::default(),
            reference: (rest, [0.0; 3], [0.0; 3]),
            resistance: 0.0,
            worst_tracking_error: 0.0,
            hand_position: rest,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PathExerciseConfig {
        &self.config
    }

    /// The phase.
    pub fn phase(&self) -> PathPhase {
        self.phase
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        self.phase == PathPhase::Done
    }

    /// The reference (position, velocity, acceleration) at the last step.
    pub fn reference(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        self.reference
    }

    /// The largest distance between hand and reference over the repetitions so far, m.
    pub fn worst_tracking_error(&self) -> f64 {
        self.worst_tracking_error
    }

    /// The mode of the current repetition.
    pub fn mode(&self) -> PathMode {
        if self.repetition == 0 {
            self.config.first_repetition
        } else {
            self.config.mode
        }
    }

    fn enter(&mut self, phase: PathPhase, events: &mut Vec<GameEvent>) {
        events.push(GameEvent::phase_changed(
            self.time,
            phase.name(),
            self.time - self.phase_start,
        ));
        self.phase = phase;
        self.phase_start = self.time;
    }

    fn current_spline(&self) -> Option<&CubicSplinePath<3>> {
        let (out, back) = self.strokes.get(self.series as usize)?;
        match self.phase {
            PathPhase::Approach => self.approach.as_ref(),
            PathPhase::Out => Some(out),
            PathPhase::Back => Some(back),
            _ => None,
        }
    }

    /// One haptic step.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let rest = self.config.via_points.first().copied().unwrap_or_default();
        self.hand_position = hand.position;
        if !self.started {
            self.started = true;
            self.stiff.reset_to(hand.position);
            self.assisted.reset_to(hand.position);
            if norm(sub(hand.position, rest)) > APPROACH_SKIP {
                // Validated limits; two distinct points.
                self.approach =
                    CubicSplinePath::new(vec![hand.position, rest], self.config.limits()).ok();
            }
            if self.approach.is_none() {
                self.begin_repetition(events);
            } else {
                self.enter(PathPhase::Approach, events);
            }
        }
        self.time += self.config.dt;
        let in_phase = self.time - self.phase_start;
        let spline_end = self
            .current_spline()
            .map(|s| (s.duration(), s.sample(in_phase)));
        match (self.phase, spline_end) {
            (PathPhase::Approach | PathPhase::Out | PathPhase::Back, Some((duration, sample))) => {
                self.reference = sample;
                if self.phase != PathPhase::Approach {
                    self.measure_tick(hand);
                }
                if in_phase >= duration {
                    match self.phase {
                        PathPhase::Approach => self.begin_repetition(events),
                        PathPhase::Out => {
                            events.push(GameEvent {
                                time: self.time,
                                kind: EventKind::TargetReached {
                                    reach: self.repetitions_done as usize,
                                    duration: in_phase,
                                },
                            });
                            self.enter(PathPhase::Back, events);
                        }
                        _ => self.end_repetition(events),
                    }
                }
            }
            (PathPhase::Rest, _) if in_phase >= self.config.rest_time => {
                self.begin_repetition(events)
            }
            (PathPhase::Break, _) if in_phase >= self.config.break_time => {
                self.begin_repetition(events)
            }
            _ => {
                self.reference = (self.reference.0, [0.0; 3], [0.0; 3]);
            }
        }
        let mode = if self.phase == PathPhase::Approach {
            PathMode::Passive
        } else {
            self.mode()
        };
        let (law, axis_mode) = match mode {
            PathMode::Passive => (&mut self.stiff, AxisMode::Position),
            PathMode::ActiveAssisted => (&mut self.assisted, AxisMode::Position),
            PathMode::Active => (&mut self.assisted, AxisMode::Force),
        };
        law.step_world(hand, axis_mode, self.reference)
    }

    fn measure_tick(&mut self, hand: &HandState) {
        let v = self.reference.1;
        let speed = norm(v);
        // Resistance: the patient's force against the motion (along the reference's velocity);
        // at rest, its magnitude.
        self.resistance = if speed > 1e-6 {
            -dot(hand.force, v) / speed
        } else {
            norm(hand.force)
        };
        let m = &mut self.measure;
        m.resistance_sum += self.resistance;
        m.resistance_peak = m.resistance_peak.max(self.resistance);
        m.ticks += 1;
        let error = norm(sub(hand.position, self.reference.0));
        m.tracking_error_max = m.tracking_error_max.max(error);
    }

    fn begin_repetition(&mut self, events: &mut Vec<GameEvent>) {
        self.measure = RepetitionMeasure::default();
        let mode = self.mode();
        // The law may switch here: start it at the hand, so the switch does not kick.
        match mode {
            PathMode::Passive => self.stiff.reset_to(self.hand_position),
            PathMode::ActiveAssisted | PathMode::Active => {
                self.assisted.reset_to(self.hand_position)
            }
        }
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::TargetShown {
                reach: self.repetitions_done as usize,
                direction: mode.name().into(),
            },
        });
        self.enter(PathPhase::Out, events);
    }

    fn end_repetition(&mut self, events: &mut Vec<GameEvent>) {
        let m = self.measure;
        let mean = if m.ticks == 0 {
            0.0
        } else {
            m.resistance_sum / m.ticks as f64
        };
        self.worst_tracking_error = self.worst_tracking_error.max(m.tracking_error_max);
        for (what, value, unit) in [
            ("resistance_mean", mean, "N"),
            ("resistance_peak", m.resistance_peak, "N"),
            ("tracking_error_max", m.tracking_error_max, "m"),
        ] {
            events.push(GameEvent::measurement(self.time, what, value, unit));
        }
        if m.tracking_error_max > self.config.tracking_tolerance {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Feedback {
                    cue: "tracking_tolerance_exceeded".into(),
                },
            });
        }
        self.repetitions_done += 1;
        self.repetition += 1;
        if self.repetition < self.config.repetitions {
            self.enter(PathPhase::Rest, events);
            return;
        }
        self.repetition = 0;
        self.series += 1;
        if self.series < self.config.series {
            self.enter(PathPhase::Break, events);
            return;
        }
        self.enter(PathPhase::Done, events);
        let total = (self.config.repetitions * self.config.series) as usize;
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Completed {
                reached: self.repetitions_done as usize,
                total,
            },
        });
    }

    /// Where a virtual patient should aim: the end of the stroke it is on (a cooperative
    /// patient), the rest position otherwise.
    pub fn patient_aim(&self) -> [f64; 3] {
        // The series' out spline runs from the rest position to the far end (no allocation: this
        // runs every haptic tick while a virtual patient plays).
        let series = self.series.min(self.config.series - 1) as usize;
        let Some((out, _)) = self.strokes.get(series) else {
            return self.config.via_points.first().copied().unwrap_or_default();
        };
        match self.phase {
            PathPhase::Out => out.sample(out.duration()).0,
            _ => out.sample(0.0).0,
        }
    }

    /// (done, total) for the patient view.
    pub fn progress(&self) -> (usize, usize) {
        (
            self.repetitions_done as usize,
            (self.config.repetitions * self.config.series) as usize,
        )
    }

    /// What to draw: the path (the series' points joined by the spline), the moving reference,
    /// the hand.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let mut items = Vec::new();
        if let Some((out, _)) = self
            .strokes
            .get(self.series.min(self.config.series - 1) as usize)
        {
            let n = 48;
            let d = out.duration();
            let mut last = out.sample(0.0).0;
            for k in 1..=n {
                let p = out.sample(d * f64::from(k) / f64::from(n)).0;
                items.push(segment(
                    format!("path_{k}"),
                    last,
                    p,
                    0.004,
                    Colour::PATH_PENDING,
                ));
                last = p;
            }
        }
        items.push(SceneItem {
            name: "reference".into(),
            shape: Shape::Sphere { radius: 0.011 },
            position: self.reference.0,
            colour: Colour::TARGET,
        });
        items.push(hand_item(hand));
        let total = self.config.repetitions * self.config.series;
        let text = match self.phase {
            PathPhase::Approach => vec!["Moving to the start".into()],
            PathPhase::Out | PathPhase::Back => vec![
                match self.mode() {
                    PathMode::Passive => "Relax, the robot moves your arm",
                    PathMode::ActiveAssisted => "Move with the robot",
                    PathMode::Active => "Follow the ball",
                }
                .into(),
                format!(
                    "{} of {total} — resistance {:.1} N",
                    self.repetitions_done + 1,
                    self.resistance.max(0.0)
                ),
            ],
            PathPhase::Rest => vec!["Rest".into()],
            PathPhase::Break => vec![format!(
                "Break — {:.0} s",
                (self.config.break_time - (self.time - self.phase_start))
                    .max(0.0)
                    .ceil()
            )],
            PathPhase::Done => vec![format!("Done — {} of {total}", self.repetitions_done)],
        };
        Scene {
            items,
            text,
            camera: CameraPreset::Top,
        }
    }
}

impl crate::game::Game for PathExercise {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Path
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(PathExercise::step(self, hand, events))
    }

    fn scene(&self, hand: &HandState) -> Scene {
        PathExercise::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        PathExercise::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        PathExercise::progress(self)
    }

    fn resting(&self) -> bool {
        matches!(
            self.phase(),
            PathPhase::Rest | PathPhase::Break | PathPhase::Approach
        ) || self.mode() == PathMode::Passive
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(PathExercise::patient_aim(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> PathExerciseConfig {
        PathExerciseConfig {
            via_points: vec![[0.0, 0.0, 0.0], [0.05, 0.05, 0.0], [0.0, 0.1, 0.0]],
            repetitions: 2,
            series: 2,
            rest_time: 0.1,
            break_time: 0.5,
            range_increase: 0.2,
            mode: PathMode::ActiveAssisted,
            ..PathExerciseConfig::default()
        }
    }

    #[test]
    fn series_repetitions_and_modes_follow_the_plan() {
        let mut ex = PathExercise::new(config()).unwrap();
        let mut events = Vec::new();
        let mut modes = Vec::new();
        let mut farthest: f64 = 0.0;
        let mut t = 0.0;
        while !ex.is_done() && t < 200.0 {
            // A hand that follows the reference exactly.
            let (p, v, _) = ex.reference();
            let hand = HandState {
                position: p,
                velocity: v,
                force: [0.0; 3],
            };
            ex.step(&hand, &mut events);
            farthest = farthest.max(p[1]);
            t += 0.001;
        }
        assert!(ex.is_done());
        for e in &events {
            if let EventKind::TargetShown { direction, .. } = &e.kind {
                modes.push(direction.clone());
            }
        }
        assert_eq!(
            modes,
            ["passive", "active_assisted", "passive", "active_assisted"]
        );
        // The second series reaches 20 % farther.
        assert!((farthest - 0.12).abs() < 1e-3, "{farthest}");
        assert!(events.iter().any(|e| matches!(
            e.kind,
            EventKind::Completed {
                reached: 4,
                total: 4
            }
        )));
    }

    #[test]
    fn repeated_points_and_fast_speeds_are_refused_by_name() {
        let e = PathExercise::new(PathExerciseConfig {
            via_points: vec![[0.0; 3], [0.0; 3]],
            ..PathExerciseConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "via_points", "{e}");
        let e = PathExercise::new(PathExerciseConfig {
            speed: 0.2,
            ..PathExerciseConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "speed", "{e}");
    }
}
