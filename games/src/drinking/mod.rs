//! The drinking task, an activity of daily living (004 L868, L897; spec
//! `games-and-exercises.md`): reach the glass on the table, grasp it, bring it to the mouth, hold
//! it there to drink, put it back on the table, return to rest. It runs on the 3D end-effector
//! profile (`endpoint3d`).
//!
//! The glass and the table are objects of a 3D [`HapticWorld`]: the hand feels the table, the
//! glass when it bumps it, the glass's weight once it holds it, and the table under the glass when
//! it puts it down. The liquid ([`Slosh`]) spills when the glass is accelerated or tilted too much
//! (a tremor near the liquid's sloshing frequency is the usual culprit). Phases are timed and
//! scored.
//!
//! Geometry (the sources leave it open; chosen here, every value a field): the glass stands on
//! the table in front of the playing shoulder, the hand grasps it from its lateral side, the
//! mouth comes from the patient's limb lengths ([`ArmGeometry::mouth`]), and at the mouth the
//! glass's near rim touches the lips.

mod config;
mod scene;

use crate::body::ArmGeometry;
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Material, Scene, SceneItem, Shape};
use crate::slosh::Slosh;
use crate::world::{ProxySetup, add_table, proxy_world, world_error};
pub use config::{DrinkingConfig, GraspMode};
use rehab_physics::haptic_world::{
    BodyId, HandleMotion, HapticFrame, HapticWorld, ObjectSpec, ObstacleShape,
};
use serde::{Deserialize, Serialize};

/// Gap between the hand's proxy and the glass when grasped, m.
const GRASP_GAP: f64 = 0.003;
/// Density of water, kg/m³.
const WATER_DENSITY: f64 = 1000.0;
/// Smallest loss that counts as a spill (a fraction of what was poured: 0.1 %, about 0.3 ml).
const SPILL_EVENT_THRESHOLD: f64 = 1e-3;
/// A glass tilted more than this while standing has fallen over, rad.
const FALLEN_TILT: f64 = 0.8;

/// The phases, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrinkingPhase {
    /// Reach for the glass and grasp it.
    ReachGlass,
    /// Bring it to the mouth.
    CarryToMouth,
    /// Hold it at the mouth.
    Drink,
    /// Put it back in its place and let go.
    ReturnGlass,
    /// Bring the hand back to rest.
    ReturnToRest,
    /// Finished.
    Done,
    /// A phase timed out or the glass fell over.
    Failed,
}

impl DrinkingPhase {
    /// Its snake_case name (as in events).
    pub fn name(self) -> &'static str {
        match self {
            Self::ReachGlass => "reach_glass",
            Self::CarryToMouth => "carry_to_mouth",
            Self::Drink => "drink",
            Self::ReturnGlass => "return_glass",
            Self::ReturnToRest => "return_to_rest",
            Self::Done => "done",
            Self::Failed => "failed",
        }
    }

    /// The patient's instruction: its message id.
    fn instruction(self) -> &'static str {
        match self {
            Self::ReachGlass => "drinking-reach-glass",
            Self::CarryToMouth => "drinking-carry",
            Self::Drink => "drinking-drink",
            Self::ReturnGlass => "drinking-return-glass",
            Self::ReturnToRest => "drinking-return-rest",
            Self::Done => "drinking-done",
            Self::Failed => "drinking-failed",
        }
    }
}

/// How the task ended.
#[derive(Debug, Clone, PartialEq)]
pub struct DrinkingOutcome {
    /// Whether every phase was completed.
    pub completed: bool,
    /// Time of each completed phase, s, in order.
    pub phase_times: Vec<(DrinkingPhase, f64)>,
    /// Liquid left, fraction of what was poured.
    pub remaining: f64,
    /// Spill events.
    pub spills: u32,
    /// Whether the glass fell over.
    pub knocked_over: bool,
    /// Score 0–1: the mean of a time term `reference/max(total, reference)` and the liquid left
    /// (0 if not completed).
    pub score: f64,
}

