//! Steering through gates with the wrist, for the wrist robot (002): a boat on a river whose
//! position across the river is one wrist angle (flexion/extension by default); gates come down
//! the river one after another and the patient steers the boat through each. The robot is
//! transparent (the device's admittance; no proxy): the game trains range and timing of one joint.
//!
//! The source gives the robot, not a game. Chosen (all fields): ten gates every 5 s, their centres
//! across ±0.25 rad (±14°, well within a stroke survivor's active wrist range) in a fixed pattern
//! whose steps are at most the amplitude, each gate 0.2 rad wide. The pace suits the wrist
//! profile's admittance (002's B_d = 2 N·m·s/rad): a healthy virtual patient there turns about
//! 0.1 rad/s against it.

use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::game::{Game, GameKind, GameOutput};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use serde::{Deserialize, Serialize};

const GAME: &str = "gates";
/// Screen metres per radian of the steering joint.
const SCREEN_M_PER_RAD: f64 = 0.6;
/// Screen metres the river moves per second.
const SCREEN_SPEED: f64 = 0.05;
/// Gates shown ahead of the boat.
const GATES_SHOWN: usize = 3;
/// Where each gate centre lies, as a fraction of the amplitude.
/// No step between neighbours is larger than the amplitude.
const PATTERN: [f64; 8] = [0.0, 1.0, 0.5, -0.5, -1.0, -0.5, 0.5, 0.0];

/// Configuration of the gates game (`game = "gates"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GatesConfig {
    /// The device axis that steers (0–2): on the wrist profile 0 is pronation/supination, 1
    /// abduction/adduction, 2 flexion/extension. Default 2.
    pub axis: usize,
    /// The gates lie within ±this of `centre`, rad (0.05–1.2). Default 0.25 rad.
    pub amplitude: f64,
    /// The steering joint's neutral angle, rad (−0.5–0.5). Default 0.
    pub centre: f64,
    /// Half a gate's opening, rad (0.02–0.4). Default 0.1 rad.
    pub gate_half_width: f64,
    /// Gates (1–100). Default 10.
    pub gates: u32,
    /// Time between gates, s (1–20). Default 5 s.
    pub interval: f64,
    /// Time before the first gate arrives, s (1–20). Default 3 s.
    pub lead_time: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for GatesConfig {
    fn default() -> Self {
        Self {
            axis: 2,
            amplitude: 0.25,
            centre: 0.0,
            gate_half_width: 0.1,
            gates: 10,
            interval: 5.0,
            lead_time: 3.0,
            dt: 0.001,
        }
    }
}

impl GatesConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("axis", self.axis as f64, 0.0, 2.0)?;
        range("amplitude", self.amplitude, 0.05, 1.2)?;
        range("centre", self.centre, -0.5, 0.5)?;
        range("gate_half_width", self.gate_half_width, 0.02, 0.4)?;
        range("gates", f64::from(self.gates), 1.0, 100.0)?;
        range("interval", self.interval, 1.0, 20.0)?;
        range("lead_time", self.lead_time, 1.0, 20.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        Ok(())
    }

    /// Gate `i`'s centre, rad.
    pub fn gate_centre(&self, i: usize) -> f64 {
        self.centre + self.amplitude * PATTERN[i % PATTERN.len()]
    }

    /// When gate `i` reaches the boat, s from the start.
    pub fn gate_time(&self, i: usize) -> f64 {
        self.lead_time + self.interval * i as f64
    }
}

/// The gates game.
#[derive(Debug, Clone)]
pub struct GatesGame {
    config: GatesConfig,
    time: f64,
    next: usize,
    passed: usize,
    angle: f64,
    /// How far from each gate's centre the boat went through it, rad.
    pub errors: Vec<f64>,
    done: bool,
}

impl GatesGame {
    /// A river of gates.
    pub fn new(config: GatesConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            angle: config.centre,
            config,
            time: 0.0,
            next: 0,
            passed: 0,
            errors: Vec::new(),
            done: false,
        })
    }

    /// Gates passed through.
    pub fn passed(&self) -> usize {
        self.passed
    }

    fn screen_x(&self, angle: f64) -> f64 {
        (angle - self.config.centre) * SCREEN_M_PER_RAD
    }
}

