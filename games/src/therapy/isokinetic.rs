//! Isokinetic exercise: constant speed whatever the effort. The handle follows a ramp along a line
//! (S = I, K_d high) that advances at the set speed only while the patient pushes along the
//! motion above a threshold, and stands still otherwise; out to the end of the line and back.

use super::{
    HicRenderer, ImpedanceConfig, LineFrame, READY_TIME, StrokeMeasure, V3, hand_item, segment,
    unit_direction,
};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Phrase, Scene, SceneItem, Shape};
use rehab_physics::{AxisMode, AxisReference, HapticFrame};
use serde::{Deserialize, Serialize};

/// Parameters of the isokinetic exercise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsokineticConfig {
    /// Direction of the outward stroke (normalised). Default +y (forward).
    pub direction: [f64; 3],
    /// Length of a stroke, m (0.02–0.4). Default 0.12 m.
    pub distance: f64,
    /// The constant speed, m/s (0.005–0.3). Default 0.05 m/s (GAP).
    pub speed: f64,
    /// The handle moves while the force along the motion exceeds this, N (0.2–50). Default 2 N.
    pub force_threshold: f64,
    /// Repetitions, each out and back (1–50). Default 5.
    pub repetitions: u32,
    /// Whether the return stroke is active too (the patient pulls back); if not, the device
    /// brings the handle back at the same speed. Default true.
    pub both_directions: bool,
    /// Rest after each repetition, s (0–300). Default 2 s.
    pub rest_time: f64,
    /// Time allowed for one stroke, s (2–600). Default 60 s.
    pub stroke_timeout: f64,
    /// The law; default K_d = 5 000 N/m along the line.
    pub impedance: ImpedanceConfig,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for IsokineticConfig {
    fn default() -> Self {
        Self {
            direction: [0.0, 1.0, 0.0],
            distance: 0.12,
            speed: 0.05,
            force_threshold: 2.0,
            repetitions: 5,
            both_directions: true,
            rest_time: 2.0,
            stroke_timeout: 60.0,
            impedance: ImpedanceConfig::with_stiffness(5_000.0),
            dt: 0.001,
        }
    }
}

const GAME: &str = "isokinetic";

impl IsokineticConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        unit_direction(GAME, self.direction)?;
        range("distance", self.distance, 0.02, 0.4)?;
        range("speed", self.speed, 0.005, 0.3)?;
        range("force_threshold", self.force_threshold, 0.2, 50.0)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("rest_time", self.rest_time, 0.0, 300.0)?;
        range("stroke_timeout", self.stroke_timeout, 2.0, 600.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        if self.stroke_timeout * self.speed < self.distance {
            return Err(ConfigError {
                game: GAME,
                field: "stroke_timeout",
                value: self.stroke_timeout.to_string(),
                message: format!(
                    "too short to cover distance = {} m at speed = {} m/s",
                    self.distance, self.speed
                ),
            });
        }
        self.impedance.validate(GAME)
    }
}

/// Where the exercise is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IsokineticPhase {
    /// Before the first stroke (the handle is held where it is).
    Ready,
    /// Outward stroke.
    Out,
    /// Return stroke.
    Back,
    /// Between repetitions.
    Rest,
    /// Over.
    Done,
}

impl IsokineticPhase {
    fn name(self) -> &'static str {
        match self {
            Self::Ready => "ready",
            Self::Out => "out",
            Self::Back => "back",
            Self::Rest => "rest",
            Self::Done => "done",
        }
    }
}

/// The isokinetic exercise.
#[derive(Debug, Clone, PartialEq)]
pub struct IsokineticExercise {
    config: IsokineticConfig,
    direction: [f64; 3],
    law: HicRenderer,
    start: [f64; 3],
    /// The ramp: position along the line, m.
    ramp: f64,
    ramp_velocity: f64,
    time: f64,
    phase: IsokineticPhase,
    phase_start: f64,
    repetition: u32,
    completed: u32,
    stroke: StrokeMeasure,
    force: f64,
    out_reached: bool,
    passive_return: bool,
}

