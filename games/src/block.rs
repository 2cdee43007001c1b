//! Pushing a block to a mark, for the one-axis bedside robot (003 §1.2.2: its lower-limb
//! precursor had "pushing a block"; spec `games-and-exercises.md`). The block is a dynamic object
//! of the haptic world resting on a floor: the patient feels its mass and its friction through the
//! coupling, and its face as a contact plane the device renders. Each repetition pushes it from its
//! start to the mark along +x (knee extension on the bedside robot); once it rests there the
//! patient brings the leg back, and the block returns to its start in front of the foot.
//!
//! The source names the game only. Chosen (all fields): a 2 kg block with friction 0.4 (about
//! 8 N to keep it sliding, well under a therapist's 44–67 N push of 003), a mark 0.10 m on, within
//! 1 cm, five repetitions of at most 30 s. A push that leaves the block past the mark ends the
//! repetition as missed and says so ("too_far").

use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::game::{Game, GameKind, GameOutput};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use crate::world::{ProxySetup, first_axis_handle, proxy_world, world_error};
use rehab_physics::haptic_world::{BodyId, HapticWorld, ObjectSpec, ObstacleShape};
use serde::{Deserialize, Serialize};

const GAME: &str = "block";
/// Half extents of the floor the block rests on, m (its top is the block's bottom).
const FLOOR_HALF_EXTENTS: [f64; 3] = [1.0, 0.3, 0.02];
/// Stiffness of the floor, N/m (only the block touches it).
const FLOOR_STIFFNESS: f64 = 2000.0;
/// The block is at rest below this speed, m/s.
const REST_SPEED: f64 = 0.01;
/// For this long, s, before its place is judged.
const REST_TIME: f64 = 0.3;
/// The hand is back at the start within this, m.
const RETURN_TOLERANCE: f64 = 0.01;

/// Configuration of the block game (`game = "block"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BlockConfig {
    /// Mass of the block, kg (0.2–8). Default 2 kg.
    pub block_mass: f64,
    /// Friction coefficient between block and floor (0–1.5). Default 0.4.
    pub friction: f64,
    /// Half the block's edge, m (0.01–0.08). Default 0.03 m.
    pub block_half_size: f64,
    /// Where the hand (the foot plate) starts, on the axis, m (−0.2–0.2). Default 0.
    pub start: f64,
    /// Gap between the hand's start and the block's face, m (0.005–0.1). Default 0.02 m.
    pub gap: f64,
    /// How far the block is pushed, from its start to the mark, m (0.02–0.25). Default 0.10 m.
    pub distance: f64,
    /// How close to the mark its centre must rest, m (0.002–0.05). Default 0.01 m.
    pub tolerance: f64,
    /// Repetitions (1–50). Default 5.
    pub repetitions: u32,
    /// Time allowed per repetition, s (5–120). Default 30 s.
    pub repetition_timeout: f64,
    /// Stiffness of the block's face as the device renders it, N/m (0–10000). Default 0: the
    /// block is felt through the coupling alone (its mass and friction resist the proxy). A stiff
    /// face makes the device hold the foot at the face like a wall, and the part of the push the
    /// wall takes never reaches the block.
    pub block_stiffness: f64,
    /// Proxy radius, m. Default 0.006 m.
    pub proxy_radius: f64,
    /// Coupling stiffness, N/m. Default 2000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m. Default 20 N·s/m.
    pub coupling_damping: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for BlockConfig {
    fn default() -> Self {
        Self {
            block_mass: 2.0,
            friction: 0.4,
            block_half_size: 0.03,
            start: 0.0,
            gap: 0.02,
            distance: 0.10,
            tolerance: 0.01,
            repetitions: 5,
            repetition_timeout: 30.0,
            block_stiffness: 0.0,
            proxy_radius: 0.006,
            coupling_stiffness: 2000.0,
            coupling_damping: 20.0,
            dt: 0.001,
        }
    }
}

