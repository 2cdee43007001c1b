//! A brick breaker whose paddle is the foot, for the one-axis bedside robot (003 §1.2.2: its
//! precursor had "brick breaker", "with a virtual wall rendered as force on the foot"). The paddle
//! is the proxy of a haptic world with a wall at each end of the field: the patient feels the walls
//! on the foot. The ball flies in the screen's plane (x: the axis, y: up the screen), bounces off
//! the side walls, the top and the paddle, and breaks a brick it hits. Where it meets the paddle
//! sets where it goes (the classic rule: the paddle's centre sends it straight up, its ends at
//! 60°).
//!
//! The source names the game only. Chosen (all fields): a field 0.16 m wide (the virtual patient
//! covers it in 1.5 s within the bedside robot's 0.23 m/s speed stop), two rows of four bricks, a
//! ball at 0.10 m/s, five misses allowed, three minutes at most.

use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::game::{Game, GameKind, GameOutput};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use crate::world::{ProxySetup, first_axis_handle, proxy_world, world_error};
use rehab_physics::haptic_world::{HapticWorld, ObstacleShape};
use serde::{Deserialize, Serialize};

const GAME: &str = "bricks";
/// Steepest bounce off the paddle's end, rad from straight up.
const MAX_BOUNCE: f64 = std::f64::consts::FRAC_PI_3;
/// Half thickness of the side walls, m.
const WALL_HALF_THICKNESS: f64 = 0.01;
/// The ball is served this long after the start or a miss, s.
const SERVE_DELAY: f64 = 1.0;
/// Gap between bricks, m.
const BRICK_GAP: f64 = 0.004;

/// Configuration of the brick breaker (`game = "bricks"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BricksConfig {
    /// The paddle's centre moves within ±this of `centre` on the axis, m (0.03–0.25). Default
    /// 0.08 m.
    pub field_half_width: f64,
    /// Centre of the field on the axis, m (−0.2–0.2). Default 0.
    pub centre: f64,
    /// Half the paddle's width, m (0.01–0.08). Default 0.025 m.
    pub paddle_half_width: f64,
    /// Height of the field above the paddle (up the screen), m (0.1–0.6). Default 0.25 m.
    pub field_height: f64,
    /// Rows of bricks (1–6). Default 2.
    pub rows: u32,
    /// Bricks per row (1–10). Default 4.
    pub columns: u32,
    /// Ball speed, m/s (0.03–0.5). Default 0.10 m/s.
    pub ball_speed: f64,
    /// Ball radius, m (0.004–0.03). Default 0.008 m.
    pub ball_radius: f64,
    /// Misses allowed before the game ends (1–20). Default 5.
    pub misses_allowed: u32,
    /// The game ends after this long, s (10–900). Default 180 s.
    pub time_limit: f64,
    /// Stiffness of the side walls the foot feels, N/m (100–10000). Default 2000 N/m.
    pub wall_stiffness: f64,
    /// Proxy (paddle) radius in the haptic world, m. Default 0.006 m.
    pub proxy_radius: f64,
    /// Coupling stiffness, N/m. Default 2000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m. Default 20 N·s/m.
    pub coupling_damping: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for BricksConfig {
    fn default() -> Self {
        Self {
            field_half_width: 0.08,
            centre: 0.0,
            paddle_half_width: 0.025,
            field_height: 0.25,
            rows: 2,
            columns: 4,
            ball_speed: 0.10,
            ball_radius: 0.008,
            misses_allowed: 5,
            time_limit: 180.0,
            wall_stiffness: 2000.0,
            proxy_radius: 0.006,
            coupling_stiffness: 2000.0,
            coupling_damping: 20.0,
            dt: 0.001,
        }
    }
}

impl BricksConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("field_half_width", self.field_half_width, 0.03, 0.25)?;
        range("centre", self.centre, -0.2, 0.2)?;
        range("paddle_half_width", self.paddle_half_width, 0.01, 0.08)?;
        range("field_height", self.field_height, 0.1, 0.6)?;
        range("rows", f64::from(self.rows), 1.0, 6.0)?;
        range("columns", f64::from(self.columns), 1.0, 10.0)?;
        range("ball_speed", self.ball_speed, 0.03, 0.5)?;
        range("ball_radius", self.ball_radius, 0.004, 0.03)?;
        range("misses_allowed", f64::from(self.misses_allowed), 1.0, 20.0)?;
        range("time_limit", self.time_limit, 10.0, 900.0)?;
        range("wall_stiffness", self.wall_stiffness, 100.0, 10_000.0)?;
        range("proxy_radius", self.proxy_radius, 0.002, 0.03)?;
        range(
            "coupling_stiffness",
            self.coupling_stiffness,
            100.0,
            10_000.0,
        )?;
        range("coupling_damping", self.coupling_damping, 0.0, 500.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        Ok(())
    }

    /// Half the width the ball flies in, m: the paddle's range plus its half width.
    fn ball_half_width(&self) -> f64 {
        self.field_half_width + self.paddle_half_width
    }

    /// The bricks' rectangles (centre x and y, half width and half height), m, in the top third
    /// of the field, row by row from the top.
    pub fn bricks(&self) -> Vec<Brick> {
        let width = 2.0 * self.ball_half_width() / f64::from(self.columns);
        let height = 0.03;
        let mut out = Vec::new();
        for row in 0..self.rows {
            for column in 0..self.columns {
                out.push(Brick {
                    x: self.centre - self.ball_half_width() + width * (f64::from(column) + 0.5),
                    y: self.field_height - 0.03 - height * (f64::from(row) + 0.5),
                    half_width: width / 2.0 - BRICK_GAP,
                    half_height: height / 2.0 - BRICK_GAP,
                });
            }
        }
        out
    }
}