impl IsokineticExercise {
    /// Validates the configuration. The line starts where the hand is at the first step.
    pub fn new(config: IsokineticConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let direction = unit_direction(GAME, config.direction)?;
        Ok(Self {
            law: HicRenderer::new(
                LineFrame::new([0.0; 3], direction),
                &config.impedance,
                config.dt,
                GAME,
            )?,
            direction,
            config,
            start: [0.0; 3],
            ramp: 0.0,
            ramp_velocity: 0.0,
            time: 0.0,
            phase: IsokineticPhase::Ready,
            phase_start: 0.0,
            repetition: 0,
            completed: 0,
            stroke: StrokeMeasure::default(),
            force: 0.0,
            out_reached: false,
            passive_return: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &IsokineticConfig {
        &self.config
    }

    /// The phase.
    pub fn phase(&self) -> IsokineticPhase {
        self.phase
    }

    /// Where the line starts, m.
    pub fn start(&self) -> [f64; 3] {
        self.start
    }

    /// The ramp's position along the line (m) and its speed (m/s) at the last step.
    pub fn ramp(&self) -> (f64, f64) {
        (self.ramp, self.ramp_velocity)
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        self.phase == IsokineticPhase::Done
    }

    /// Repetitions finished within their time.
    pub fn completed(&self) -> u32 {
        self.completed
    }

    fn enter(&mut self, phase: IsokineticPhase, events: &mut Vec<GameEvent>) {
        events.push(GameEvent::phase_changed(
            self.time,
            phase.name(),
            self.time - self.phase_start,
        ));
        self.phase = phase;
        self.phase_start = self.time;
        self.stroke = StrokeMeasure::default();
    }

    /// One haptic step.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let dt = self.config.dt;
        if self.time == 0.0 {
            self.start = self.law.first_tick(hand, events);
        }
        self.time += dt;
        let along = V3::from(hand.force).dot(&V3::from(self.direction));
        let in_phase = self.time - self.phase_start;
        self.ramp_velocity = 0.0;
        match self.phase {
            IsokineticPhase::Out | IsokineticPhase::Back => {
                let sign = if self.phase == IsokineticPhase::Out {
                    1.0
                } else {
                    -1.0
                };
                self.force = sign * along;
                let active = self.phase == IsokineticPhase::Out
                    || (self.config.both_directions && !self.passive_return);
                let moving = !active || self.force > self.config.force_threshold;
                if moving {
                    self.ramp_velocity = sign * self.config.speed;
                    self.ramp =
                        (self.ramp + self.ramp_velocity * dt).clamp(0.0, self.config.distance);
                }
                self.stroke.add(self.force, moving);
                let at_end = if sign > 0.0 {
                    self.ramp >= self.config.distance
                } else {
                    self.ramp <= 0.0
                };
                if at_end || in_phase >= self.config.stroke_timeout {
                    self.end_stroke(at_end, events);
                }
            }
            IsokineticPhase::Ready if in_phase >= READY_TIME => {
                // The line starts where the hand settled.
                self.start = hand.position;
                self.law.re_anchor(self.start);
                self.enter(IsokineticPhase::Out, events);
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetShown {
                        reach: 0,
                        direction: "out".into(),
                    },
                });
            }
            IsokineticPhase::Rest if in_phase >= self.config.rest_time => {
                self.enter(IsokineticPhase::Out, events);
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetShown {
                        reach: self.repetition as usize,
                        direction: "out".into(),
                    },
                });
            }
            _ => self.force = along,
        }
        let reference = AxisReference {
            position: self.ramp,
            velocity: self.ramp_velocity,
            acceleration: 0.0,
        };
        self.law.step(hand, AxisMode::Position, reference, 0.0)
    }

    fn end_stroke(&mut self, at_end: bool, events: &mut Vec<GameEvent>) {
        let out = self.phase == IsokineticPhase::Out;
        let name = if out { "out" } else { "back" };
        for (what, value, unit) in [
            (format!("mean_force_{name}"), self.stroke.mean_force(), "N"),
            (format!("peak_force_{name}"), self.stroke.peak_force, "N"),
            (
                format!("moving_fraction_{name}"),
                self.stroke.moving_fraction(),
                "1",
            ),
        ] {
            events.push(GameEvent::measurement(self.time, what, value, unit));
        }
        if out {
            self.out_reached = at_end;
            events.push(GameEvent {
                time: self.time,
                kind: if at_end {
                    EventKind::TargetReached {
                        reach: self.repetition as usize,
                        duration: self.time - self.phase_start,
                    }
                } else {
                    EventKind::ReachTimedOut {
                        reach: self.repetition as usize,
                    }
                },
            });
            // Out of time on the way out: the return starts from where the ramp stopped.
            self.passive_return = !at_end;
            self.enter(IsokineticPhase::Back, events);
            return;
        }
        if !at_end {
            // Out of time on the way back: the device brings the handle home.
            self.passive_return = true;
            self.phase_start = self.time;
            return;
        }
        if self.out_reached && !self.passive_return {
            self.completed += 1;
        }
        self.passive_return = false;
        self.repetition += 1;
        if self.repetition >= self.config.repetitions {
            self.enter(IsokineticPhase::Done, events);
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Completed {
                    reached: self.completed as usize,
                    total: self.config.repetitions as usize,
                },
            });
        } else {
            self.enter(IsokineticPhase::Rest, events);
        }
    }

    /// Where a virtual patient should aim: beyond the end of the stroke it is on.
    pub fn patient_aim(&self) -> [f64; 3] {
        match self.phase {
            IsokineticPhase::Out => <[f64; 3]>::from(
                V3::from(self.start) + V3::from(self.direction) * (self.config.distance + 0.05),
            ),
            IsokineticPhase::Back => {
                <[f64; 3]>::from(V3::from(self.start) + V3::from(self.direction) * (-0.05))
            }
            IsokineticPhase::Ready | IsokineticPhase::Rest | IsokineticPhase::Done => self.start,
        }
    }

    /// (done, total) for the patient view.
    pub fn progress(&self) -> (usize, usize) {
        (self.repetition as usize, self.config.repetitions as usize)
    }

    /// What to draw: the line, the ramp's position, the hand, and whether to push or pull.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let end = <[f64; 3]>::from(
            V3::from(self.start) + V3::from(self.direction) * (self.config.distance),
        );
        let ramp = <[f64; 3]>::from(V3::from(self.start) + V3::from(self.direction) * (self.ramp));
        let moving = self.ramp_velocity != 0.0;
        let items = vec![
            segment("line".into(), self.start, end, 0.004, Colour::PATH_PENDING),
            segment("done".into(), self.start, ramp, 0.006, Colour::PATH_DONE),
            SceneItem {
                name: "ramp".into(),
                shape: Shape::Sphere { radius: 0.012 },
                position: ramp,
                colour: if moving { Colour::GOAL } else { Colour::TARGET },
                material: Default::default(),
            },
            hand_item(hand),
        ];
        let n = self.config.repetitions;
        let rep = (self.repetition + 1).min(n);
        let progress = Phrase::new("isokinetic-progress")
            .number("force", self.force.max(0.0), 1)
            .number("threshold", self.config.force_threshold, 0)
            .count("current", rep)
            .count("total", n);
        let text = match self.phase {
            IsokineticPhase::Ready => vec![Phrase::new("get-ready")],
            IsokineticPhase::Out => vec![Phrase::new("isokinetic-push-out"), progress],
            IsokineticPhase::Back if self.config.both_directions && !self.passive_return => {
                vec![Phrase::new("isokinetic-pull-back"), progress]
            }
            IsokineticPhase::Back => vec![
                Phrase::new("isokinetic-relax")
                    .count("current", rep)
                    .count("total", n),
            ],
            IsokineticPhase::Rest => vec![super::rest_seconds(
                self.config.rest_time - (self.time - self.phase_start),
            )],
            IsokineticPhase::Done => vec![
                Phrase::new("done-of")
                    .count("done", self.completed)
                    .count("total", n),
            ],
        };
        Scene {
            items,
            text,
            camera: CameraPreset::Top,
        }
    }
}