impl BlockConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("block_mass", self.block_mass, 0.2, 8.0)?;
        range("friction", self.friction, 0.0, 1.5)?;
        range("block_half_size", self.block_half_size, 0.01, 0.08)?;
        range("start", self.start, -0.2, 0.2)?;
        range("gap", self.gap, 0.005, 0.1)?;
        range("distance", self.distance, 0.02, 0.25)?;
        range("tolerance", self.tolerance, 0.002, 0.05)?;
        range("repetitions", f64::from(self.repetitions), 1.0, 50.0)?;
        range("repetition_timeout", self.repetition_timeout, 5.0, 120.0)?;
        range("block_stiffness", self.block_stiffness, 0.0, 10_000.0)?;
        range("proxy_radius", self.proxy_radius, 0.002, 0.03)?;
        range(
            "coupling_stiffness",
            self.coupling_stiffness,
            100.0,
            10_000.0,
        )?;
        range("coupling_damping", self.coupling_damping, 0.0, 500.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        if self.proxy_radius >= self.block_half_size {
            return Err(ConfigError {
                game: GAME,
                field: "proxy_radius",
                value: self.proxy_radius.to_string(),
                message: format!(
                    "must be smaller than block_half_size {} (the hand pushes the block's face)",
                    self.block_half_size
                ),
            });
        }
        Ok(())
    }

    /// The block's centre at the start of each repetition, m (on the x axis).
    pub fn block_start(&self) -> f64 {
        self.start + self.proxy_radius + self.gap + self.block_half_size
    }

    /// The mark: where the block's centre should rest, m.
    pub fn mark(&self) -> f64 {
        self.block_start() + self.distance
    }

    /// The force that keeps the block sliding, N (μ·m·g).
    pub fn sliding_force(&self) -> f64 {
        self.friction * self.block_mass * 9.81
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Push the block to the mark.
    Push,
    /// Bring the hand back to the start.
    Return,
    Done,
}

/// The block game.
#[derive(Debug)]
pub struct BlockGame {
    config: BlockConfig,
    world: HapticWorld,
    block: BodyId,
    time: f64,
    phase: Phase,
    repetition: u32,
    repetition_started: f64,
    resting_since: Option<f64>,
    touching: bool,
    reached: usize,
    /// Where each finished repetition left the block's centre relative to the mark, m.
    pub errors: Vec<f64>,
    started: bool,
    block_x: f64,
    block_speed: f64,
}

impl BlockGame {
    /// Builds the world: a floor, the block on it ahead of the hand, the proxy at the start.
    pub fn new(config: BlockConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let c = &config;
        let mut world = proxy_world(
            GAME,
            &ProxySetup {
                dt: c.dt,
                radius: c.proxy_radius,
                coupling_stiffness: c.coupling_stiffness,
                coupling_damping: c.coupling_damping,
                planar: Some(0.0),
                start: [c.start, 0.0, 0.0],
            },
        )?;
        let h = c.block_half_size;
        let floor = FLOOR_HALF_EXTENTS;
        world
            .add_obstacle(
                ObstacleShape::Cuboid {
                    half_extents: floor,
                },
                [c.start + 0.2, 0.0, -h - floor[2]],
                FLOOR_STIFFNESS,
            )
            .map_err(world_error(GAME))?;
        let block = world
            .add_object(&ObjectSpec {
                shape: ObstacleShape::Cuboid {
                    half_extents: [h, h, h],
                },
                position: [c.block_start(), 0.0, 0.0],
                mass: c.block_mass,
                friction: c.friction,
                stiffness: c.block_stiffness,
            })
            .map_err(world_error(GAME))?;
        let block_x = config.block_start();
        Ok(Self {
            config,
            world,
            block,
            time: 0.0,
            phase: Phase::Push,
            repetition: 0,
            repetition_started: 0.0,
            resting_since: None,
            touching: false,
            reached: 0,
            errors: Vec::new(),
            started: false,
            block_x,
            block_speed: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &BlockConfig {
        &self.config
    }

    /// The block's centre on the axis now, m.
    pub fn block_position(&self) -> f64 {
        self.block_x
    }

    /// Repetitions that left the block at the mark.
    pub fn reached(&self) -> usize {
        self.reached
    }

    fn end_repetition(&mut self, reached: bool, events: &mut Vec<GameEvent>) {
        let reach = self.repetition as usize;
        let duration = self.time - self.repetition_started;
        self.errors.push(self.block_x - self.config.mark());
        if reached {
            self.reached += 1;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetReached { reach, duration },
            });
        }
        self.repetition += 1;
        self.resting_since = None;
        if self.repetition >= self.config.repetitions {
            self.phase = Phase::Done;
            let total = self.config.repetitions as usize;
            let score = self.reached as f64 / total as f64;
            events.push(GameEvent::score(self.time, GAME, score));
            events.push(GameEvent::completed(self.time, self.reached, total));
        } else {
            self.phase = Phase::Return;
        }
    }

    fn show_mark(&mut self, events: &mut Vec<GameEvent>) {
        self.repetition_started = self.time;
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::TargetShown {
                reach: self.repetition as usize,
                direction: "mark".into(),
            },
        });
    }
}

