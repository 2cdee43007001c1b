//! The clock game (004 §3.1.4 and ch. 5; spec `games-and-exercises.md`): centre-out and back
//! reaches to 8 targets 45° apart (planar) or 4 targets 90° apart (3D), 0.14 m from the centre,
//! with a minimum-jerk reference per reach, the dead-band assistance law, and adaptation of the
//! assistance stiffness K and movement time t after each outward reach, per direction.
//!
//! Geometry: x to the patient's right (east), y forward (north), z up. Planar targets lie in the
//! horizontal plane, N first and clockwise (N, NE, E, SE, S, SW, W, NW). The plane of the 3D
//! targets is open in 004 (GAP): chosen here the frontal plane (x–z) in front of the centre, NE, SE,
//! SW, NW meaning up-right, down-right, down-left, up-left. Left-side play mirrors x.
//!
//! Scores: 004's C_K and C_t weigh the aiming angle and MAPR by ½ and four joint and force
//! indicators by ⅛ each. The game has only the hand, so by default ([`HandScorer`]) the missing terms
//! are dropped and the remaining weights renormalised: C_K = φ', C_t = MAPR'. A scorer that has the
//! reconstructed arm and the force can be plugged in through [`ReachScorer`].

mod config;

pub use crate::config_error::ConfigError;
use crate::event::{EventKind, GameEvent};
pub use crate::game::{AssistanceSpec, HandState};
use crate::metrics::hand::{HandOptions, hand_indicators};
use crate::metrics::scores::{
    ContinuousAdaptation, duration_for_level, level, normalise_aiming, stiffness_for_level,
};
use crate::metrics::trajectory::Trajectory;
use crate::scene::{Colour, Material, Phrase, Scene, SceneItem, Shape};
pub use config::{AdaptationMode, ClockConfig, ClockLayout, Side, TargetOrder};
use rehab_physics::{DeadBandAssistance, DeadBandAxisState, DeadBandParams, MinimumJerk};
use serde::{Deserialize, Serialize};

/// Scores of one outward reach: (C_K, C_t), each in [0, 1].
pub trait ReachScorer: Send {
    /// Scores a reach recorded as `trajectory` from `start` to `target`.
    fn score(
        &mut self,
        trajectory: &Trajectory,
        start: [f64; 3],
        target: [f64; 3],
    ) -> Option<(f64, f64)>;
}

/// The hand-only scorer: C_K = φ', C_t = MAPR' (see the module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct HandScorer;

impl ReachScorer for HandScorer {
    fn score(
        &mut self,
        trajectory: &Trajectory,
        start: [f64; 3],
        target: [f64; 3],
    ) -> Option<(f64, f64)> {
        let Ok(h) = hand_indicators(trajectory, start, target, &HandOptions::default()) else {
            // No movement at all: the worst score.
            return Some((0.0, 0.0));
        };
        // A reach that never arrives scores its aiming, but its MAPR says nothing of success: use
        // the fraction of the distance covered as a ceiling.
        let covered = 1.0
            - (h.final_distance_m
                / crate::metrics::trajectory::norm(&crate::metrics::trajectory::sub(
                    &target, &start,
                )))
            .clamp(0.0, 1.0);
        Some((
            normalise_aiming(h.aiming_angle_rad) * covered,
            h.mapr * covered,
        ))
    }
}

#[derive(Debug, Clone)]
struct Reach {
    direction: usize,
    outward: bool,
    start: [f64; 3],
    goal: [f64; 3],
}

/// Per-direction assistance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionAssistance {
    /// K, N/m.
    pub stiffness: f64,
    /// t, s.
    pub movement_time: f64,
    /// Last scores (C_K, C_t), for the continuous law.
    pub last_scores: Option<(f64, f64)>,
}

/// The clock game's state.
pub struct ClockGame {
    config: ClockConfig,
    targets: Vec<(&'static str, [f64; 3])>,
    reaches: Vec<Reach>,
    current: usize,
    reach_started: f64,
    reference: MinimumJerk<3>,
    inside_since: Option<f64>,
    reached: usize,
    time: f64,
    assistance: Vec<DirectionAssistance>,
    dead_band: [DeadBandAxisState; 3],
    recorded_time: Vec<f64>,
    recorded_position: Vec<[f64; 3]>,
    scorer: Box<dyn ReachScorer>,
    done: bool,
    path_done: bool,
    /// Where and when (game time, s) the last target was reached, for its burst.
    last_reached: Option<([f64; 3], f64)>,
    /// The arm that plays: the configured side, the default lengths and shoulder.
    arm: crate::body::ArmGeometry,
}

impl ClockGame {
    /// A game from a validated configuration, with the hand-only scorer.
    pub fn new(config: ClockConfig) -> Result<Self, ConfigError> {
        Self::with_scorer(config, Box::new(HandScorer))
    }

