//! Learning mode (teach-by-showing, ELISE 000 §4; NeReBot 001): the device is transparent (no
//! proxy: the device's own admittance only), the therapist moves the patient's limb and marks a
//! via point at each place the path should pass (a button on screen, a key, or a device input);
//! the first point marked is the rest position. Finishing gives the points for a
//! [`super::PathExerciseConfig`].

use super::{V3, segment};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Phrase, Scene, SceneItem, Shape};
use serde::{Deserialize, Serialize};

/// Parameters of a teaching session.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeachConfig {
    /// Most via points (2–50). Default 20.
    pub max_points: u32,
    /// A point closer than this to the previous one is refused, m (0.001–0.1). Default 0.01 m.
    pub min_spacing: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for TeachConfig {
    fn default() -> Self {
        Self {
            max_points: 20,
            min_spacing: 0.01,
            dt: 0.001,
        }
    }
}

const GAME: &str = "teach";

impl TeachConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("max_points", f64::from(self.max_points), 2.0, 50.0)?;
        range("min_spacing", self.min_spacing, 0.001, 0.1)?;
        range("dt", self.dt, 1e-4, 0.01)
    }
}

/// Why a mark or the end of teaching was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TeachError {
    /// Too close to the previous point.
    #[error("via point {index} is {distance:.3} m from the previous one (at least {min} m)")]
    TooClose {
        /// The point's index.
        index: usize,
        /// Its distance to the previous one, m.
        distance: f64,
        /// The configured spacing, m.
        min: f64,
    },
    /// As many points as allowed.
    #[error("already {0} via points, the most a path may have")]
    TooMany(usize),
    /// Fewer than two points.
    #[error("a path needs at least 2 via points, {0} marked")]
    TooFew(usize),
    /// Teaching is over.
    #[error("teaching is finished")]
    Finished,
}

impl TeachError {
    /// The patient-view cue for the refusal.
    pub fn cue(&self) -> &'static str {
        match self {
            Self::TooClose { .. } => "via_point_too_close",
            Self::TooMany(_) => "too_many_via_points",
            Self::TooFew(_) => "too_few_via_points",
            Self::Finished => "teaching_finished",
        }
    }
}

/// A teaching session.
#[derive(Debug, Clone, PartialEq)]
pub struct TeachSession {
    config: TeachConfig,
    points: Vec<[f64; 3]>,
    hand: HandState,
    time: f64,
    finished: bool,
}

impl TeachSession {
    /// Validates the configuration.
    pub fn new(config: TeachConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            points: Vec::with_capacity(config.max_points as usize),
            config,
            hand: HandState::default(),
            time: 0.0,
            finished: false,
        })
    }

    /// One haptic step: remembers the hand (the device stays transparent).
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) {
        if self.time == 0.0 {
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::Feedback {
                    cue: "teach_move_the_limb".into(),
                },
            });
        }
        self.hand = *hand;
        self.time += self.config.dt;
    }

    /// Marks a via point where the hand is now.
    pub fn mark(&mut self, events: &mut Vec<GameEvent>) -> Result<usize, TeachError> {
        if self.finished {
            return Err(TeachError::Finished);
        }
        let index = self.points.len();
        if index >= self.config.max_points as usize {
            return Err(TeachError::TooMany(index));
        }
        let p = self.hand.position;
        if let Some(last) = self.points.last() {
            let distance = (V3::from(p) - V3::from(*last)).norm();
            if distance < self.config.min_spacing {
                return Err(TeachError::TooClose {
                    index,
                    distance,
                    min: self.config.min_spacing,
                });
            }
        }
        self.points.push(p);
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::ViaPointMarked { index, position: p },
        });
        Ok(index)
    }

    /// Ends teaching (at least two points).
    pub fn finish(&mut self, events: &mut Vec<GameEvent>) -> Result<(), TeachError> {
        if self.finished {
            return Err(TeachError::Finished);
        }
        if self.points.len() < 2 {
            return Err(TeachError::TooFew(self.points.len()));
        }
        self.finished = true;
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Completed {
                reached: self.points.len(),
                total: self.points.len(),
            },
        });
        Ok(())
    }

    /// The points marked, m (the first is the rest position).
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Whether teaching is over.
    pub fn is_done(&self) -> bool {
        self.finished
    }

    /// (points, most points).
    pub fn progress(&self) -> (usize, usize) {
        (self.points.len(), self.config.max_points as usize)
    }

    /// What to draw: the marked points joined in order, the hand.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let mut items: Vec<SceneItem> = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| SceneItem {
                name: format!("via_point_{i}"),
                shape: Shape::Sphere { radius: 0.009 },
                position: *p,
                colour: if i == 0 { Colour::GOAL } else { Colour::TARGET },
                material: Default::default(),
            })
            .collect();
        for (i, w) in self.points.windows(2).enumerate() {
            items.push(segment(
                format!("taught_{i}"),
                w[0],
                w[1],
                0.004,
                Colour::PATH_PENDING,
            ));
        }
        items.push(super::hand_item(hand));
        let text = if self.finished {
            vec![Phrase::new("teach-done").count("points", self.points.len())]
        } else if self.points.is_empty() {
            vec![Phrase::new("teach-rest")]
        } else {
            vec![Phrase::new("teach-via").count("marked", self.points.len())]
        };
        Scene {
            items,
            text,
            camera: CameraPreset::Top,
        }
    }
}

impl crate::game::Game for TeachSession {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Teach
    }

    /// Transparent: heartbeats only, the device's own admittance.
    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        TeachSession::step(self, hand, events);
        crate::game::GameOutput::default()
    }

    fn scene(&self, hand: &HandState) -> Scene {
        TeachSession::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        TeachSession::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        TeachSession::progress(self)
    }

    fn resting(&self) -> bool {
        true
    }

    /// The therapist moves the limb.
    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        None
    }

    fn teach(&mut self, action: crate::game::TeachAction, time: f64, events: &mut Vec<GameEvent>) {
        let result = match action {
            crate::game::TeachAction::MarkViaPoint => self.mark(events).map(|_| ()),
            crate::game::TeachAction::Finish => self.finish(events),
        };
        if let Err(e) = result {
            events.push(GameEvent {
                time,
                kind: EventKind::Feedback {
                    cue: e.cue().into(),
                },
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_refuse_close_points_and_finish_needs_two() {
        let mut t = TeachSession::new(TeachConfig::default()).unwrap();
        let mut events = Vec::new();
        let at = |t: &mut TeachSession, p: [f64; 3], events: &mut Vec<GameEvent>| {
            t.step(
                &HandState {
                    position: p,
                    ..HandState::default()
                },
                events,
            );
        };
        at(&mut t, [0.0; 3], &mut events);
        assert_eq!(t.finish(&mut events), Err(TeachError::TooFew(0)));
        assert_eq!(t.mark(&mut events), Ok(0));
        at(&mut t, [0.005, 0.0, 0.0], &mut events);
        assert!(matches!(
            t.mark(&mut events),
            Err(TeachError::TooClose { index: 1, .. })
        ));
        at(&mut t, [0.05, 0.05, 0.0], &mut events);
        assert_eq!(t.mark(&mut events), Ok(1));
        assert_eq!(t.finish(&mut events), Ok(()));
        assert_eq!(t.points(), &[[0.0; 3], [0.05, 0.05, 0.0]]);
        assert_eq!(t.mark(&mut events), Err(TeachError::Finished));
        assert_eq!(
            events
                .iter()
                .filter(|e| matches!(e.kind, EventKind::ViaPointMarked { .. }))
                .count(),
            2
        );
    }
}
