//! The circle-drawing assessment (004 L1190; spec `games-and-exercises.md`): a counter-clockwise
//! circle of radius 0.075 m in the horizontal plane, starting at 3 o'clock, 5 repetitions, no
//! assistance; the target circle and the hand cursor are shown. Left-side play mirrors x (start at
//! 9 o'clock, clockwise). A repetition is one full turn of the hand about the centre.

use crate::clock::{ConfigError, HandState, Side};
use crate::event::{EventKind, GameEvent};
use crate::scene::{Colour, Material, Phrase, Scene, SceneItem, Shape};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Configuration of the circle assessment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CircleConfig {
    /// Radius, m (0.02–0.3). Default 0.075 m (004).
    pub radius: f64,
    /// Repetitions (1–50). Default 5.
    pub repetitions: u32,
    /// Centre, m.
    pub centre: [f64; 3],
    /// Which arm.
    pub side: Side,
    /// Time allowed per repetition, s (1–120). Default 30 s (GAP).
    pub repetition_timeout: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for CircleConfig {
    fn default() -> Self {
        Self {
            radius: 0.075,
            repetitions: 5,
            centre: [0.0; 3],
            side: Side::Right,
            repetition_timeout: 30.0,
            dt: 0.001,
        }
    }
}

impl CircleConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range("circle", field, value, lo, hi);
        range("radius", self.radius, 0.02, 0.3)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("repetition_timeout", self.repetition_timeout, 1.0, 120.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        for c in self.centre {
            range("centre", c, -1.0, 1.0)?;
        }
        Ok(())
    }

    /// The start point (3 o'clock, or 9 o'clock for the left arm), m.
    pub fn start(&self) -> [f64; 3] {
        let mirror = if self.side == Side::Left { -1.0 } else { 1.0 };
        [
            self.centre[0] + mirror * self.radius,
            self.centre[1],
            self.centre[2],
        ]
    }
}

/// The assessment's state.
#[derive(Debug, Clone)]
pub struct CircleAssessment {
    config: CircleConfig,
    time: f64,
    repetition: u32,
    repetition_started: f64,
    last_angle: Option<f64>,
    progress: f64,
    radial_error_sum: f64,
    samples: u64,
    /// Mean radial error |r − R| of each finished repetition, m.
    pub radial_errors: Vec<f64>,
    done: bool,
}

impl CircleAssessment {
    /// A new assessment.
    pub fn new(config: CircleConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let n = config.repetitions as usize;
        Ok(Self {
            config,
            time: 0.0,
            repetition: 0,
            repetition_started: 0.0,
            last_angle: None,
            progress: 0.0,
            radial_error_sum: 0.0,
            samples: 0,
            radial_errors: Vec::with_capacity(n),
            done: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CircleConfig {
        &self.config
    }

    /// Whether all repetitions are done (or timed out).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Repetitions completed.
    pub fn completed(&self) -> usize {
        self.radial_errors.len()
    }

    /// One step; no assistance, so no force. Events go to `events`.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) {
        if self.done {
            return;
        }
        if self.time == 0.0 && self.repetition == 0 && self.last_angle.is_none() {
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::TargetShown {
                    reach: 0,
                    direction: "circle".into(),
                },
            });
        }
        let c = self.config.centre;
        let (dx, dy) = (hand.position[0] - c[0], hand.position[1] - c[1]);
        // Counter-clockwise for the right arm, clockwise (mirrored) for the left.
        let mirror = if self.config.side == Side::Left {
            -1.0
        } else {
            1.0
        };
        let angle = dy.atan2(mirror * dx);
        if let Some(last) = self.last_angle {
            let mut d = angle - last;
            if d > TAU / 2.0 {
                d -= TAU;
            } else if d < -TAU / 2.0 {
                d += TAU;
            }
            self.progress += d;
        }
        self.last_angle = Some(angle);
        self.radial_error_sum += ((dx * dx + dy * dy).sqrt() - self.config.radius).abs();
        self.samples += 1;
        let elapsed = self.time - self.repetition_started;
        if self.progress >= TAU {
            self.progress -= TAU;
            self.radial_errors
                .push(self.radial_error_sum / self.samples as f64);
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetReached {
                    reach: self.repetition as usize,
                    duration: elapsed,
                },
            });
            self.next_repetition(events);
        } else if elapsed >= self.config.repetition_timeout {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::ReachTimedOut {
                    reach: self.repetition as usize,
                },
            });
            self.progress = 0.0;
            self.next_repetition(events);
        }
        self.time += self.config.dt;
    }

    fn next_repetition(&mut self, events: &mut Vec<GameEvent>) {
        self.repetition += 1;
        self.repetition_started = self.time;
        self.radial_error_sum = 0.0;
        self.samples = 0;
        if self.repetition >= self.config.repetitions {
            self.done = true;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Completed {
                    reached: self.radial_errors.len(),
                    total: self.config.repetitions as usize,
                },
            });
        } else {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetShown {
                    reach: self.repetition as usize,
                    direction: "circle".into(),
                },
            });
        }
    }

    /// The target circle (as 64 segments), the start mark and the cursor.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let c = self.config.centre;
        let r = self.config.radius;
        let mut items: Vec<SceneItem> = (0..64)
            .map(|k| {
                let (a0, a1) = (TAU * k as f64 / 64.0, TAU * (k + 1) as f64 / 64.0);
                let p = |a: f64| [c[0] + r * a.cos(), c[1] + r * a.sin(), c[2]];
                SceneItem {
                    name: format!("circle_{k}"),
                    shape: Shape::Segment {
                        from: p(a0),
                        to: p(a1),
                        width: 0.004,
                    },
                    position: p(a0),
                    colour: Colour::PATH_PENDING,
                    material: Default::default(),
                }
            })
            .collect();
        items.push(SceneItem {
            name: "start".into(),
            shape: Shape::Sphere { radius: 0.008 },
            position: self.config.start(),
            colour: Colour::TARGET,
            material: Material::PLASTIC,
        });
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere { radius: 0.008 },
            position: hand.position,
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let text = vec![
            Phrase::new("circle-draw")
                .count(
                    "current",
                    (self.completed() + 1).min(self.config.repetitions as usize),
                )
                .count("total", self.config.repetitions),
        ];
        Scene {
            items,
            text,
            camera: crate::scene::CameraPreset::Top,
        }
    }
}