    /// A game with another scorer.
    pub fn with_scorer(
        config: ClockConfig,
        scorer: Box<dyn ReachScorer>,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        let targets = config.targets();
        let mut order: Vec<usize> = (0..targets.len()).collect();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(config.seed);
        let mut reaches = Vec::new();
        for _ in 0..config.rounds {
            if config.order == TargetOrder::Randomised {
                // Fisher–Yates from the seeded stream: the same seed gives the same order.
                use rand::RngExt;
                for i in (1..order.len()).rev() {
                    order.swap(i, rng.random_range(0..=i));
                }
            }
            for &d in &order {
                reaches.push(Reach {
                    direction: d,
                    outward: true,
                    start: config.centre,
                    goal: targets[d].1,
                });
                reaches.push(Reach {
                    direction: d,
                    outward: false,
                    start: targets[d].1,
                    goal: config.centre,
                });
            }
        }
        let assistance = vec![
            DirectionAssistance {
                stiffness: config.initial_stiffness,
                movement_time: config.initial_movement_time,
                last_scores: None
            };
            targets.len()
        ];
        let capacity = (config.timeout_factor * 20.0 / config.dt) as usize;
        let first = &reaches[0];
        let reference = MinimumJerk::new(first.start, first.goal, config.initial_movement_time)
            .map_err(|e| ConfigError {
                game: "clock",
                field: "initial_movement_time",
                value: config.initial_movement_time.to_string(),
                message: e.to_string(),
            })?;
        let arm = crate::body::ArmGeometry {
            side: config.side,
            ..crate::body::ArmGeometry::default()
        };
        Ok(Self {
            arm,
            config,
            targets,
            reaches,
            current: 0,
            reach_started: 0.0,
            reference,
            inside_since: None,
            reached: 0,
            time: 0.0,
            assistance,
            dead_band: [DeadBandAxisState::default(); 3],
            recorded_time: Vec::with_capacity(capacity),
            recorded_position: Vec::with_capacity(capacity),
            scorer,
            done: false,
            path_done: false,
            last_reached: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ClockConfig {
        &self.config
    }

    /// Number of reaches (out and back count separately).
    pub fn total_reaches(&self) -> usize {
        self.reaches.len()
    }

    /// Reaches that reached their target so far.
    pub fn reached(&self) -> usize {
        self.reached
    }

    /// Whether the game is over.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Assistance per direction (same order as the targets).
    pub fn assistance(&self) -> &[DirectionAssistance] {
        &self.assistance
    }

    /// Targets (direction name, position).
    pub fn targets(&self) -> &[(&'static str, [f64; 3])] {
        &self.targets
    }

    fn begin_reach(&mut self, events: &mut Vec<GameEvent>) {
        let Some(r) = self.reaches.get(self.current) else {
            return;
        };
        let a = self.assistance[r.direction];
        if let Ok(reference) = MinimumJerk::new(r.start, r.goal, a.movement_time) {
            self.reference = reference;
        }
        self.reach_started = self.time;
        self.inside_since = None;
        self.dead_band = [DeadBandAxisState::default(); 3];
        self.recorded_time.clear();
        self.recorded_position.clear();
        self.path_done = false;
        let direction = if r.outward {
            self.targets[r.direction].0.to_owned()
        } else {
            "centre".to_owned()
        };
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::TargetShown {
                reach: self.current,
                direction,
            },
        });
    }

    fn adapt(&mut self, events: &mut Vec<GameEvent>) {
        let Some(r) = self.reaches.get(self.current).cloned() else {
            return;
        };
        if !r.outward
            || self.config.adaptation == AdaptationMode::Off
            || self.recorded_time.len() < 8
        {
            return;
        }
        let Ok(trajectory) = Trajectory::new(
            self.recorded_time.clone(),
            self.recorded_position.clone(),
            None,
        ) else {
            return;
        };
        let Some((ck, ct)) = self.scorer.score(&trajectory, r.start, r.goal) else {
            return;
        };
        let a = &mut self.assistance[r.direction];
        let (k, t) = match self.config.adaptation {
            AdaptationMode::Levels => (
                stiffness_for_level(level(ck)),
                duration_for_level(level(ct)),
            ),
            AdaptationMode::Continuous => {
                let law = ContinuousAdaptation::default();
                let (pk, pt) = a.last_scores.unwrap_or((ck, ct));
                (
                    law.stiffness(a.stiffness, ck, pk),
                    law.duration(a.movement_time, ct, pt),
                )
            }
            AdaptationMode::Off => (a.stiffness, a.movement_time),
        };
        a.last_scores = Some((ck, ct));
        if (k, t) != (a.stiffness, a.movement_time) {
            a.stiffness = k;
            a.movement_time = t;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::AssistanceChanged {
                    direction: self.targets[r.direction].0.to_owned(),
                    stiffness: k,
                    movement_time: t,
                },
            });
        }
    }