/// One brick, m (x on the axis, y up the screen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brick {
    /// Centre on the axis.
    pub x: f64,
    /// Centre up the screen.
    pub y: f64,
    /// Half width.
    pub half_width: f64,
    /// Half height.
    pub half_height: f64,
}

/// The brick breaker.
#[derive(Debug)]
pub struct BricksGame {
    config: BricksConfig,
    world: HapticWorld,
    time: f64,
    bricks: Vec<Brick>,
    standing: Vec<bool>,
    /// Ball position (x, y) and velocity, m and m/s; `None` while waiting to be served.
    ball: Option<([f64; 2], [f64; 2])>,
    serve_at: f64,
    serves: u32,
    paddle: f64,
    misses: u32,
    hits: u32,
    aim: f64,
    started: bool,
    done: bool,
    touching_wall: bool,
}

impl BricksGame {
    /// Builds the field: the paddle's world with its two side walls, and the bricks.
    pub fn new(config: BricksConfig) -> Result<Self, ConfigError> {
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
                start: [c.centre, 0.0, 0.0],
            },
        )?;
        // The proxy's centre stops at ±field_half_width.
        for side in [-1.0, 1.0] {
            let x = c.centre + side * (c.field_half_width + c.proxy_radius + WALL_HALF_THICKNESS);
            world
                .add_obstacle(
                    ObstacleShape::Cuboid {
                        half_extents: [WALL_HALF_THICKNESS, 0.1, 0.05],
                    },
                    [x, 0.0, 0.0],
                    c.wall_stiffness,
                )
                .map_err(world_error(GAME))?;
        }
        let bricks = config.bricks();
        let standing = vec![true; bricks.len()];
        let centre = config.centre;
        Ok(Self {
            config,
            world,
            time: 0.0,
            bricks,
            standing,
            ball: None,
            serve_at: SERVE_DELAY,
            serves: 0,
            paddle: centre,
            misses: 0,
            hits: 0,
            aim: centre,
            started: false,
            done: false,
            touching_wall: false,
        })
    }

    /// Bricks still standing.
    pub fn bricks_left(&self) -> usize {
        self.standing.iter().filter(|s| **s).count()
    }

    /// Balls missed.
    pub fn misses(&self) -> u32 {
        self.misses
    }

    /// Bounces off the paddle.
    pub fn hits(&self) -> u32 {
        self.hits
    }

    /// Serves the ball from above the paddle, alternately 20° to the right and to the left.
    fn serve(&mut self) {
        let angle = if self.serves.is_multiple_of(2) {
            0.35
        } else {
            -0.35
        };
        self.serves += 1;
        let s = self.config.ball_speed;
        self.ball = Some((
            [self.paddle, self.config.ball_radius],
            [s * f64::sin(angle), s * f64::cos(angle)],
        ));
    }

    /// Where a ball at `p` flying with `v` (downwards) crosses the paddle's line, m on the axis,
    /// with the side walls' reflections.
    fn landing(&self, p: [f64; 2], v: [f64; 2]) -> f64 {
        let c = &self.config;
        if v[1] >= 0.0 {
            return p[0];
        }
        let t = (p[1] - c.ball_radius) / -v[1];
        let lo = c.centre - c.ball_half_width() + c.ball_radius;
        let hi = c.centre + c.ball_half_width() - c.ball_radius;
        reflect_into(p[0] + v[0] * t, lo, hi)
    }

    /// A good player's paddle position for the ball `(p, v)` coming down: under its landing point,
    /// offset so that the bounce heads for the nearest standing brick.
    fn plan_aim(&mut self, p: [f64; 2], v: [f64; 2]) {
        let c = &self.config;
        let land = self.landing(p, v);
        let target = self
            .bricks
            .iter()
            .zip(&self.standing)
            .filter(|(_, s)| **s)
            .map(|(b, _)| b)
            .min_by(|a, b| (a.x - land).abs().total_cmp(&(b.x - land).abs()));
        let offset = target.map_or(0.0, |b| {
            let angle = ((b.x - land) / b.y.max(0.01))
                .atan()
                .clamp(-0.8 * MAX_BOUNCE, 0.8 * MAX_BOUNCE);
            angle / MAX_BOUNCE * (c.paddle_half_width + c.ball_radius)
        });
        self.aim =
            (land - offset).clamp(c.centre - c.field_half_width, c.centre + c.field_half_width);
    }

    /// One step of the ball: walls, bricks, the paddle's line.
    fn step_ball(&mut self, events: &mut Vec<GameEvent>) {
        let Some((mut p, mut v)) = self.ball else {
            if self.time >= self.serve_at {
                self.serve();
            }
            return;
        };
        let c = self.config.clone();
        let dt = c.dt;
        p[0] += v[0] * dt;
        p[1] += v[1] * dt;
        let (lo, hi) = (
            c.centre - c.ball_half_width() + c.ball_radius,
            c.centre + c.ball_half_width() - c.ball_radius,
        );
        let mut turned_down = false;
        if p[0] < lo || p[0] > hi {
            v[0] = -v[0];
            p[0] = p[0].clamp(lo, hi);
        }
        if p[1] > c.field_height - c.ball_radius && v[1] > 0.0 {
            v[1] = -v[1];
            turned_down = true;
        }
        let hit = self.bricks.iter().zip(&self.standing).position(|(b, s)| {
            *s && (p[0] - b.x).abs() <= b.half_width + c.ball_radius
                && (p[1] - b.y).abs() <= b.half_height + c.ball_radius
        });
        if let Some(i) = hit {
            if let Some(s) = self.standing.get_mut(i) {
                *s = false;
            }
            let reach = self.bricks.len() - self.bricks_left() - 1;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::TargetReached {
                    reach,
                    duration: self.time,
                },
            });
            if v[1] > 0.0 {
                v[1] = -v[1];
                turned_down = true;
            } else {
                v[0] = -v[0];
            }
        }
        if v[1] < 0.0 && p[1] <= c.ball_radius {
            let offset = p[0] - self.paddle;
            let reach = c.paddle_half_width + c.ball_radius;
            if offset.abs() <= reach {
                let angle = offset / reach * MAX_BOUNCE;
                v = [c.ball_speed * angle.sin(), c.ball_speed * angle.cos()];
                p[1] = c.ball_radius;
                self.hits += 1;
            } else {
                self.misses += 1;
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::ReachTimedOut {
                        reach: self.hits as usize,
                    },
                });
                self.ball = None;
                self.serve_at = self.time + SERVE_DELAY;
                return;
            }
        }
        self.ball = Some((p, v));
        if turned_down {
            self.plan_aim(p, v);
        }
    }

    fn finish(&mut self, events: &mut Vec<GameEvent>) {
        self.done = true;
        self.ball = None;
        let total = self.bricks.len();
        let reached = total - self.bricks_left();
        events.push(GameEvent::score(
            self.time,
            GAME,
            reached as f64 / total as f64,
        ));
        events.push(GameEvent::completed(self.time, reached, total));
    }
}