impl Game for BlockGame {
    fn kind(&self) -> GameKind {
        GameKind::Block
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput {
        if !self.started {
            self.started = true;
            self.world.reset_proxy([hand.position[0], 0.0, 0.0]);
            self.show_mark(events);
        }
        self.time += self.config.dt;
        let frame = self.world.step(&first_axis_handle(hand));
        if let Ok(s) = self.world.object_state(self.block) {
            self.block_x = s.position[0];
            self.block_speed = s.velocity[0].abs();
        }
        let touching = frame.planes().iter().any(|p| p.body == self.block);
        if touching && !self.touching {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Collision {
                    object: "block".into(),
                },
            });
        }
        self.touching = touching;
        let c = self.config.clone();
        match self.phase {
            Phase::Push => {
                let resting = self.block_speed < REST_SPEED;
                let moved = self.block_x - c.block_start() > 0.5 * c.distance;
                if resting && moved {
                    let since = *self.resting_since.get_or_insert(self.time);
                    if self.time - since >= REST_TIME {
                        let error = self.block_x - c.mark();
                        if error.abs() <= c.tolerance {
                            self.end_repetition(true, events);
                        } else if error > c.tolerance {
                            events.push(GameEvent {
                                time: self.time,
                                kind: EventKind::Feedback {
                                    cue: "too_far".into(),
                                },
                            });
                            self.end_repetition(false, events);
                        }
                    }
                } else {
                    self.resting_since = None;
                }
                if self.phase == Phase::Push
                    && self.time - self.repetition_started > c.repetition_timeout
                {
                    events.push(GameEvent {
                        time: self.time,
                        kind: EventKind::ReachTimedOut {
                            reach: self.repetition as usize,
                        },
                    });
                    self.end_repetition(false, events);
                }
            }
            Phase::Return => {
                if hand.position[0] <= c.start + RETURN_TOLERANCE {
                    let start = c.block_start();
                    if self
                        .world
                        .place_object(self.block, [start, 0.0, 0.0])
                        .is_ok()
                    {
                        self.block_x = start;
                        self.phase = Phase::Push;
                        self.show_mark(events);
                    }
                }
            }
            Phase::Done => {}
        }
        GameOutput::frame(frame)
    }

    fn scene(&self, hand: &HandState) -> Scene {
        let c = &self.config;
        let h = c.block_half_size;
        let block_colour = if self.phase == Phase::Return {
            Colour::INACTIVE
        } else {
            Colour::TARGET
        };
        let mut items = vec![
            SceneItem {
                name: "floor".into(),
                shape: Shape::Cuboid {
                    half_extents: [c.distance + 4.0 * h, 3.0 * h, 0.004],
                },
                position: [c.block_start() + c.distance / 2.0, 0.0, -h - 0.004],
                colour: Colour::TABLE,
                material: Material::WOOD,
            },
            SceneItem {
                name: "mark".into(),
                shape: Shape::Cuboid {
                    half_extents: [c.tolerance, 3.0 * h, 0.001],
                },
                position: [c.mark(), 0.0, -h + 0.001],
                colour: Colour::GOAL,
                material: Default::default(),
            },
            SceneItem {
                name: "block".into(),
                shape: Shape::Cuboid {
                    half_extents: [h, h, h],
                },
                position: [self.block_x, 0.0, 0.0],
                colour: block_colour,
                material: Default::default(),
            },
            SceneItem {
                name: "hand".into(),
                shape: Shape::Sphere {
                    radius: c.proxy_radius,
                },
                position: [hand.position[0], 0.0, 0.0],
                colour: Colour::HAND,
                material: Material::PLASTIC,
            },
        ];
        if self.phase == Phase::Return {
            items.push(SceneItem {
                name: "start".into(),
                shape: Shape::Cuboid {
                    half_extents: [RETURN_TOLERANCE, 3.0 * h, 0.001],
                },
                position: [c.start, 0.0, -h + 0.001],
                colour: Colour::TARGET,
                material: Material::PLASTIC,
            });
        }
        let text = match self.phase {
            Phase::Push => Phrase::new("block-push"),
            Phase::Return => Phrase::new("block-return"),
            Phase::Done => Phrase::new("block-done")
                .count("reached", self.reached)
                .count("total", c.repetitions),
        };
        Scene {
            items,
            text: vec![text],
            camera: CameraPreset::Perspective,
        }
    }

    fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn progress(&self) -> (usize, usize) {
        (self.repetition as usize, self.config.repetitions as usize)
    }

    /// Pushing: the foot where the block's face will be when its centre is on the mark, plus the
    /// coupling's stretch under the sliding force; returning: the start.
    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        let c = &self.config;
        let x = match self.phase {
            Phase::Push => {
                c.mark() - c.block_half_size - c.proxy_radius
                    + c.sliding_force() / c.coupling_stiffness
            }
            Phase::Return | Phase::Done => c.start,
        };
        Some([x, 0.0, 0.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand driven to `x` along a straight ramp at `speed`, for `seconds`.
    fn push(game: &mut BlockGame, hand: &mut HandState, x: f64, speed: f64, seconds: f64) {
        let mut events = Vec::new();
        let dt = game.config.dt;
        for _ in 0..(seconds / dt) as usize {
            let step = (x - hand.position[0]).clamp(-speed * dt, speed * dt);
            hand.position[0] += step;
            hand.velocity[0] = step / dt;
            game.step(hand, &mut events);
        }
    }

    #[test]
    fn the_block_is_felt_as_its_friction_and_moves_only_when_pushed() {
        let mut game = BlockGame::new(BlockConfig::default()).unwrap();
        let mut hand = HandState::default();
        let start = game.block_position();
        // Up to the face: nothing moves.
        push(&mut game, &mut hand, 0.019, 0.05, 1.0);
        assert!((game.block_position() - start).abs() < 1e-4);
        // Pushing: the block slides, and the coupling carries about its sliding force.
        let c = game.config.clone();
        let mut events = Vec::new();
        let mut forces = Vec::new();
        let dt = c.dt;
        for _ in 0..2000 {
            hand.position[0] += 0.03 * dt;
            hand.velocity[0] = 0.03;
            let out = game.step(&hand, &mut events);
            if let Some(f) = out.frame {
                // What the coupling carries to the block (and back onto the hand).
                forces.push(f.coupling_force_on_proxy[0]);
            }
        }
        assert!(
            game.block_position() > start + 0.03,
            "{}",
            game.block_position()
        );
        let mean = forces[1000..].iter().sum::<f64>() / 1000.0;
        let sliding = c.sliding_force();
        assert!(
            (mean - sliding).abs() < 0.35 * sliding,
            "the hand pushes with {mean:.2} N a block that takes {sliding:.2} N to slide"
        );
    }

    #[test]
    fn a_push_to_the_mark_counts_and_one_too_far_is_told() {
        let c = BlockConfig {
            repetitions: 2,
            ..BlockConfig::default()
        };
        let mut game = BlockGame::new(c.clone()).unwrap();
        let mut hand = HandState::default();
        let aim = game.patient_aim(&hand, 0.0).unwrap()[0];
        push(&mut game, &mut hand, aim, 0.05, 6.0);
        assert_eq!(game.reached(), 1, "block at {}", game.block_position());
        // Back to the start: the block returns in front of the foot.
        push(&mut game, &mut hand, 0.0, 0.05, 4.0);
        assert!((game.block_position() - c.block_start()).abs() < 1e-3);
        // Too far.
        push(&mut game, &mut hand, aim + 0.05, 0.05, 8.0);
        assert!(game.is_done());
        assert_eq!(game.reached(), 1);
        assert!(game.errors[1] > c.tolerance, "{:?}", game.errors);
    }

    #[test]
    fn out_of_range_fields_are_refused_by_name() {
        let e = BlockConfig {
            block_mass: 50.0,
            ..BlockConfig::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "block_mass");
        let e = BlockConfig {
            proxy_radius: 0.02,
            block_half_size: 0.015,
            ..BlockConfig::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "proxy_radius");
    }
}