    /// Side-spring stiffness per axis for a reach with assistance stiffness `k`: in-plane axes that
    /// do not move in the reach get `k`; the out-of-plane axis the stiff spring of 004.
    fn side_stiffness(&self, k: f64) -> [f64; 3] {
        let out_of_plane = match self.config.layout {
            ClockLayout::Planar => 2,
            ClockLayout::Spatial => 1,
        };
        let mut side = [k; 3];
        side[out_of_plane] = self.config.out_of_plane_stiffness;
        side
    }

    /// The assistance of the current reach now (`None` once the game is over).
    pub fn assistance_spec(&self) -> Option<AssistanceSpec> {
        if self.done {
            return None;
        }
        let r = self.reaches.get(self.current)?;
        let a = self.assistance.get(r.direction)?;
        let (reference_position, reference_velocity) = self.reference();
        Some(AssistanceSpec {
            reference_position,
            reference_velocity,
            start: r.start,
            target: r.goal,
            stiffness: a.stiffness,
            damping: self.config.assistance_damping,
            side_stiffness: self.side_stiffness(a.stiffness),
        })
    }

    /// One haptic step: takes the hand, returns the assistance force (N) to render and appends any
    /// events to `events` (caller-owned, so a reused buffer does not allocate).
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> [f64; 3] {
        if self.done {
            return [0.0; 3];
        }
        if self.time == 0.0 && self.current == 0 && self.recorded_time.is_empty() {
            self.begin_reach(events);
        }
        let Some(r) = self.reaches.get(self.current).cloned() else {
            return [0.0; 3];
        };
        let a = self.assistance[r.direction];
        let elapsed = self.time - self.reach_started;
        let (x_m, _, _) = self.reference.sample(elapsed);
        // In-plane axes that do not move in this reach get the reach's stiffness as side spring;
        // the out-of-plane axis gets the stiff spring of 004.
        let out_of_plane = match self.config.layout {
            ClockLayout::Planar => 2,
            ClockLayout::Spatial => 1,
        };
        let mut force = [0.0; 3];
        for axis in 0..3 {
            let side = if axis == out_of_plane {
                self.config.out_of_plane_stiffness
            } else {
                a.stiffness
            };
            let law = DeadBandAssistance::new(DeadBandParams {
                stiffness: a.stiffness,
                damping: self.config.assistance_damping,
                side_stiffness: side,
                side_damping: self.config.assistance_damping,
                ..DeadBandParams::default()
            });
            if let Ok(law) = law {
                let mut state = [self.dead_band[axis]];
                force[axis] = law.step(
                    &mut state,
                    &[hand.position[axis]],
                    &[hand.velocity[axis]],
                    &[x_m[axis]],
                    &[r.start[axis]],
                    &[r.goal[axis]],
                )[0];
                self.dead_band[axis] = state[0];
            }
        }
        if self.recorded_time.len() < self.recorded_time.capacity() {
            self.recorded_time.push(elapsed);
            self.recorded_position.push(hand.position);
        }
        // Reached: within tolerance for the dwell time.
        let distance = crate::metrics::trajectory::norm(&crate::metrics::trajectory::sub(
            &hand.position,
            &r.goal,
        ));
        let mut finished = false;
        if distance <= self.config.target_tolerance {
            let since = *self.inside_since.get_or_insert(self.time);
            self.path_done = true;
            if self.time - since >= self.config.dwell {
                self.reached += 1;
                self.last_reached = Some((r.goal, self.time));
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetReached {
                        reach: self.current,
                        duration: elapsed,
                    },
                });
                finished = true;
            }
        } else {
            self.inside_since = None;
        }
        if !finished && elapsed >= self.config.timeout_factor * a.movement_time {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::ReachTimedOut {
                    reach: self.current,
                },
            });
            finished = true;
        }
        if finished {
            self.adapt(events);
            self.current += 1;
            if self.current >= self.reaches.len() {
                self.done = true;
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::Completed {
                        reached: self.reached,
                        total: self.reaches.len(),
                    },
                });
            } else {
                self.time += self.config.dt;
                self.begin_reach(events);
                return force;
            }
        }
        self.time += self.config.dt;
        force
    }

    /// The minimum-jerk reference of the current reach now: position (m) and velocity (m/s).
    pub fn reference(&self) -> ([f64; 3], [f64; 3]) {
        let (p, v, _) = self.reference.sample(self.time - self.reach_started);
        (p, v)
    }

    /// What to draw now.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let mut items = Vec::with_capacity(self.targets.len() + 3);
        let active = self.reaches.get(self.current);
        let radius = self.config.target_tolerance.max(0.01);
        // The target waiting to be reached pulses from when it is shown.
        let waiting = crate::effects::pulse(radius, self.time - self.reach_started);
        for (i, (name, p)) in self.targets.iter().enumerate() {
            let is_active = active.is_some_and(|r| r.outward && r.direction == i);
            items.push(SceneItem {
                name: format!("target_{name}"),
                shape: Shape::Sphere {
                    radius: if is_active { waiting } else { radius },
                },
                position: *p,
                colour: if is_active {
                    Colour::TARGET
                } else {
                    Colour::INACTIVE
                },
                material: Default::default(),
            });
        }
        let centre_active = active.is_some_and(|r| !r.outward);
        items.push(SceneItem {
            name: "centre".into(),
            shape: Shape::Sphere {
                radius: if centre_active { waiting } else { radius },
            },
            position: self.config.centre,
            colour: if centre_active {
                Colour::TARGET
            } else {
                Colour::INACTIVE
            },
            material: Default::default(),
        });
        if let Some(r) = active {
            items.push(SceneItem {
                name: "path".into(),
                shape: Shape::Segment {
                    from: r.start,
                    to: r.goal,
                    width: 0.004,
                },
                position: r.start,
                colour: if self.path_done {
                    Colour::PATH_DONE
                } else {
                    Colour::PATH_PENDING
                },
                material: Default::default(),
            });
        }
        if let Some((at, when)) = self.last_reached {
            let plane = match self.config.layout {
                ClockLayout::Planar => 0,
                ClockLayout::Spatial => 1,
            };
            items.extend(crate::effects::burst(at, radius, self.time - when, plane));
        }
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere { radius: 0.008 },
            position: hand.position,
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let text = if self.done {
            vec![
                Phrase::new("clock-done")
                    .count("reached", self.reached)
                    .count("total", self.reaches.len()),
            ]
        } else {
            vec![
                Phrase::new("clock-reach")
                    .count("current", self.current + 1)
                    .count("total", self.reaches.len()),
            ]
        };
        Scene {
            items,
            text,
            camera: match self.config.layout {
                ClockLayout::Planar => crate::scene::CameraPreset::Top,
                ClockLayout::Spatial => crate::scene::CameraPreset::Perspective,
            },
        }
    }
}

impl crate::game::Game for ClockGame {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Clock
    }

    fn arm(&self) -> Option<&crate::body::ArmGeometry> {
        Some(&self.arm)
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        ClockGame::step(self, hand, events);
        crate::game::GameOutput {
            frame: None,
            assistance: self.assistance_spec(),
        }
    }

    fn scene(&self, hand: &HandState) -> Scene {
        ClockGame::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        ClockGame::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        (self.reached(), self.total_reaches())
    }

    fn repetition(&self) -> (usize, usize) {
        let total = self.total_reaches();
        (self.current.min(total), total)
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        self.assistance_spec().map(|s| s.target)
    }
}

#[cfg(test)]
mod tests;
