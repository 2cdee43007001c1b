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

use crate::body::ArmGeometry;
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Scene, SceneItem, Shape};
use crate::slosh::Slosh;
use crate::world::{ProxySetup, add_table, proxy_world, world_error};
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

/// How the patient grasps and releases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspMode {
    /// Holding the hand still at the glass (or over the place) for `grasp_dwell`.
    #[default]
    Dwell,
    /// A button (on screen, a key, a device input): [`DrinkingTask::set_grasp_input`].
    Button,
}

/// Configuration of the drinking task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrinkingConfig {
    /// The arm and the body.
    pub arm: ArmGeometry,
    /// Height of the table top, m (−0.5–0.2). Default −0.10 m.
    pub table_height: f64,
    /// Where the glass stands for the right arm (x, y on the table; mirrored for the left), m.
    /// Default (0.08, 0.12).
    pub glass_place: [f64; 2],
    /// Glass radius, m (0.02–0.05). Default 0.03 m.
    pub glass_radius: f64,
    /// Glass height, m (0.05–0.2). Default 0.11 m.
    pub glass_height: f64,
    /// Mass of the empty glass, kg (0.01–1). Default 0.05 kg. The water's mass is added.
    pub glass_mass: f64,
    /// Fill level as a fraction of the height (0.1–0.98). Default 0.9.
    pub fill: f64,
    /// Damping ratio of the liquid's sloshing (0.005–1). Default 0.05.
    pub slosh_damping_ratio: f64,
    /// Rate at which liquid above the rim leaves, 1/s (0.1–100). Default 5.
    pub spill_rate: f64,
    /// Grasp by dwell or button.
    pub grasp_mode: GraspMode,
    /// Dwell to grasp or release, s (0.1–5). Default 0.5 s.
    pub grasp_dwell: f64,
    /// How near the hand must be to the grasp point, m (0.005–0.05). Default 0.02 m.
    pub grasp_tolerance: f64,
    /// Time to hold the glass at the mouth, s (0.5–20). Default 2 s.
    pub drink_time: f64,
    /// How near the glass must be to the mouth, m (0.01–0.08). Default 0.03 m.
    pub mouth_tolerance: f64,
    /// How near its place the glass must be put down, m (0.01–0.1). Default 0.03 m.
    pub place_tolerance: f64,
    /// The hand's rest position on the table for the right arm (x, y), m. Default (0.14, −0.12).
    pub rest: [f64; 2],
    /// How near the rest the hand must come back, m (0.01–0.08). Default 0.025 m.
    pub rest_tolerance: f64,
    /// Time allowed for each phase, s (5–300). Default 40 s.
    pub phase_timeout: f64,
    /// What the time score expects for the whole task, s (5–300). Default 20 s.
    pub reference_time: f64,
    /// Radius of the hand's proxy, m (0.005–0.03). Default 0.01 m.
    pub proxy_radius: f64,
    /// Coupling stiffness, N/m (100–5000). Default 1000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m (0–50). Default 10 N·s/m.
    pub coupling_damping: f64,
    /// Stiffness of the table and the glass as the hand feels them, N/m (100–10000). Default
    /// 3000 N/m.
    pub surface_stiffness: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for DrinkingConfig {
    fn default() -> Self {
        Self {
            arm: ArmGeometry::default(),
            table_height: -0.10,
            glass_place: [0.08, 0.12],
            glass_radius: 0.03,
            glass_height: 0.11,
            glass_mass: 0.05,
            fill: 0.9,
            slosh_damping_ratio: 0.05,
            spill_rate: 5.0,
            grasp_mode: GraspMode::Dwell,
            grasp_dwell: 0.5,
            grasp_tolerance: 0.02,
            drink_time: 2.0,
            mouth_tolerance: 0.03,
            place_tolerance: 0.03,
            rest: [0.14, -0.12],
            rest_tolerance: 0.025,
            phase_timeout: 40.0,
            reference_time: 20.0,
            proxy_radius: 0.01,
            coupling_stiffness: 1000.0,
            coupling_damping: 10.0,
            surface_stiffness: 3000.0,
            dt: 0.001,
        }
    }
}

