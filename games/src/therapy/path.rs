//! Passive, active-assisted and active exercise along a path: a taught path (via points from
//! [`super::TeachSession`]) or one given by its points, replayed through the clamped cubic spline
//! with speed and acceleration limits (NeReBot, 001; [`rehab_physics::CubicSplinePath`]), out and
//! back, in repetitions and series with breaks and a range increase per series (ELISE's passive
//! mode, 000 §4). The patient's resistance and the tracking error are measured per repetition.
//!
//! Renderings (spec `games-and-exercises.md`): passive S = I with high K_d; active-assisted S = I
//! with low K_d (the device helps along the reference, the patient does the rest); active S = 0,
//! F_d = 0 (transparent; the moving reference is only shown).

use super::{HicRenderer, ImpedanceConfig, LineFrame, V3, hand_item, segment};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use rehab_physics::{AxisMode, CubicSplinePath, HapticFrame};

mod config;

use config::{APPROACH_SKIP, GAME};
pub use config::{PathExerciseConfig, PathMode};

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
            if (V3::from(hand.position) - V3::from(rest)).norm() > APPROACH_SKIP {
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
        let speed = V3::from(v).norm();
        // Resistance: the patient's force against the motion (along the reference's velocity);
        // at rest, its magnitude.
        self.resistance = if speed > 1e-6 {
            -V3::from(hand.force).dot(&V3::from(v)) / speed
        } else {
            V3::from(hand.force).norm()
        };
        let m = &mut self.measure;
        m.resistance_sum += self.resistance;
        m.resistance_peak = m.resistance_peak.max(self.resistance);
        m.ticks += 1;
        let error = (V3::from(hand.position) - V3::from(self.reference.0)).norm();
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
            material: Material::PLASTIC,
        });
        items.push(hand_item(hand));
        let total = self.config.repetitions * self.config.series;
        let text = match self.phase {
            PathPhase::Approach => vec![Phrase::new("path-approach")],
            PathPhase::Out | PathPhase::Back => vec![
                Phrase::new(match self.mode() {
                    PathMode::Passive => "path-passive",
                    PathMode::ActiveAssisted => "path-assisted",
                    PathMode::Active => "path-active",
                }),
                Phrase::new("path-progress")
                    .count("current", self.repetitions_done + 1)
                    .count("total", total)
                    .number("force", self.resistance.max(0.0), 1),
            ],
            PathPhase::Rest => vec![Phrase::new("path-rest")],
            PathPhase::Break => vec![
                Phrase::new("path-break").number(
                    "seconds",
                    (self.config.break_time - (self.time - self.phase_start))
                        .max(0.0)
                        .ceil(),
                    0,
                ),
            ],
            PathPhase::Done => vec![
                Phrase::new("done-of")
                    .count("done", self.repetitions_done)
                    .count("total", total),
            ],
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
#[path = "path_tests.rs"]
mod tests;