impl crate::game::Game for IsokineticExercise {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Isokinetic
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(IsokineticExercise::step(self, hand, events))
    }

    fn scene(&self, hand: &HandState) -> Scene {
        IsokineticExercise::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        IsokineticExercise::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        IsokineticExercise::progress(self)
    }

    fn resting(&self) -> bool {
        matches!(self.phase(), IsokineticPhase::Rest | IsokineticPhase::Ready)
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(IsokineticExercise::patient_aim(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_moves_at_the_speed_only_while_pushed() {
        let config = IsokineticConfig {
            repetitions: 1,
            distance: 0.05,
            speed: 0.05,
            rest_time: 0.0,
            ..IsokineticConfig::default()
        };
        let mut ex = IsokineticExercise::new(config).unwrap();
        let mut events = Vec::new();
        let mut hand = HandState {
            force: [0.0, 1.5, 0.0],
            ..HandState::default()
        };
        // The get-ready time, then 0.5 s under the threshold: no motion.
        for _ in 0..2001 {
            ex.step(&HandState::default(), &mut events);
        }
        assert_eq!(ex.phase(), IsokineticPhase::Out);
        for _ in 0..500 {
            ex.step(&hand, &mut events);
        }
        assert_eq!(ex.ramp().0, 0.0);
        // Above it: 0.05 m at 0.05 m/s takes 1 s.
        hand.force = [0.0, 3.0, 0.0];
        for _ in 0..999 {
            ex.step(&hand, &mut events);
            assert!(ex.ramp().1 == 0.05 || ex.phase() == IsokineticPhase::Back);
        }
        assert_eq!(ex.phase(), IsokineticPhase::Out);
        ex.step(&hand, &mut events);
        ex.step(&hand, &mut events);
        assert_eq!(ex.phase(), IsokineticPhase::Back);
        // Pushing outward on the way back does nothing; pulling brings it home.
        for _ in 0..300 {
            ex.step(&hand, &mut events);
        }
        assert_eq!(ex.phase(), IsokineticPhase::Back);
        hand.force = [0.0, -3.0, 0.0];
        for _ in 0..1100 {
            ex.step(&hand, &mut events);
        }
        assert!(ex.is_done());
        assert_eq!(ex.completed(), 1);
        let fraction = events.iter().find_map(|e| match &e.kind {
            EventKind::Measurement { what, value, .. } if what == "moving_fraction_out" => {
                Some(*value)
            }
            _ => None,
        });
        // 1 s of 1.5 s moving.
        assert!(
            (fraction.unwrap() - 1000.0 / 1501.0).abs() < 0.01,
            "{fraction:?}"
        );
    }

    #[test]
    fn a_stroke_that_cannot_be_finished_in_time_is_refused() {
        let e = IsokineticExercise::new(IsokineticConfig {
            distance: 0.4,
            speed: 0.005,
            stroke_timeout: 10.0,
            ..IsokineticConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "stroke_timeout");
    }
}
