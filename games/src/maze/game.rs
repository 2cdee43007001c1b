//! The maze as a haptic game: its walls are obstacles of a planar [`HapticWorld`], the hand's proxy
//! cannot pass through them and the hand feels them (coupling + wall planes rendered by the device
//! within its limits); optional assist-as-needed guidance pulls the proxy along the way to the
//! goal when the hand stalls. Score: [`maze_score`] from time, wall contacts and path length.

use super::{Maze, MazeConfig, maze_score};
use crate::clock::{ConfigError, HandState, Side};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use crate::world::{ProxySetup, proxy_world, world_error};
use rehab_physics::haptic_world::{HandleMotion, HapticFrame, HapticWorld, ObstacleShape};

/// Height of the wall boxes, m (only drawn; the proxy moves in the plane).
const WALL_HEIGHT: f64 = 0.03;
/// A contact ends after this long without touching, s (so sliding along a wall is one contact).
const CONTACT_RELEASE: f64 = 0.05;

/// How a maze ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MazeOutcome {
    /// Whether the goal was reached.
    pub solved: bool,
    /// Time taken, s.
    pub time: f64,
    /// Wall contacts.
    pub wall_contacts: u32,
    /// Path length of the proxy, m.
    pub path_length: f64,
    /// Length of the solution through cell centres, m.
    pub solution_length: f64,
    /// Deepest penetration of the proxy into a wall seen, m (≥ 0).
    pub max_penetration: f64,
    /// Time with guidance engaged, s.
    pub guided_time: f64,
    /// The score, 0–1.
    pub score: f64,
}

/// The maze game.
#[derive(Debug)]
pub struct MazeGame {
    maze: Maze,
    world: HapticWorld,
    time: f64,
    last_proxy: [f64; 3],
    path_length: f64,
    wall_contacts: u32,
    touching: bool,
    last_touch: f64,
    /// The wall the hand touches (or last touched), lit in the scene.
    touched_wall: Option<usize>,
    max_penetration: f64,
    /// Fewest steps to the goal reached so far, and when (stall detection).
    best_progress: (u32, f64),
    guiding_to: Option<(u32, u32)>,
    guided_time: f64,
    started: bool,
    outcome: Option<MazeOutcome>,
    frame: HapticFrame,
}