impl DrinkingConfig {
    /// Checks every field, and that the glass, the mouth and the rest are within the arm's reach.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range =
            |field, value, lo, hi| ConfigError::check_range("drinking", field, value, lo, hi);
        self.arm.validate("drinking")?;
        range("table_height", self.table_height, -0.5, 0.2)?;
        for v in self.glass_place {
            range("glass_place", v, -1.0, 1.0)?;
        }
        range("glass_radius", self.glass_radius, 0.02, 0.05)?;
        range("glass_height", self.glass_height, 0.05, 0.2)?;
        range("glass_mass", self.glass_mass, 0.01, 1.0)?;
        range("fill", self.fill, 0.1, 0.98)?;
        range("slosh_damping_ratio", self.slosh_damping_ratio, 0.005, 1.0)?;
        range("spill_rate", self.spill_rate, 0.1, 100.0)?;
        range("grasp_dwell", self.grasp_dwell, 0.1, 5.0)?;
        range("grasp_tolerance", self.grasp_tolerance, 0.005, 0.05)?;
        range("drink_time", self.drink_time, 0.5, 20.0)?;
        range("mouth_tolerance", self.mouth_tolerance, 0.01, 0.08)?;
        range("place_tolerance", self.place_tolerance, 0.01, 0.1)?;
        for v in self.rest {
            range("rest", v, -1.0, 1.0)?;
        }
        range("rest_tolerance", self.rest_tolerance, 0.01, 0.08)?;
        range("phase_timeout", self.phase_timeout, 5.0, 300.0)?;
        range("reference_time", self.reference_time, 5.0, 300.0)?;
        range("proxy_radius", self.proxy_radius, 0.005, 0.03)?;
        range("coupling_stiffness", self.coupling_stiffness, 100.0, 5000.0)?;
        range("coupling_damping", self.coupling_damping, 0.0, 50.0)?;
        range("surface_stiffness", self.surface_stiffness, 100.0, 10_000.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        self.arm
            .check_reachable("drinking", "glass_place", self.grasp_point())?;
        self.arm
            .check_reachable("drinking", "arm (mouth)", self.mouth_hand_target())?;
        self.arm
            .check_reachable("drinking", "rest", self.rest_position())?;
        Ok(())
    }

    /// Where the glass stands (its centre), m.
    pub fn glass_position(&self) -> [f64; 3] {
        self.arm.place([
            self.glass_place[0],
            self.glass_place[1],
            self.table_height + self.glass_height / 2.0,
        ])
    }

    /// Where the hand's centre holds the glass: at its lateral side, m.
    pub fn grasp_offset(&self) -> [f64; 3] {
        [
            self.arm.mirror() * (self.glass_radius + self.proxy_radius + GRASP_GAP),
            0.0,
            0.0,
        ]
    }

    /// Where the hand grasps the glass standing at its place, m.
    pub fn grasp_point(&self) -> [f64; 3] {
        add(self.glass_position(), self.grasp_offset())
    }

    /// The glass's centre when its near rim touches the mouth, m.
    pub fn glass_at_mouth(&self) -> [f64; 3] {
        let m = self.arm.mouth();
        [
            m[0],
            m[1] + self.glass_radius,
            m[2] - self.glass_height / 2.0,
        ]
    }

    /// Where the hand is when the glass is at the mouth, m.
    pub fn mouth_hand_target(&self) -> [f64; 3] {
        add(self.glass_at_mouth(), self.grasp_offset())
    }

    /// The hand's rest on the table, m.
    pub fn rest_position(&self) -> [f64; 3] {
        self.arm.place([
            self.rest[0],
            self.rest[1],
            self.table_height + self.proxy_radius + 0.005,
        ])
    }