/// The drinking task.
#[derive(Debug)]
pub struct DrinkingTask {
    config: DrinkingConfig,
    world: HapticWorld,
    table: BodyId,
    glass: BodyId,
    slosh: Slosh,
    phase: DrinkingPhase,
    started: bool,
    time: f64,
    phase_started: f64,
    dwell_since: Option<f64>,
    grasp_input: bool,
    phase_times: Vec<(DrinkingPhase, f64)>,
    spill_episode: f64,
    spills: u32,
    touching: [bool; 2],
    knocked_over: bool,
    outcome: Option<DrinkingOutcome>,
    frame: HapticFrame,
}

impl DrinkingTask {
    /// Builds the scene: the table and the glass in a 3D haptic world, the proxy at rest.
    pub fn new(config: DrinkingConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let c = &config;
        let mut world = proxy_world(
            "drinking",
            &ProxySetup {
                dt: c.dt,
                radius: c.proxy_radius,
                coupling_stiffness: c.coupling_stiffness,
                coupling_damping: c.coupling_damping,
                planar: None,
                start: c.rest_position(),
            },
        )?;
        let table = add_table(&mut world, "drinking", c.table_height, c.surface_stiffness)?;
        let glass = world
            .add_object(&ObjectSpec {
                shape: ObstacleShape::Cylinder {
                    half_height: c.glass_height / 2.0,
                    radius: c.glass_radius,
                },
                position: c.glass_position(),
                mass: c.glass_mass + c.water_mass(),
                friction: 0.8,
                stiffness: c.surface_stiffness,
            })
            .map_err(world_error("drinking"))?;
        let slosh = Slosh::new(
            c.glass_radius,
            c.glass_height,
            c.fill,
            c.slosh_damping_ratio,
            c.spill_rate,
        );
        Ok(Self {
            config,
            world,
            table,
            glass,
            slosh,
            phase: DrinkingPhase::ReachGlass,
            started: false,
            time: 0.0,
            phase_started: 0.0,
            dwell_since: None,
            grasp_input: false,
            phase_times: Vec::new(),
            spill_episode: 0.0,
            spills: 0,
            touching: [false; 2],
            knocked_over: false,
            outcome: None,
            frame: HapticFrame::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DrinkingConfig {
        &self.config
    }

    /// The haptic world.
    pub fn world(&self) -> &HapticWorld {
        &self.world
    }

    /// The phase now.
    pub fn phase(&self) -> DrinkingPhase {
        self.phase
    }

    /// Whether the task is over.
    pub fn is_done(&self) -> bool {
        self.outcome.is_some()
    }

    /// The result, once over.
    pub fn outcome(&self) -> Option<&DrinkingOutcome> {
        self.outcome.as_ref()
    }

    /// Liquid left, fraction of what was poured.
    pub fn remaining(&self) -> f64 {
        self.slosh.remaining()
    }

    /// The last haptic frame.
    pub fn frame(&self) -> &HapticFrame {
        &self.frame
    }

    /// The grasp button (in [`GraspMode::Button`]): pressed or not.
    pub fn set_grasp_input(&mut self, pressed: bool) {
        self.grasp_input = pressed;
    }

    /// Where the hand should go in this phase, m (for the display and for a virtual patient).
    pub fn hand_target(&self) -> [f64; 3] {
        match self.phase {
            DrinkingPhase::ReachGlass | DrinkingPhase::ReturnGlass => self.config.grasp_point(),
            DrinkingPhase::CarryToMouth | DrinkingPhase::Drink => self.config.mouth_hand_target(),
            DrinkingPhase::ReturnToRest | DrinkingPhase::Done | DrinkingPhase::Failed => {
                self.config.rest_position()
            }
        }
    }

    /// One haptic step from the hand's state. Returns the frame the device renders.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        if !self.started {
            self.started = true;
            self.enter(DrinkingPhase::ReachGlass, events);
        }
        let frame = self.world.step(&HandleMotion {
            position: hand.position,
            velocity: hand.velocity,
        });
        self.frame = frame;
        if self.outcome.is_some() {
            return frame;
        }
        let dt = self.config.dt;
        self.time += dt;
        self.track_contacts(&frame, events);
        let glass = self.world.object_state(self.glass).unwrap_or_default();
        self.track_liquid(&glass, events);
        if self.phase < DrinkingPhase::Done
            && self.time - self.phase_started > self.config.phase_timeout
        {
            self.fail(events);
            return frame;
        }
        if self.knocked_over {
            self.fail(events);
            return frame;
        }
        self.advance(&frame, &glass, events);
        frame
    }

    fn track_contacts(&mut self, frame: &HapticFrame, events: &mut Vec<GameEvent>) {
        for (slot, (body, name)) in [(self.table, "table"), (self.glass, "glass")]
            .into_iter()
            .enumerate()
        {
            let now = frame.planes().iter().any(|p| p.body == body);
            if now && !self.touching[slot] {
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::Collision {
                        object: name.into(),
                    },
                });
            }
            self.touching[slot] = now;
        }
    }

    fn track_liquid(
        &mut self,
        glass: &rehab_physics::haptic_world::ObjectState,
        events: &mut Vec<GameEvent>,
    ) {
        // The slope the glass's tilt adds to the liquid surface.
        let axis = glass.axis;
        let tilt_slope = if axis[2] > 0.1 {
            [axis[0] / axis[2], axis[1] / axis[2]]
        } else {
            [10.0, 0.0]
        };
        let lost = self.slosh.step(glass.velocity, tilt_slope, self.config.dt);
        if lost > 0.0 {
            self.spill_episode += lost;
        } else if self.spill_episode > 0.0 {
            self.end_spill_episode(events);
        }
        if glass.tilt > FALLEN_TILT && self.world.held().is_none() {
            self.knocked_over = true;
        }
    }

    fn end_spill_episode(&mut self, events: &mut Vec<GameEvent>) {
        if self.spill_episode >= SPILL_EVENT_THRESHOLD {
            self.spills += 1;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Spill {
                    fraction: self.spill_episode,
                    remaining: self.slosh.remaining(),
                },
            });
        }
        self.spill_episode = 0.0;
    }

    /// The dwell (or button) condition: true once it has held for `grasp_dwell`.
    fn dwell(&mut self, inside: bool) -> bool {
        match self.config.grasp_mode {
            GraspMode::Button => inside && self.grasp_input,
            GraspMode::Dwell => {
                if !inside {
                    self.dwell_since = None;
                    return false;
                }
                let since = *self.dwell_since.get_or_insert(self.time);
                self.time - since >= self.config.grasp_dwell
            }
        }
    }

    fn advance(
        &mut self,
        frame: &HapticFrame,
        glass: &rehab_physics::haptic_world::ObjectState,
        events: &mut Vec<GameEvent>,
    ) {
        let c = self.config.clone();
        let proxy = frame.proxy_position;
        match self.phase {
            DrinkingPhase::ReachGlass => {
                // The hand at the glass's side (where it stands now: it may have been nudged).
                let grasp_at = add(glass.position, c.grasp_offset());
                let inside = distance(proxy, grasp_at) < c.grasp_tolerance;
                if self.dwell(inside) && self.world.grasp(self.glass).is_ok() {
                    self.slosh.settle();
                    self.enter(DrinkingPhase::CarryToMouth, events);
                }
            }
            DrinkingPhase::CarryToMouth => {
                if distance(glass.position, c.glass_at_mouth()) < c.mouth_tolerance {
                    self.enter(DrinkingPhase::Drink, events);
                }
            }
            DrinkingPhase::Drink => {
                // Drinking needs the glass held at the mouth for `drink_time` without a break;
                // moving away restarts the count.
                let at_mouth = distance(glass.position, c.glass_at_mouth()) < c.mouth_tolerance;
                if !at_mouth {
                    self.dwell_since = None;
                } else if self.time - *self.dwell_since.get_or_insert(self.time) >= c.drink_time {
                    self.enter(DrinkingPhase::ReturnGlass, events);
                }
            }
            DrinkingPhase::ReturnGlass => {
                let place = c.glass_position();
                let horizontal = ((glass.position[0] - place[0]).powi(2)
                    + (glass.position[1] - place[1]).powi(2))
                .sqrt();
                let on_table = (glass.position[2] - place[2]).abs() < 0.005;
                if self.dwell(horizontal < c.place_tolerance && on_table) {
                    self.world.release();
                    self.slosh.settle();
                    self.enter(DrinkingPhase::ReturnToRest, events);
                }
            }
            DrinkingPhase::ReturnToRest => {
                if distance(proxy, c.rest_position()) < c.rest_tolerance {
                    self.enter(DrinkingPhase::Done, events);
                    self.finish(true, events);
                }
            }
            DrinkingPhase::Done | DrinkingPhase::Failed => {}
        }
    }

    fn enter(&mut self, phase: DrinkingPhase, events: &mut Vec<GameEvent>) {
        if self.started && self.time > 0.0 {
            self.phase_times
                .push((self.phase, self.time - self.phase_started));
        }
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::PhaseChanged {
                phase: phase.name().into(),
                previous_duration: self.time - self.phase_started,
            },
        });
        if phase < DrinkingPhase::Done {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetShown {
                    reach: phase as usize,
                    direction: phase.name().into(),
                },
            });
        }
        self.phase = phase;
        self.phase_started = self.time;
        self.dwell_since = None;
    }

    fn fail(&mut self, events: &mut Vec<GameEvent>) {
        if self.phase < DrinkingPhase::Done {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::ReachTimedOut {
                    reach: self.phase as usize,
                },
            });
        }
        self.enter(DrinkingPhase::Failed, events);
        self.finish(false, events);
    }

    fn finish(&mut self, completed: bool, events: &mut Vec<GameEvent>) {
        if self.spill_episode > 0.0 {
            self.end_spill_episode(events);
        }
        let remaining = self.slosh.remaining();
        let total: f64 = self.phase_times.iter().map(|(_, t)| t).sum();
        let score = if completed && total > 0.0 {
            let time_term = self.config.reference_time / total.max(self.config.reference_time);
            (time_term + remaining) / 2.0
        } else {
            0.0
        };
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Score {
                what: "drinking".into(),
                score,
            },
        });
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Completed {
                reached: self
                    .phase_times
                    .iter()
                    .filter(|(p, _)| *p < DrinkingPhase::Done)
                    .count(),
                total: DrinkingPhase::Done as usize,
            },
        });
        self.outcome = Some(DrinkingOutcome {
            completed,
            phase_times: self.phase_times.clone(),
            remaining,
            spills: self.spills,
            knocked_over: self.knocked_over,
            score,
        });
    }
}

type V3 = nalgebra::Vector3<f64>;

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    (V3::from(a) + V3::from(b)).into()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (V3::from(a) - V3::from(b)).norm()
}

impl crate::game::Game for DrinkingTask {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Drinking
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(DrinkingTask::step(self, hand, events))
    }

    fn scene(&self, _hand: &HandState) -> Scene {
        DrinkingTask::scene(self)
    }

    fn is_done(&self) -> bool {
        DrinkingTask::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        ((self.phase() as usize).min(5), DrinkingPhase::Done as usize)
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(self.hand_target())
    }

    fn arm(&self) -> Option<&ArmGeometry> {
        Some(&self.config().arm)
    }
}

#[cfg(test)]
mod tests;