impl MazeGame {
    /// Generates the maze and builds its haptic world: every wall a box, the proxy at the start.
    pub fn new(config: MazeConfig) -> Result<Self, ConfigError> {
        let maze = Maze::generate(config)?;
        let c = maze.config().clone();
        let (start, _) = maze.start_and_goal();
        let mut world = proxy_world(
            "maze",
            &ProxySetup {
                dt: c.dt,
                radius: c.proxy_radius,
                coupling_stiffness: c.coupling_stiffness,
                coupling_damping: c.coupling_damping,
                planar: Some(c.plane_height),
                start: [start[0], start[1], c.plane_height],
            },
        )?;
        let half_thickness = c.wall_thickness / 2.0;
        for wall in maze.walls() {
            let centre = [
                (wall.from[0] + wall.to[0]) / 2.0,
                (wall.from[1] + wall.to[1]) / 2.0,
                c.plane_height,
            ];
            let length =
                ((wall.to[0] - wall.from[0]).powi(2) + (wall.to[1] - wall.from[1]).powi(2)).sqrt();
            // Walls are axis-aligned; each box spans its segment plus the corner squares.
            let along_x = (wall.to[0] - wall.from[0]).abs() > (wall.to[1] - wall.from[1]).abs();
            let half_length = length / 2.0 + half_thickness;
            let half_extents = if along_x {
                [half_length, half_thickness, WALL_HEIGHT / 2.0]
            } else {
                [half_thickness, half_length, WALL_HEIGHT / 2.0]
            };
            world
                .add_obstacle(
                    ObstacleShape::Cuboid { half_extents },
                    centre,
                    c.wall_stiffness,
                )
                .map_err(world_error("maze"))?;
        }
        let start3 = [start[0], start[1], c.plane_height];
        Ok(Self {
            maze,
            world,
            time: 0.0,
            last_proxy: start3,
            path_length: 0.0,
            wall_contacts: 0,
            touching: false,
            last_touch: f64::NEG_INFINITY,
            touched_wall: None,
            max_penetration: 0.0,
            best_progress: (u32::MAX, 0.0),
            guiding_to: None,
            guided_time: 0.0,
            started: false,
            outcome: None,
            frame: HapticFrame::default(),
        })
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The haptic world (what it contains, for the renderer and tests).
    pub fn world(&self) -> &HapticWorld {
        &self.world
    }

    /// The start position in device coordinates, m (where the hand should be at the start).
    pub fn start_position(&self) -> [f64; 3] {
        self.mirror_point(self.layout_start())
    }

    /// The goal position in device coordinates, m.
    pub fn goal_position(&self) -> [f64; 3] {
        self.mirror_point(self.layout_goal())
    }

    /// The maze is laid out for the right arm; the left arm plays it mirrored about x = 0. Hand
    /// state comes in and frames and scenes go out through this mirror.
    fn mirrored(&self) -> bool {
        self.maze.config().side == Side::Left
    }

    fn mirror_point(&self, p: [f64; 3]) -> [f64; 3] {
        if self.mirrored() {
            [-p[0], p[1], p[2]]
        } else {
            p
        }
    }

    fn layout_start(&self) -> [f64; 3] {
        let (s, _) = self.maze.start_and_goal();
        [s[0], s[1], self.maze.config().plane_height]
    }

    fn layout_goal(&self) -> [f64; 3] {
        let (_, g) = self.maze.start_and_goal();
        [g[0], g[1], self.maze.config().plane_height]
    }

    /// Whether the game is over.
    pub fn is_done(&self) -> bool {
        self.outcome.is_some()
    }

    /// The result, once over.
    pub fn outcome(&self) -> Option<&MazeOutcome> {
        self.outcome.as_ref()
    }

    /// Wall contacts so far.
    pub fn wall_contacts(&self) -> u32 {
        self.wall_contacts
    }

    /// Whether guidance pulls now.
    pub fn guiding(&self) -> bool {
        self.guiding_to.is_some()
    }

    /// The last haptic frame.
    pub fn frame(&self) -> &HapticFrame {
        &self.frame
    }

    /// One haptic step from the hand's state (device coordinates): steps the world, then the
    /// rules. Returns the frame the device renders.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let frame = if self.mirrored() {
            let mut h = *hand;
            h.position[0] = -h.position[0];
            h.velocity[0] = -h.velocity[0];
            self.step_layout(&h, events).mirrored_x()
        } else {
            self.step_layout(hand, events)
        };
        self.frame = frame;
        frame
    }

    fn step_layout(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        let c = self.maze.config().clone();
        if !self.started {
            self.started = true;
            // A hand already in the start cell takes its proxy there: no jerk at the start.
            let (start, _) = self.maze.start_and_goal();
            let free = c.corridor_width / 2.0 - c.proxy_radius;
            if (hand.position[0] - start[0]).abs() < free
                && (hand.position[1] - start[1]).abs() < free
            {
                self.world.reset_proxy(hand.position);
                self.last_proxy = self.world.proxy_position();
            }
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::TargetShown {
                    reach: 0,
                    direction: "goal".into(),
                },
            });
        }
        self.update_guidance(&c);
        let frame = self.world.step(&HandleMotion {
            position: hand.position,
            velocity: hand.velocity,
        });
        if self.outcome.is_some() {
            return frame;
        }
        self.time += c.dt;
        if self.guiding_to.is_some() {
            self.guided_time += c.dt;
        }
        let p = frame.proxy_position;
        self.path_length +=
            ((p[0] - self.last_proxy[0]).powi(2) + (p[1] - self.last_proxy[1]).powi(2)).sqrt();
        self.last_proxy = p;
        // Contacts: one per touch, however long it slides; penetration from the planes' gaps.
        if frame.plane_count > 0 {
            if !self.touching {
                self.touching = true;
                self.wall_contacts += 1;
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::Collision {
                        object: "wall".into(),
                    },
                });
            }
            self.last_touch = self.time;
            self.touched_wall = self.nearest_wall(p);
            for plane in frame.planes() {
                self.max_penetration = self.max_penetration.max(-plane.gap);
            }
        } else if self.touching && self.time - self.last_touch > CONTACT_RELEASE {
            self.touching = false;
        }
        let goal = self.layout_goal();
        let at_goal = distance2(p, [goal[0], goal[1]]) < c.corridor_width / 2.0;
        if at_goal || self.time >= c.time_limit {
            self.finish(at_goal, events);
        }
        frame
    }

    fn update_guidance(&mut self, c: &MazeConfig) {
        if c.guidance_stiffness <= 0.0 || self.outcome.is_some() {
            self.world.set_proxy_external_force([0.0; 3]);
            return;
        }
        // Stalled: the proxy has come no cell closer to the goal for `guidance_delay` (a speed
        // test would be fooled by tremor, a distance test by drifting back and forth).
        let p = self.world.proxy_position();
        let here = self.maze.cell_at([p[0], p[1]]);
        let steps = self.maze.steps_to_goal(here.0, here.1);
        if steps < self.best_progress.0 {
            self.best_progress = (steps, self.time);
        }
        if let Some((column, row)) = self.guiding_to
            && distance2(p, self.maze.cell_centre(column, row)) < c.corridor_width / 4.0
        {
            // Reached the middle of the cell it was pulled to: let the patient try again.
            self.guiding_to = None;
            self.best_progress.1 = self.time;
        }
        if self.guiding_to.is_none() && self.time - self.best_progress.1 >= c.guidance_delay {
            let next = self.maze.next_toward_goal(here.0, here.1);
            if next != here {
                self.guiding_to = Some(next);
            }
        }
        let force = match self.guiding_to {
            Some((column, row)) => {
                let t = self.maze.cell_centre(column, row);
                let d = [t[0] - p[0], t[1] - p[1]];
                let f = [c.guidance_stiffness * d[0], c.guidance_stiffness * d[1]];
                let size = (f[0] * f[0] + f[1] * f[1]).sqrt();
                let scale = if size > c.guidance_max_force {
                    c.guidance_max_force / size
                } else {
                    1.0
                };
                [f[0] * scale, f[1] * scale, 0.0]
            }
            None => [0.0; 3],
        };
        self.world.set_proxy_external_force(force);
    }

    fn finish(&mut self, solved: bool, events: &mut Vec<GameEvent>) {
        let c = self.maze.config();
        let solution_length = self.maze.solution_length();
        let reference_time = solution_length / c.reference_speed;
        let score = if solved {
            maze_score(
                self.time,
                reference_time,
                self.wall_contacts,
                self.path_length,
                solution_length,
            )
        } else {
            0.0
        };
        let outcome = MazeOutcome {
            solved,
            time: self.time,
            wall_contacts: self.wall_contacts,
            path_length: self.path_length,
            solution_length,
            max_penetration: self.max_penetration,
            guided_time: self.guided_time,
            score,
        };
        self.world.set_proxy_external_force([0.0; 3]);
        events.push(GameEvent {
            time: self.time,
            kind: if solved {
                EventKind::TargetReached {
                    reach: 0,
                    duration: self.time,
                }
            } else {
                EventKind::ReachTimedOut { reach: 0 }
            },
        });
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Score {
                what: "maze".into(),
                score,
            },
        });
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Completed {
                reached: usize::from(solved),
                total: 1,
            },
        });
        self.outcome = Some(outcome);
    }

    /// The wall nearest to `p` (m) in the plane.
    fn nearest_wall(&self, p: [f64; 3]) -> Option<usize> {
        let distance = |from: [f64; 2], to: [f64; 2]| {
            let d = [to[0] - from[0], to[1] - from[1]];
            let length2 = d[0] * d[0] + d[1] * d[1];
            let t = if length2 > 0.0 {
                (((p[0] - from[0]) * d[0] + (p[1] - from[1]) * d[1]) / length2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            distance2(p, [from[0] + t * d[0], from[1] + t * d[1]])
        };
        self.maze
            .walls()
            .iter()
            .enumerate()
            .map(|(i, w)| (i, distance(w.from, w.to)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// What to draw: walls (the one the hand touches lit), start, goal, the proxy as the hand,
    /// and the way ahead while guiding.
    pub fn scene(&self) -> Scene {
        let c = self.maze.config();
        let z = c.plane_height;
        let mut items = Vec::new();
        for (i, wall) in self.maze.walls().iter().enumerate() {
            let colour = if self.touched_wall == Some(i) {
                crate::effects::wall_glow(Colour::WALL, self.time - self.last_touch)
            } else {
                Colour::WALL
            };
            items.push(SceneItem {
                name: format!("wall_{i}"),
                shape: Shape::Segment {
                    from: [wall.from[0], wall.from[1], z],
                    to: [wall.to[0], wall.to[1], z],
                    width: c.wall_thickness,
                },
                position: [wall.from[0], wall.from[1], z],
                colour,
                material: Default::default(),
            });
        }
        items.push(SceneItem {
            name: "start".into(),
            shape: Shape::Sphere {
                radius: c.corridor_width / 3.0,
            },
            position: self.layout_start(),
            colour: Colour::INACTIVE,
            material: Default::default(),
        });
        items.push(SceneItem {
            name: "goal".into(),
            shape: Shape::Sphere {
                radius: c.corridor_width / 2.0,
            },
            position: self.layout_goal(),
            colour: Colour::GOAL,
            material: Default::default(),
        });
        if let Some((column, row)) = self.guiding_to {
            let p = self.world.proxy_position();
            let t = self.maze.cell_centre(column, row);
            items.push(SceneItem {
                name: "guidance".into(),
                shape: Shape::Segment {
                    from: p,
                    to: [t[0], t[1], z],
                    width: 0.003,
                },
                position: p,
                colour: Colour::PATH_PENDING,
                material: Default::default(),
            });
        }
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere {
                radius: c.proxy_radius,
            },
            position: self.world.proxy_position(),
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let text = match &self.outcome {
            Some(o) if o.solved => vec![
                Phrase::new("maze-solved")
                    .number("score", o.score * 100.0, 0)
                    .count("touches", o.wall_contacts),
            ],
            Some(_) => vec![Phrase::new("maze-time-up")],
            None => vec![Phrase::new("maze-find")],
        };
        let scene = Scene {
            items,
            text,
            camera: CameraPreset::Top,
        };
        if self.mirrored() {
            scene.mirrored_x()
        } else {
            scene
        }
    }
}

/// Distance in the plane, m.
fn distance2(p: [f64; 3], q: [f64; 2]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

impl crate::game::Game for MazeGame {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Maze
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(MazeGame::step(self, hand, events))
    }

    fn scene(&self, _hand: &HandState) -> Scene {
        MazeGame::scene(self)
    }

    fn is_done(&self) -> bool {
        MazeGame::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        (usize::from(MazeGame::is_done(self)), 1)
    }

    /// The centre of the next cell on the way to the goal from the proxy's cell.
    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        let p = self.frame().proxy_position;
        let mirror = if self.maze().config().side == Side::Left {
            -1.0
        } else {
            1.0
        };
        let here = self.maze().cell_at([mirror * p[0], p[1]]);
        let next = self.maze().next_toward_goal(here.0, here.1);
        let c = self.maze().cell_centre(next.0, next.1);
        Some([mirror * c[0], c[1], self.maze().config().plane_height])
    }
}

#[cfg(test)]
#[path = "game_tests.rs"]
mod tests;
