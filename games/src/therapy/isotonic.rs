//! Isotonic (resistive) exercise: work against a constant load. Along the line the law is an
//! admittance (S = 0) with a constant F_d against the outward motion (002's 5 N case), between
//! hard ends at the start and at the stroke's length; across it the hand is held on the line.

use super::{
    HicRenderer, ImpedanceConfig, LineFrame, READY_TIME, StrokeMeasure, V3, hand_item, segment,
    unit_direction,
};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use rehab_physics::{AxisMode, AxisReference, HapticFrame};
use serde::{Deserialize, Serialize};

/// Parameters of the isotonic exercise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsotonicConfig {
    /// Direction of the outward stroke (normalised). Default +y (forward).
    pub direction: [f64; 3],
    /// Length of a stroke, m (0.02–0.4). Default 0.12 m.
    pub distance: f64,
    /// The constant load against the outward motion, N (0.5–50). Default 5 N (002).
    pub load: f64,
    /// Repetitions, each out to the end and back to the start (1–50). Default 8.
    pub repetitions: u32,
    /// Time allowed for one repetition, s (2–600). Default 30 s.
    pub repetition_timeout: f64,
    /// The law; default M_d = 1 kg, K_d unused along the line (force mode).
    pub impedance: ImpedanceConfig,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for IsotonicConfig {
    fn default() -> Self {
        Self {
            direction: [0.0, 1.0, 0.0],
            distance: 0.12,
            load: 5.0,
            repetitions: 8,
            repetition_timeout: 30.0,
            impedance: ImpedanceConfig::with_stiffness(0.0),
            dt: 0.001,
        }
    }
}

const GAME: &str = "isotonic";
/// Fraction of the stroke that counts as at its end (and, from the start, as back).
const END_FRACTION: f64 = 0.95;

impl IsotonicConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        unit_direction(GAME, self.direction)?;
        range("distance", self.distance, 0.02, 0.4)?;
        range("load", self.load, 0.5, 50.0)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("repetition_timeout", self.repetition_timeout, 2.0, 600.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        self.impedance.validate(GAME)
    }
}

/// The isotonic exercise.
#[derive(Debug, Clone, PartialEq)]
pub struct IsotonicExercise {
    config: IsotonicConfig,
    direction: [f64; 3],
    law: HicRenderer,
    start: [f64; 3],
    time: f64,
    repetition_start: f64,
    repetition: u32,
    completed: u32,
    outward: bool,
    stroke: StrokeMeasure,
    along: f64,
    done: bool,
    started: bool,
}