impl Game for GatesGame {
    fn kind(&self) -> GameKind {
        GameKind::Gates
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput {
        let c = &self.config;
        if self.time == 0.0 {
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::TargetShown {
                    reach: 0,
                    direction: "gate".into(),
                },
            });
        }
        self.time += c.dt;
        self.angle = hand.position.get(c.axis).copied().unwrap_or(0.0);
        if !self.done && self.time >= c.gate_time(self.next) {
            let error = self.angle - c.gate_centre(self.next);
            self.errors.push(error);
            let reach = self.next;
            if error.abs() <= c.gate_half_width {
                self.passed += 1;
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetReached {
                        reach,
                        duration: c.interval,
                    },
                });
            } else {
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::ReachTimedOut { reach },
                });
            }
            self.next += 1;
            if self.next >= c.gates as usize {
                self.done = true;
                let total = c.gates as usize;
                let score = self.passed as f64 / total as f64;
                events.push(GameEvent::score(self.time, GAME, score));
                events.push(GameEvent::completed(self.time, self.passed, total));
            } else {
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetShown {
                        reach: self.next,
                        direction: "gate".into(),
                    },
                });
            }
        }
        GameOutput::default()
    }

    fn scene(&self, _hand: &HandState) -> Scene {
        let c = &self.config;
        let bank = self.screen_x(c.centre + c.amplitude + 2.0 * c.gate_half_width);
        let ahead = SCREEN_SPEED * GATES_SHOWN as f64 * c.interval;
        let behind = 0.05;
        let mut items = vec![SceneItem {
            name: "river".into(),
            shape: Shape::Cuboid {
                half_extents: [bank, (ahead + behind) / 2.0, 0.002],
            },
            position: [0.0, (ahead - behind) / 2.0, -0.01],
            colour: Colour::RIVER,
            material: Default::default(),
        }];
        // Each gate: a boom from each bank to the gate's post, the opening between the posts.
        for i in self.next..(self.next + GATES_SHOWN).min(c.gates as usize) {
            let y = (c.gate_time(i) - self.time) * SCREEN_SPEED;
            let colour = if i == self.next {
                Colour::TARGET
            } else {
                Colour::INACTIVE
            };
            for (side, sign) in [("left", -1.0), ("right", 1.0)] {
                let post = self.screen_x(c.gate_centre(i) + sign * c.gate_half_width);
                items.push(SceneItem {
                    name: format!("gate_{i}_{side}"),
                    shape: Shape::Segment {
                        from: [post, y, 0.005],
                        to: [sign * bank, y, 0.005],
                        width: 0.016,
                    },
                    position: [post, y, 0.005],
                    colour,
                    material: Default::default(),
                });
            }
        }
        items.push(SceneItem {
            name: "boat".into(),
            shape: Shape::Sphere { radius: 0.02 },
            position: [self.screen_x(self.angle), 0.0, 0.01],
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let text = if self.done {
            Phrase::new("gates-done")
                .count("passed", self.passed)
                .count("total", c.gates)
        } else {
            Phrase::new("gates-steer")
        };
        Scene {
            items,
            text: vec![text],
            camera: CameraPreset::Top,
        }
    }

    fn is_done(&self) -> bool {
        self.done
    }

    fn progress(&self) -> (usize, usize) {
        (self.next, self.config.gates as usize)
    }

    /// The next gate's centre on the steering axis, the other axes at neutral (0).
    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        let c = &self.config;
        let mut aim = [0.0; 3];
        if let Some(a) = aim.get_mut(c.axis) {
            *a = c.gate_centre(self.next.min(c.gates as usize - 1));
        }
        Some(aim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn play(config: GatesConfig, steer: bool) -> GatesGame {
        let mut game = GatesGame::new(config).unwrap();
        let mut hand = HandState::default();
        let mut events = Vec::new();
        let dt = game.config.dt;
        while !game.is_done() {
            if steer {
                let aim = game.patient_aim(&hand, 0.0).unwrap()[2];
                let step = (aim - hand.position[2]).clamp(-0.5 * dt, 0.5 * dt);
                hand.position[2] += step;
            }
            game.step(&hand, &mut events);
        }
        game
    }

    #[test]
    fn steering_to_each_gate_passes_them_all_and_holding_still_passes_only_the_central_ones() {
        let c = GatesConfig::default();
        assert_eq!(play(c.clone(), true).passed(), c.gates as usize);
        let still = play(c.clone(), false);
        let central = (0..c.gates as usize)
            .filter(|i| (c.gate_centre(*i) - c.centre).abs() <= c.gate_half_width)
            .count();
        assert_eq!(still.passed(), central);
        assert!(central < c.gates as usize);
    }

    #[test]
    fn an_axis_the_hand_does_not_have_is_refused() {
        let e = GatesConfig {
            axis: 3,
            ..GatesConfig::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "axis");
    }
}