    fn water_mass(&self) -> f64 {
        WATER_DENSITY
            * std::f64::consts::PI
            * self.glass_radius.powi(2)
            * self.glass_height
            * self.fill
    }
}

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

    fn instruction(self) -> &'static str {
        match self {
            Self::ReachGlass => "Reach for the glass and hold it",
            Self::CarryToMouth => "Bring the glass to your mouth — gently",
            Self::Drink => "Hold it there and drink",
            Self::ReturnGlass => "Put the glass back on the green mark",
            Self::ReturnToRest => "Bring your hand back to rest",
            Self::Done => "Well done!",
            Self::Failed => "Good effort — let us try again",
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

    /// What to draw: the table, the glass (tilted as it is, with its liquid level), the place
    /// mark, the mouth target, the hand, and the instruction for this phase.
    pub fn scene(&self) -> Scene {
        let c = &self.config;
        let glass = self.world.object_state(self.glass).unwrap_or_default();
        let axis = glass.axis;
        let mut items = vec![
            SceneItem {
                name: "table".into(),
                shape: Shape::Cuboid {
                    half_extents: [0.35, 0.3, 0.02],
                },
                position: [0.0, 0.0, c.table_height - 0.02],
                colour: Colour::TABLE,
            },
            SceneItem {
                name: "place".into(),
                shape: Shape::Cylinder {
                    half_height: 0.001,
                    radius: c.glass_radius + c.place_tolerance,
                    axis: [0.0, 0.0, 1.0],
                },
                position: [
                    c.glass_position()[0],
                    c.glass_position()[1],
                    c.table_height + 0.001,
                ],
                colour: if self.phase == DrinkingPhase::ReturnGlass {
                    Colour::GOAL
                } else {
                    Colour::INACTIVE
                },
            },
            SceneItem {
                name: "glass".into(),
                shape: Shape::Cylinder {
                    half_height: c.glass_height / 2.0,
                    radius: c.glass_radius,
                    axis,
                },
                position: glass.position,
                colour: Colour::GLASS,
            },
        ];
        let level = c.glass_height * c.fill * self.slosh.remaining();
        items.push(SceneItem {
            name: "liquid".into(),
            shape: Shape::Cylinder {
                half_height: level / 2.0,
                radius: c.glass_radius * 0.92,
                axis,
            },
            position: [
                glass.position[0] + axis[0] * (level - c.glass_height) / 2.0,
                glass.position[1] + axis[1] * (level - c.glass_height) / 2.0,
                glass.position[2] + axis[2] * (level - c.glass_height) / 2.0,
            ],
            colour: Colour([0.3, 0.55, 0.95, 0.8]),
        });
        if matches!(
            self.phase,
            DrinkingPhase::CarryToMouth | DrinkingPhase::Drink
        ) {
            items.push(SceneItem {
                name: "mouth".into(),
                shape: Shape::Sphere {
                    radius: c.mouth_tolerance,
                },
                position: c.arm.mouth(),
                colour: Colour::TARGET,
            });
        }
        if self.phase == DrinkingPhase::ReturnToRest {
            items.push(SceneItem {
                name: "rest".into(),
                shape: Shape::Sphere {
                    radius: c.rest_tolerance,
                },
                position: c.rest_position(),
                colour: Colour::TARGET,
            });
        }
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere {
                radius: c.proxy_radius,
            },
            position: self.world.proxy_position(),
            colour: Colour::HAND,
        });
        let mut text = vec![self.phase.instruction().to_string()];
        if self.phase == DrinkingPhase::Drink {
            let held = self.dwell_since.map_or(0.0, |t| self.time - t);
            text.push(format!("{:.0} s", (c.drink_time - held).max(0.0).ceil()));
        }
        if let Some(o) = &self.outcome
            && o.completed
        {
            text.push(format!(
                "Score {:.0} % — {:.0} % of the water kept",
                o.score * 100.0,
                o.remaining * 100.0
            ));
        }
        Scene {
            items,
            text,
            camera: CameraPreset::Perspective,
        }
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::Side;

    /// A kinematic hand that moves at a steady 0.1 m/s to each phase's target.
    fn run(config: DrinkingConfig) -> (DrinkingTask, Vec<GameEvent>) {
        let mut task = DrinkingTask::new(config).unwrap();
        let mut hand = HandState {
            position: task.config().rest_position(),
            velocity: [0.0; 3],
            force: [0.0; 3],
        };
        let mut events = Vec::new();
        for _ in 0..200_000 {
            if task.is_done() {
                break;
            }
            let target = task.hand_target();
            let d = [
                target[0] - hand.position[0],
                target[1] - hand.position[1],
                target[2] - hand.position[2],
            ];
            let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let speed: f64 = if dist > 1e-4 { 0.1 } else { 0.0 };
            let step = (speed * 0.001).min(dist);
            for i in 0..3 {
                let u = if dist > 0.0 { d[i] / dist } else { 0.0 };
                hand.position[i] += u * step;
                hand.velocity[i] = u * step / 0.001;
            }
            task.step(&hand, &mut events);
        }
        (task, events)
    }

    #[test]
    fn a_steady_hand_drinks_without_spilling() {
        let (task, events) = run(DrinkingConfig::default());
        let o = task
            .outcome()
            .cloned()
            .unwrap_or_else(|| panic!("not done: {:?}", task.phase()));
        assert!(o.completed, "{o:?}");
        assert_eq!(o.spills, 0, "{o:?}");
        assert!(o.remaining > 0.999, "{o:?}");
        let phases: Vec<&str> = events
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::PhaseChanged { phase, .. } => Some(phase.as_str()),
                _ => None,
            })
            .collect();
        assert_eq!(
            phases,
            [
                "reach_glass",
                "carry_to_mouth",
                "drink",
                "return_glass",
                "return_to_rest",
                "done"
            ]
        );
        assert_eq!(o.phase_times.len(), 5);
        assert!(o.score > 0.5, "{o:?}");
    }

    #[test]
    fn geometry_follows_the_arm_and_side() {
        let right = DrinkingConfig::default();
        let left = DrinkingConfig {
            arm: ArmGeometry {
                side: Side::Left,
                ..ArmGeometry::default()
            },
            ..DrinkingConfig::default()
        };
        assert!((right.grasp_point()[0] + left.grasp_point()[0]).abs() < 1e-12);
        assert!(
            right.grasp_point()[0] > right.glass_position()[0],
            "grasped from the side"
        );
        let e = DrinkingConfig {
            glass_place: [0.1, 0.6],
            ..DrinkingConfig::default()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("glass_place") && e.contains("reach"), "{e}");
        let e = DrinkingConfig {
            fill: 1.5,
            ..DrinkingConfig::default()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("fill = 1.5"), "{e}");
    }

    #[test]
    fn button_grasp_waits_for_the_button() {
        let mut task = DrinkingTask::new(DrinkingConfig {
            grasp_mode: GraspMode::Button,
            ..DrinkingConfig::default()
        })
        .unwrap();
        let hand = HandState {
            position: task.config().grasp_point(),
            velocity: [0.0; 3],
            force: [0.0; 3],
        };
        let mut events = Vec::new();
        for _ in 0..3000 {
            task.step(&hand, &mut events);
        }
        assert_eq!(task.phase(), DrinkingPhase::ReachGlass);
        task.set_grasp_input(true);
        task.step(&hand, &mut events);
        assert_eq!(task.phase(), DrinkingPhase::CarryToMouth);
        assert_eq!(task.world().held(), Some(task.glass));
    }
}