impl IsotonicExercise {
    /// Validates the configuration. The line starts where the hand is at the first step.
    pub fn new(config: IsotonicConfig) -> Result<Self, ConfigError> {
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
            time: 0.0,
            repetition_start: 0.0,
            repetition: 0,
            completed: 0,
            outward: true,
            stroke: StrokeMeasure::default(),
            along: 0.0,
            done: false,
            started: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &IsotonicConfig {
        &self.config
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Whether it is still in its get-ready time.
    pub fn getting_ready(&self) -> bool {
        !self.started && !self.done
    }

    /// Repetitions finished within their time.
    pub fn completed(&self) -> u32 {
        self.completed
    }

    /// The law's position along the line, m.
    pub fn position_along(&self) -> f64 {
        self.along
    }

    /// One haptic step.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let dt = self.config.dt;
        if self.time == 0.0 {
            self.start = self.law.first_tick(hand, events);
        }
        self.time += dt;
        if !self.started {
            if self.time >= READY_TIME {
                // The line starts where the hand settled.
                self.started = true;
                self.start = hand.position;
                self.law.re_anchor(self.start);
                self.repetition_start = self.time;
                self.show_target(events);
            }
            // Getting ready (and the tick it ends): held where it is.
            return self
                .law
                .step(hand, AxisMode::Position, AxisReference::default(), 0.0);
        }
        let law = &mut self.law;
        if self.done {
            // Over: hold where it is.
            let here = law.along();
            return law.step(
                hand,
                AxisMode::Position,
                AxisReference {
                    position: here,
                    ..AxisReference::default()
                },
                0.0,
            );
        }
        let frame = law.step(
            hand,
            AxisMode::Force,
            AxisReference::default(),
            -self.config.load,
        );
        // Hard ends of travel.
        let along = law.along();
        if along < 0.0 {
            law.stop_along_at(0.0);
        } else if along > self.config.distance {
            law.stop_along_at(self.config.distance);
        }
        self.along = law.along();
        let force = V3::from(hand.force).dot(&V3::from(self.direction));
        self.stroke.add(force, self.outward);
        if self.outward && self.along >= END_FRACTION * self.config.distance {
            self.outward = false;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetReached {
                    reach: self.repetition as usize,
                    duration: self.time - self.repetition_start,
                },
            });
            events.push(GameEvent::measurement(
                self.time,
                "mean_force_out",
                self.stroke.mean_force(),
                "N",
            ));
        } else if !self.outward && self.along <= (1.0 - END_FRACTION) * self.config.distance {
            self.completed += 1;
            self.next_repetition(events);
        } else if self.time - self.repetition_start >= self.config.repetition_timeout {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::ReachTimedOut {
                    reach: self.repetition as usize,
                },
            });
            self.next_repetition(events);
        }
        frame
    }

    fn show_target(&mut self, events: &mut Vec<GameEvent>) {
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::TargetShown {
                reach: self.repetition as usize,
                direction: "out".into(),
            },
        });
    }

    fn next_repetition(&mut self, events: &mut Vec<GameEvent>) {
        self.repetition += 1;
        self.outward = true;
        self.stroke = StrokeMeasure::default();
        self.repetition_start = self.time;
        if self.repetition >= self.config.repetitions {
            self.done = true;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Completed {
                    reached: self.completed as usize,
                    total: self.config.repetitions as usize,
                },
            });
        } else {
            self.show_target(events);
        }
    }

    /// Where a virtual patient should aim: beyond the end going out, at the start coming back.
    pub fn patient_aim(&self) -> [f64; 3] {
        if self.outward && !self.done && self.started {
            <[f64; 3]>::from(
                V3::from(self.start) + V3::from(self.direction) * (self.config.distance + 0.05),
            )
        } else {
            self.start
        }
    }

    /// (done, total) for the patient view.
    pub fn progress(&self) -> (usize, usize) {
        (self.repetition as usize, self.config.repetitions as usize)
    }

    /// What to draw: the line, the end to reach, the hand.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let end = <[f64; 3]>::from(
            V3::from(self.start) + V3::from(self.direction) * (self.config.distance),
        );
        let items = vec![
            segment("line".into(), self.start, end, 0.004, Colour::PATH_PENDING),
            SceneItem {
                name: "goal".into(),
                shape: Shape::Sphere { radius: 0.012 },
                position: if self.outward { end } else { self.start },
                colour: Colour::TARGET,
                material: Material::PLASTIC,
            },
            hand_item(hand),
        ];
        let n = self.config.repetitions;
        let text = if self.done {
            vec![
                Phrase::new("done-of")
                    .count("done", self.completed)
                    .count("total", n),
            ]
        } else if !self.started {
            vec![Phrase::new("get-ready")]
        } else {
            vec![
                Phrase::new(if self.outward {
                    "isotonic-push-out"
                } else {
                    "isotonic-come-back"
                })
                .number("load", self.config.load, 0)
                .count("current", self.repetition + 1)
                .count("total", n),
            ]
        };
        Scene {
            items,
            text,
            camera: CameraPreset::Top,
        }
    }
}

impl crate::game::Game for IsotonicExercise {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Isotonic
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(IsotonicExercise::step(self, hand, events))
    }

    fn scene(&self, hand: &HandState) -> Scene {
        IsotonicExercise::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        IsotonicExercise::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        IsotonicExercise::progress(self)
    }

    fn resting(&self) -> bool {
        self.getting_ready()
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(IsotonicExercise::patient_aim(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_load_resists_and_the_ends_hold() {
        let mut ex = IsotonicExercise::new(IsotonicConfig {
            repetitions: 1,
            load: 5.0,
            ..IsotonicConfig::default()
        })
        .unwrap();
        let mut events = Vec::new();
        let mut hand = HandState {
            force: [0.0, 4.0, 0.0],
            ..HandState::default()
        };
        // Pushing less than the load: stays at the start.
        for _ in 0..1000 {
            ex.step(&hand, &mut events);
        }
        assert_eq!(ex.position_along(), 0.0);
        // More than the load: moves out and stops at the end.
        hand.force = [0.0, 7.0, 0.0];
        for _ in 0..5000 {
            ex.step(&hand, &mut events);
        }
        assert_eq!(ex.position_along(), 0.12);
        // Relaxing: the load brings it back, which completes the repetition.
        hand.force = [0.0; 3];
        for _ in 0..5000 {
            ex.step(&hand, &mut events);
        }
        assert!(ex.is_done(), "{}", ex.position_along());
        assert_eq!(ex.completed(), 1);
    }
}
