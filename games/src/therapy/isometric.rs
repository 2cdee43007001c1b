//! Isometric exercise: contraction without motion. The handle is held where the hand was at the
//! start (S = I, constant x_d, high K_d); the patient pushes along a direction and fills a force
//! bar to a target force, holds it, rests, and again.

use super::{
    HicRenderer, ImpedanceConfig, LineFrame, READY_TIME, V3, force_bar, hand_item, unit_direction,
};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Phrase, Scene};
use rehab_physics::{AxisMode, AxisReference, HapticFrame};
use serde::{Deserialize, Serialize};

/// Parameters of the isometric exercise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsometricConfig {
    /// Direction to push in (any length; normalised). Default +y (forward, "N").
    pub direction: [f64; 3],
    /// Target force along the direction, N (0.5–100). Default 5 N (GAP; under the planar
    /// profile's 15 N force halt).
    pub target_force: f64,
    /// Holding counts from this fraction of the target (0.3–1). Default 0.8.
    pub hold_fraction: f64,
    /// Time to hold per contraction, s (1–60). Default 5 s (GAP).
    pub hold_time: f64,
    /// Rest between contractions, s (0–300). Default 5 s (GAP).
    pub rest_time: f64,
    /// Time allowed for one contraction, s (2–300); after it the repetition counts as not held.
    /// Default 20 s.
    pub contraction_timeout: f64,
    /// Contractions (1–50). Default 5.
    pub repetitions: u32,
    /// The law; default K_d = 20 000 N/m along the direction.
    pub impedance: ImpedanceConfig,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for IsometricConfig {
    fn default() -> Self {
        Self {
            direction: [0.0, 1.0, 0.0],
            target_force: 5.0,
            hold_fraction: 0.8,
            hold_time: 5.0,
            rest_time: 5.0,
            contraction_timeout: 20.0,
            repetitions: 5,
            impedance: ImpedanceConfig::with_stiffness(20_000.0),
            dt: 0.001,
        }
    }
}

const GAME: &str = "isometric";

impl IsometricConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        unit_direction(GAME, self.direction)?;
        range("target_force", self.target_force, 0.5, 100.0)?;
        range("hold_fraction", self.hold_fraction, 0.3, 1.0)?;
        range("hold_time", self.hold_time, 1.0, 60.0)?;
        range("rest_time", self.rest_time, 0.0, 300.0)?;
        range("contraction_timeout", self.contraction_timeout, 2.0, 300.0)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        if self.contraction_timeout < self.hold_time {
            return Err(ConfigError {
                game: GAME,
                field: "contraction_timeout",
                value: self.contraction_timeout.to_string(),
                message: format!("shorter than hold_time = {}", self.hold_time),
            });
        }
        self.impedance.validate(GAME)
    }
}

/// Where the exercise is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IsometricPhase {
    /// Before the first contraction.
    Ready,
    /// Push and hold.
    Contract,
    /// Between contractions.
    Rest,
    /// Over.
    Done,
}

impl IsometricPhase {
    fn name(self) -> &'static str {
        match self {
            Self::Ready => "ready",
            Self::Contract => "contract",
            Self::Rest => "rest",
            Self::Done => "done",
        }
    }
}

/// The isometric exercise.
#[derive(Debug, Clone, PartialEq)]
pub struct IsometricExercise {
    config: IsometricConfig,
    direction: [f64; 3],
    law: HicRenderer,
    anchor: [f64; 3],
    time: f64,
    phase: IsometricPhase,
    phase_start: f64,
    repetition: u32,
    held: f64,
    held_reps: u32,
    peak: f64,
    force: f64,
    holding: bool,
}