impl crate::game::Game for CircleAssessment {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Circle
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        CircleAssessment::step(self, hand, events);
        crate::game::GameOutput::default()
    }

    fn scene(&self, hand: &HandState) -> Scene {
        CircleAssessment::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        CircleAssessment::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        (self.completed(), self.config().repetitions as usize)
    }

    /// A point a quarter turn ahead of the hand on the circle.
    fn patient_aim(&self, hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        let c = self.config();
        let dx = hand.position[0] - c.centre[0];
        let dy = hand.position[1] - c.centre[1];
        let mirror = if c.side == Side::Left { -1.0 } else { 1.0 };
        let a = dy.atan2(mirror * dx) + 0.6;
        Some([
            c.centre[0] + mirror * c.radius * a.cos(),
            c.centre[1] + c.radius * a.sin(),
            c.centre[2],
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        config: CircleConfig,
        path: impl Fn(f64) -> [f64; 3],
        seconds: f64,
    ) -> (CircleAssessment, Vec<GameEvent>) {
        let mut game = CircleAssessment::new(config).unwrap();
        let mut events = Vec::new();
        let mut t = 0.0;
        while !game.is_done() && t < seconds {
            game.step(
                &HandState {
                    position: path(t),
                    velocity: [0.0; 3],
                    force: [0.0; 3],
                },
                &mut events,
            );
            t += 0.001;
        }
        (game, events)
    }

    #[test]
    fn five_counter_clockwise_turns_complete_it() {
        // 4 s per turn, on the circle, from 3 o'clock.
        let (game, events) = run(
            CircleConfig::default(),
            |t| {
                let a = TAU * t / 4.0;
                [0.075 * a.cos(), 0.075 * a.sin(), 0.0]
            },
            30.0,
        );
        assert!(game.is_done());
        assert_eq!(game.completed(), 5);
        assert!(game.radial_errors.iter().all(|e| *e < 1e-9));
        assert!(matches!(
            events.last().unwrap().kind,
            EventKind::Completed {
                reached: 5,
                total: 5
            }
        ));
    }

    #[test]
    fn clockwise_does_not_count_and_left_arm_mirrors() {
        let (game, _) = run(
            CircleConfig {
                repetition_timeout: 5.0,
                ..CircleConfig::default()
            },
            |t| {
                let a = -TAU * t / 4.0;
                [0.075 * a.cos(), 0.075 * a.sin(), 0.0]
            },
            40.0,
        );
        assert_eq!(
            game.completed(),
            0,
            "clockwise turns are not the task for the right arm"
        );
        let left = CircleConfig {
            side: Side::Left,
            ..CircleConfig::default()
        };
        assert!((left.start()[0] + 0.075).abs() < 1e-12);
        let (game, _) = run(
            left,
            |t| {
                let a = std::f64::consts::PI - TAU * t / 4.0;
                [0.075 * a.cos(), 0.075 * a.sin(), 0.0]
            },
            30.0,
        );
        assert_eq!(
            game.completed(),
            5,
            "the left arm draws it mirrored (clockwise from 9 o'clock)"
        );
    }

    #[test]
    fn radial_error_and_bad_config() {
        let (game, _) = run(
            CircleConfig {
                repetitions: 1,
                ..CircleConfig::default()
            },
            |t| {
                let a = TAU * t / 4.0;
                [0.085 * a.cos(), 0.085 * a.sin(), 0.0]
            },
            10.0,
        );
        assert!((game.radial_errors[0] - 0.01).abs() < 1e-9);
        let e = CircleAssessment::new(CircleConfig {
            radius: -1.0,
            ..CircleConfig::default()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("radius = -1"), "{e}");
    }
}