/// `x` folded into `[lo, hi]` as a ball bouncing between two walls is.
fn reflect_into(x: f64, lo: f64, hi: f64) -> f64 {
    let width = hi - lo;
    if width <= 0.0 || !x.is_finite() {
        return lo;
    }
    let period = 2.0 * width;
    let u = (x - lo).rem_euclid(period);
    lo + if u > width { period - u } else { u }
}

impl Game for BricksGame {
    fn kind(&self) -> GameKind {
        GameKind::Bricks
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput {
        if !self.started {
            self.started = true;
            // Inside the walls, wherever the foot is.
            let c = &self.config;
            let x = hand.position[0]
                .clamp(c.centre - c.field_half_width, c.centre + c.field_half_width);
            self.world.reset_proxy([x, 0.0, 0.0]);
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::TargetShown {
                    reach: 0,
                    direction: "bricks".into(),
                },
            });
        }
        self.time += self.config.dt;
        let frame = self.world.step(&first_axis_handle(hand));
        self.paddle = frame.proxy_position[0];
        let touching = !frame.planes().is_empty();
        if touching && !self.touching_wall {
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Collision {
                    object: "wall".into(),
                },
            });
        }
        self.touching_wall = touching;
        if !self.done {
            self.step_ball(events);
            if self.bricks_left() == 0
                || self.misses >= self.config.misses_allowed
                || self.time >= self.config.time_limit
            {
                self.finish(events);
            }
        }
        GameOutput::frame(frame)
    }

    fn scene(&self, hand: &HandState) -> Scene {
        let c = &self.config;
        let half = c.ball_half_width();
        // The screen's plane is the floor plane of the scene (x: the axis, y: up the screen).
        let mut items = vec![SceneItem {
            name: "field".into(),
            shape: Shape::Cuboid {
                half_extents: [half, c.field_height / 2.0, 0.002],
            },
            position: [c.centre, c.field_height / 2.0, -0.01],
            colour: Colour::TABLE,
            material: Material::WOOD,
        }];
        for side in [-1.0, 1.0] {
            items.push(SceneItem {
                name: format!("wall_{}", if side < 0.0 { "left" } else { "right" }),
                shape: Shape::Cuboid {
                    half_extents: [0.004, c.field_height / 2.0, 0.01],
                },
                position: [c.centre + side * (half + 0.004), c.field_height / 2.0, 0.0],
                colour: Colour::WALL,
                material: Default::default(),
            });
        }
        for (i, (b, standing)) in self.bricks.iter().zip(&self.standing).enumerate() {
            if *standing {
                items.push(SceneItem {
                    name: format!("brick_{i}"),
                    shape: Shape::Cuboid {
                        half_extents: [b.half_width, b.half_height, 0.008],
                    },
                    position: [b.x, b.y, 0.0],
                    colour: Colour::TARGET,
                    material: Material::PLASTIC,
                });
            }
        }
        items.push(SceneItem {
            name: "paddle".into(),
            shape: Shape::Cuboid {
                half_extents: [c.paddle_half_width, 0.006, 0.008],
            },
            position: [self.paddle, -0.006, 0.0],
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        if let Some((p, _)) = self.ball {
            items.push(SceneItem {
                name: "ball".into(),
                shape: Shape::Sphere {
                    radius: c.ball_radius,
                },
                position: [p[0], p[1], 0.0],
                colour: Colour::PATH_DONE,
                material: Default::default(),
            });
        }
        let _ = hand;
        let text = if self.done {
            Phrase::new("bricks-done")
                .count("broken", self.bricks.len() - self.bricks_left())
                .count("total", self.bricks.len())
        } else {
            Phrase::new("bricks-catch").count("left", self.bricks_left())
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
        (self.bricks.len() - self.bricks_left(), self.bricks.len())
    }

    /// Under where the ball will come down, offset to send it to the nearest brick; before the
    /// first serve and after a miss, the field's centre line where the ball is served.
    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some([self.aim, 0.0, 0.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflections_fold_into_the_field() {
        assert!((reflect_into(0.5, 0.0, 1.0) - 0.5).abs() < 1e-12);
        assert!((reflect_into(1.25, 0.0, 1.0) - 0.75).abs() < 1e-12);
        assert!((reflect_into(-0.25, 0.0, 1.0) - 0.25).abs() < 1e-12);
        assert!((reflect_into(2.25, 0.0, 1.0) - 0.25).abs() < 1e-12);
    }

    /// A paddle that follows the game's own aim exactly (an ideal player).
    fn play(config: BricksConfig, follow: bool) -> BricksGame {
        let mut game = BricksGame::new(config).unwrap();
        let mut hand = HandState::default();
        let mut events = Vec::new();
        let dt = game.config.dt;
        for _ in 0..(game.config.time_limit / dt) as usize + 10 {
            if game.is_done() {
                break;
            }
            if follow {
                let aim = game.patient_aim(&hand, game.time).unwrap()[0];
                let step = (aim - hand.position[0]).clamp(-0.2 * dt, 0.2 * dt);
                hand.position[0] += step;
                hand.velocity[0] = step / dt;
            }
            game.step(&hand, &mut events);
        }
        game
    }

    #[test]
    fn a_player_who_follows_the_ball_clears_the_bricks_and_one_who_does_not_misses() {
        let good = play(BricksConfig::default(), true);
        assert!(good.is_done());
        assert_eq!(good.bricks_left(), 0, "misses {}", good.misses());
        let idle = play(BricksConfig::default(), false);
        assert!(idle.is_done());
        assert_eq!(idle.misses(), BricksConfig::default().misses_allowed);
    }

    #[test]
    fn the_walls_stop_the_paddle_at_the_field_edge() {
        let mut game = BricksGame::new(BricksConfig::default()).unwrap();
        let mut events = Vec::new();
        let hand = HandState {
            position: [0.15, 0.0, 0.0],
            ..HandState::default()
        };
        let mut planes = 0;
        for _ in 0..500 {
            let out = game.step(&hand, &mut events);
            planes = out.frame.map_or(0, |f| f.planes().len());
        }
        assert!(
            planes > 0,
            "the wall is rendered (paddle at {})",
            game.paddle
        );
        assert!(
            game.paddle < 0.08 + 0.002,
            "the paddle stops at the wall: {}",
            game.paddle
        );
    }
}