impl IsometricExercise {
    /// Validates the configuration. The handle is held where the hand is at the first step.
    pub fn new(config: IsometricConfig) -> Result<Self, ConfigError> {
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
            anchor: [0.0; 3],
            time: 0.0,
            phase: IsometricPhase::Ready,
            phase_start: 0.0,
            repetition: 0,
            held: 0.0,
            held_reps: 0,
            peak: 0.0,
            force: 0.0,
            holding: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &IsometricConfig {
        &self.config
    }

    /// The phase.
    pub fn phase(&self) -> IsometricPhase {
        self.phase
    }

    /// Where the handle is held, m (set at the first step).
    pub fn anchor(&self) -> [f64; 3] {
        self.anchor
    }

    /// Contractions held for the whole hold time.
    pub fn held_repetitions(&self) -> u32 {
        self.held_reps
    }

    /// Contractions finished (held or timed out).
    pub fn repetitions_done(&self) -> u32 {
        self.repetition
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        self.phase == IsometricPhase::Done
    }

    /// The force along the direction at the last step, N.
    pub fn force(&self) -> f64 {
        self.force
    }

    fn enter(&mut self, phase: IsometricPhase, events: &mut Vec<GameEvent>) {
        events.push(GameEvent::phase_changed(
            self.time,
            phase.name(),
            self.time - self.phase_start,
        ));
        self.phase = phase;
        self.phase_start = self.time;
    }

    /// One haptic step.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let dt = self.config.dt;
        if self.time == 0.0 {
            self.anchor = self.law.first_tick(hand, events);
        }
        self.time += dt;
        self.force = V3::from(hand.force).dot(&V3::from(self.direction));
        let in_phase = self.time - self.phase_start;
        match self.phase {
            IsometricPhase::Ready if in_phase >= READY_TIME => {
                // Held from here on: where the hand settled.
                self.anchor = hand.position;
                self.law.re_anchor(self.anchor);
                self.begin_contraction(events);
            }
            IsometricPhase::Rest if in_phase >= self.config.rest_time => {
                self.begin_contraction(events);
            }
            IsometricPhase::Contract => {
                let threshold = self.config.hold_fraction * self.config.target_force;
                let holding = self.force >= threshold;
                if holding != self.holding {
                    self.holding = holding;
                    events.push(GameEvent {
                        time: self.time,
                        kind: EventKind::Feedback {
                            cue: if holding { "hold" } else { "push_harder" }.into(),
                        },
                    });
                }
                if holding {
                    self.held += dt;
                }
                self.peak = self.peak.max(self.force);
                if self.held >= self.config.hold_time || in_phase >= self.config.contraction_timeout
                {
                    self.end_contraction(events);
                }
            }
            _ => {}
        }
        self.law
            .step(hand, AxisMode::Position, AxisReference::default(), 0.0)
    }

    fn begin_contraction(&mut self, events: &mut Vec<GameEvent>) {
        self.held = 0.0;
        self.peak = 0.0;
        self.holding = false;
        self.enter(IsometricPhase::Contract, events);
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::TargetShown {
                reach: self.repetition as usize,
                direction: "push".into(),
            },
        });
    }

    fn end_contraction(&mut self, events: &mut Vec<GameEvent>) {
        let held = self.held >= self.config.hold_time;
        let duration = self.time - self.phase_start;
        events.push(GameEvent {
            time: self.time,
            kind: if held {
                EventKind::TargetReached {
                    reach: self.repetition as usize,
                    duration,
                }
            } else {
                EventKind::ReachTimedOut {
                    reach: self.repetition as usize,
                }
            },
        });
        events.push(GameEvent::measurement(
            self.time,
            "peak_force",
            self.peak,
            "N",
        ));
        events.push(GameEvent::measurement(
            self.time,
            "held_time",
            self.held,
            "s",
        ));
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Score {
                what: "isometric_hold".into(),
                score: (self.held / self.config.hold_time).min(1.0),
            },
        });
        if held {
            self.held_reps += 1;
        }
        self.repetition += 1;
        if self.repetition >= self.config.repetitions {
            self.enter(IsometricPhase::Done, events);
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Completed {
                    reached: self.held_reps as usize,
                    total: self.config.repetitions as usize,
                },
            });
        } else {
            self.enter(IsometricPhase::Rest, events);
        }
    }

    /// Where a virtual patient playing this should aim: 5 cm beyond the handle while contracting
    /// (so it pushes with its strength), at the handle otherwise.
    pub fn patient_aim(&self) -> [f64; 3] {
        if self.phase == IsometricPhase::Contract {
            <[f64; 3]>::from(V3::from(self.anchor) + V3::from(self.direction) * (0.05))
        } else {
            self.anchor
        }
    }

    /// (done, total) for the patient view.
    pub fn progress(&self) -> (usize, usize) {
        (self.repetition as usize, self.config.repetitions as usize)
    }

    /// What to draw: the handle, the hand, a force bar with the target line.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let fraction = self.force / self.config.target_force;
        let base = [self.anchor[0] + 0.08, self.anchor[1] - 0.05, self.anchor[2]];
        let mut items =
            force_bar(base, fraction, 0.1, fraction >= self.config.hold_fraction).to_vec();
        items.push(super::segment(
            "push_direction".into(),
            self.anchor,
            <[f64; 3]>::from(V3::from(self.anchor) + V3::from(self.direction) * (0.04)),
            0.004,
            crate::scene::Colour::TARGET,
        ));
        items.push(hand_item(hand));
        let n = self.config.repetitions;
        let text = match self.phase {
            IsometricPhase::Ready => vec![Phrase::new("isometric-ready")],
            IsometricPhase::Contract => vec![
                Phrase::new("isometric-push"),
                Phrase::new("isometric-progress")
                    .number("force", self.force.max(0.0), 1)
                    .number("target", self.config.target_force, 0)
                    .number("held", self.held, 1)
                    .number("hold", self.config.hold_time, 0),
            ],
            IsometricPhase::Rest => vec![super::rest_seconds(
                self.config.rest_time - (self.time - self.phase_start),
            )],
            IsometricPhase::Done => vec![
                Phrase::new("isometric-done")
                    .count("held", self.held_reps)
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

impl crate::game::Game for IsometricExercise {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Isometric
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(IsometricExercise::step(self, hand, events))
    }

    fn scene(&self, hand: &HandState) -> Scene {
        IsometricExercise::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        IsometricExercise::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        IsometricExercise::progress(self)
    }

    fn resting(&self) -> bool {
        matches!(self.phase(), IsometricPhase::Ready | IsometricPhase::Rest)
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(IsometricExercise::patient_aim(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hand(force: f64) -> HandState {
        HandState {
            position: [0.0, 0.1, 0.0],
            velocity: [0.0; 3],
            force: [0.0, force, 0.0],
        }
    }

    #[test]
    fn holds_count_only_above_the_fraction_and_the_handle_stays_put() {
        let config = IsometricConfig {
            repetitions: 2,
            hold_time: 1.0,
            rest_time: 0.5,
            contraction_timeout: 3.0,
            ..IsometricConfig::default()
        };
        let mut ex = IsometricExercise::new(config).unwrap();
        let mut events = Vec::new();
        let mut max_offset: f64 = 0.0;
        // Ready 2 s, then 1.2 s at 4.5 N (≥ 4 N: held), rest, then 3 s at 3 N (not held).
        let mut t: f64 = 0.0;
        while !ex.is_done() && t < 20.0 {
            let f = if ex.repetitions_done() == 0 { 4.5 } else { 3.0 };
            let frame = ex.step(&hand(f), &mut events);
            max_offset = max_offset.max((frame.proxy_position[1] - 0.1).abs());
            t += 0.001;
        }
        assert!(ex.is_done());
        assert_eq!(ex.held_repetitions(), 1);
        // K_d = 20 000 N/m: 4.5 N moves the setpoint 0.225 mm.
        assert!(max_offset < 3e-4, "{max_offset}");
        assert!(events.iter().any(|e| matches!(
            &e.kind,
            EventKind::Completed {
                reached: 1,
                total: 2
            }
        )));
        let peaks: Vec<f64> = events
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Measurement { what, value, .. } if what == "peak_force" => Some(*value),
                _ => None,
            })
            .collect();
        assert_eq!(peaks, vec![4.5, 3.0]);
        // Second contraction timed out after 3 s of contraction.
        assert!((t - (2.0 + 1.0 + 0.5 + 3.0)).abs() < 0.01, "{t}");
    }

    #[test]
    fn bad_values_are_refused_by_name() {
        for (c, field) in [
            (
                IsometricConfig {
                    target_force: 0.0,
                    ..IsometricConfig::default()
                },
                "target_force",
            ),
            (
                IsometricConfig {
                    hold_time: 30.0,
                    contraction_timeout: 10.0,
                    ..IsometricConfig::default()
                },
                "contraction_timeout",
            ),
            (
                IsometricConfig {
                    direction: [0.0; 3],
                    ..IsometricConfig::default()
                },
                "direction",
            ),
        ] {
            let e = IsometricExercise::new(c).unwrap_err();
            assert_eq!(e.field, field, "{e}");
        }
    }
}
