//! Wiping the table, the second activity of daily living: a sponge (the hand's proxy) wipes dirty
//! patches off a table top. Unlike the drinking task's reach-and-carry, it trains sustained,
//! sweeping horizontal movement while **controlling the pressing force**: a patch gets cleaner
//! only while the sponge moves over it pressing within a force band; too light cleans nothing,
//! too hard is flagged (and cleans nothing either), and the patient hears which. It runs on the 3D
//! end-effector profile; the table is an obstacle of the haptic world, so the hand feels it and
//! the pressing force is the force the robot renders back through it.
//!
//! Chosen (the sources name ADL tasks without this one): a grid of patches in front of the
//! playing shoulder, 2–12 N band (a firm wipe without strain; the `endpoint3d` force halt is
//! 15 N), each patch clean after 0.2 m of good wiping over it.

use crate::body::ArmGeometry;
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Colour, Material, Phrase, Scene, SceneItem, Shape};
use crate::world::{ProxySetup, add_table, proxy_world};
use rehab_physics::haptic_world::{BodyId, HandleMotion, HapticFrame, HapticWorld};
use serde::{Deserialize, Serialize};

/// Below this horizontal speed the sponge is not wiping, m/s.
const WIPE_SPEED: f64 = 0.01;
/// A force cue repeats at most this often, s.
const CUE_INTERVAL: f64 = 2.0;

/// Configuration of the wiping task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WipingConfig {
    /// The arm and the body.
    pub arm: ArmGeometry,
    /// Height of the table top, m (−0.5–0.2). Default −0.10 m.
    pub table_height: f64,
    /// Centre of the dirty area for the right arm (x, y), m (mirrored for the left). Default
    /// (0.06, 0.06).
    pub area_centre: [f64; 2],
    /// Size of the dirty area (x, y), m (0.05–0.5). Default (0.24, 0.12).
    pub area_size: [f64; 2],
    /// Patches across (x) and deep (y) (1–10 each). Default 4 × 2.
    pub patches: [u32; 2],
    /// Pressing force band, N: [least, most] (0.5–14, least < most). Default [2, 12] N.
    pub force_band: [f64; 2],
    /// Wiping (in the band) a patch needs, m of sponge travel over it (0.02–2). Default 0.2 m.
    pub wipe_length: f64,
    /// Radius of the sponge (the proxy), m (0.01–0.04). Default 0.02 m.
    pub sponge_radius: f64,
    /// Time allowed, s (10–600). Default 120 s.
    pub time_limit: f64,
    /// What the time score expects, s (5–600). Default 40 s.
    pub reference_time: f64,
    /// Coupling stiffness, N/m (100–5000). Default 1000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m (0–50). Default 10 N·s/m.
    pub coupling_damping: f64,
    /// Table stiffness as the hand feels it, N/m (100–10000). Default 3000 N/m.
    pub table_stiffness: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for WipingConfig {
    fn default() -> Self {
        Self {
            arm: ArmGeometry::default(),
            table_height: -0.10,
            area_centre: [0.06, 0.06],
            area_size: [0.24, 0.12],
            patches: [4, 2],
            force_band: [2.0, 12.0],
            wipe_length: 0.2,
            sponge_radius: 0.02,
            time_limit: 120.0,
            reference_time: 40.0,
            coupling_stiffness: 1000.0,
            coupling_damping: 10.0,
            table_stiffness: 3000.0,
            dt: 0.001,
        }
    }
}

impl WipingConfig {
    /// Checks every field and that the area's corners are within the arm's reach.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range("wiping", field, value, lo, hi);
        self.arm.validate("wiping")?;
        range("table_height", self.table_height, -0.5, 0.2)?;
        for v in self.area_centre {
            range("area_centre", v, -1.0, 1.0)?;
        }
        for v in self.area_size {
            range("area_size", v, 0.05, 0.5)?;
        }
        for n in self.patches {
            range("patches", f64::from(n), 1.0, 10.0)?;
        }
        for f in self.force_band {
            range("force_band", f, 0.5, 14.0)?;
        }
        if self.force_band[0] >= self.force_band[1] {
            return Err(ConfigError {
                game: "wiping",
                field: "force_band",
                value: format!("{:?}", self.force_band),
                message: "the least force must be below the most".into(),
            });
        }
        range("wipe_length", self.wipe_length, 0.02, 2.0)?;
        range("sponge_radius", self.sponge_radius, 0.01, 0.04)?;
        range("time_limit", self.time_limit, 10.0, 600.0)?;
        range("reference_time", self.reference_time, 5.0, 600.0)?;
        range("coupling_stiffness", self.coupling_stiffness, 100.0, 5000.0)?;
        range("coupling_damping", self.coupling_damping, 0.0, 50.0)?;
        range("table_stiffness", self.table_stiffness, 100.0, 10_000.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        let z = self.hand_height();
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let corner = self.arm.place([
                self.area_centre[0] + sx * self.area_size[0] / 2.0,
                self.area_centre[1] + sy * self.area_size[1] / 2.0,
                z,
            ]);
            self.arm.check_reachable("wiping", "area_size", corner)?;
        }
        Ok(())
    }

    /// Height of the sponge's centre resting on the table, m.
    pub fn hand_height(&self) -> f64 {
        self.table_height + self.sponge_radius
    }

    /// Centre of patch (i, j) on the table, m (i across, j deep).
    pub fn patch_centre(&self, i: u32, j: u32) -> [f64; 3] {
        let [nx, ny] = self.patches.map(f64::from);
        let x = self.area_centre[0] - self.area_size[0] / 2.0
            + (f64::from(i) + 0.5) * self.area_size[0] / nx;
        let y = self.area_centre[1] - self.area_size[1] / 2.0
            + (f64::from(j) + 0.5) * self.area_size[1] / ny;
        self.arm.place([x, y, self.table_height])
    }

    /// Where the hand starts: in front of the area's near edge, resting on the table, m.
    pub fn start_position(&self) -> [f64; 3] {
        self.arm.place([
            self.area_centre[0],
            self.area_centre[1] - self.area_size[1] / 2.0 - 0.04,
            self.hand_height(),
        ])
    }
}

/// How the task ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WipingOutcome {
    /// Every patch clean.
    pub completed: bool,
    /// Patches cleaned.
    pub cleaned: usize,
    /// Time, s.
    pub time: f64,
    /// Time the sponge moved on the table, s.
    pub wiping_time: f64,
    /// Of that, time pressing within the band, s.
    pub in_band_time: f64,
    /// Time pressing harder than the band, s.
    pub too_hard_time: f64,
    /// Score 0–1: mean of the time term and the fraction of wiping in the band (0 if not
    /// completed).
    pub score: f64,
}

/// The wiping task.
#[derive(Debug)]
pub struct WipingTask {
    config: WipingConfig,
    world: HapticWorld,
    table: BodyId,
    /// Dirt left per patch, 1 = dirty, 0 = clean (row-major: j * nx + i).
    dirt: Vec<f64>,
    time: f64,
    started: bool,
    pressing_force: f64,
    wiping_time: f64,
    in_band_time: f64,
    too_hard_time: f64,
    last_cue: f64,
    outcome: Option<WipingOutcome>,
    frame: HapticFrame,
}

impl WipingTask {
    /// Builds the table in a 3D haptic world with the sponge at the start.
    pub fn new(config: WipingConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let c = &config;
        let mut world = proxy_world(
            "wiping",
            &ProxySetup {
                dt: c.dt,
                radius: c.sponge_radius,
                coupling_stiffness: c.coupling_stiffness,
                coupling_damping: c.coupling_damping,
                planar: None,
                start: c.start_position(),
            },
        )?;
        let table = add_table(&mut world, "wiping", c.table_height, c.table_stiffness)?;
        let n = (c.patches[0] * c.patches[1]) as usize;
        Ok(Self {
            config,
            world,
            table,
            dirt: vec![1.0; n],
            time: 0.0,
            started: false,
            pressing_force: 0.0,
            wiping_time: 0.0,
            in_band_time: 0.0,
            too_hard_time: 0.0,
            last_cue: f64::NEG_INFINITY,
            outcome: None,
            frame: HapticFrame::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WipingConfig {
        &self.config
    }

    /// The haptic world.
    pub fn world(&self) -> &HapticWorld {
        &self.world
    }

    /// Dirt left on each patch (row-major, 1 dirty … 0 clean).
    pub fn dirt(&self) -> &[f64] {
        &self.dirt
    }

    /// The force pressing on the table at the last step, N.
    pub fn pressing_force(&self) -> f64 {
        self.pressing_force
    }

    /// Whether the task is over.
    pub fn is_done(&self) -> bool {
        self.outcome.is_some()
    }

    /// The result, once over.
    pub fn outcome(&self) -> Option<&WipingOutcome> {
        self.outcome.as_ref()
    }

    /// The last haptic frame.
    pub fn frame(&self) -> &HapticFrame {
        &self.frame
    }

    /// Patches left, as (i, j).
    pub fn dirty_patches(&self) -> Vec<(u32, u32)> {
        let nx = self.config.patches[0];
        self.dirt
            .iter()
            .enumerate()
            .filter(|(_, d)| **d > 0.0)
            .map(|(k, _)| ((k as u32) % nx, (k as u32) / nx))
            .collect()
    }

    /// One haptic step from the hand's state.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> HapticFrame {
        if !self.started {
            self.started = true;
            events.push(GameEvent {
                time: 0.0,
                kind: EventKind::TargetShown {
                    reach: 0,
                    direction: "wipe".into(),
                },
            });
        }
        let handle = HandleMotion {
            position: hand.position,
            velocity: hand.velocity,
        };
        let frame = self.world.step(&handle);
        self.frame = frame;
        if self.outcome.is_some() {
            return frame;
        }
        let c = self.config.clone();
        self.time += c.dt;
        // The pressing force: what the robot pushes up with through the table, where it touches.
        let on_table = frame.planes().iter().any(|p| p.body == self.table);
        self.pressing_force = if on_table {
            frame.force_on_hand(&handle)[2].max(0.0)
        } else {
            0.0
        };
        let v = frame.proxy_velocity;
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if on_table && speed > WIPE_SPEED {
            self.wiping_time += c.dt;
            let [least, most] = c.force_band;
            if self.pressing_force > most {
                self.too_hard_time += c.dt;
                self.cue("press_lighter", events);
            } else if self.pressing_force < least {
                self.cue("press_harder", events);
            } else {
                self.in_band_time += c.dt;
                self.wipe(frame.proxy_position, speed * c.dt, events);
            }
        }
        if self.dirt.iter().all(|d| *d <= 0.0) {
            self.finish(true, events);
        } else if self.time >= c.time_limit {
            self.finish(false, events);
        }
        frame
    }

    fn cue(&mut self, cue: &str, events: &mut Vec<GameEvent>) {
        if self.time - self.last_cue >= CUE_INTERVAL {
            self.last_cue = self.time;
            events.push(GameEvent {
                time: self.time,
                kind: EventKind::Feedback { cue: cue.into() },
            });
        }
    }

    /// Cleans the patch under the sponge by `travel` (m) of good wiping.
    fn wipe(&mut self, at: [f64; 3], travel: f64, events: &mut Vec<GameEvent>) {
        let c = &self.config;
        let mirror = c.arm.mirror();
        // Back into right-arm coordinates, then into the grid.
        let x = mirror * at[0] - (c.area_centre[0] - c.area_size[0] / 2.0);
        let y = at[1] - (c.area_centre[1] - c.area_size[1] / 2.0);
        if x < 0.0 || y < 0.0 || x >= c.area_size[0] || y >= c.area_size[1] {
            return;
        }
        let i = ((x / c.area_size[0]) * f64::from(c.patches[0])) as usize;
        let j = ((y / c.area_size[1]) * f64::from(c.patches[1])) as usize;
        let k = j * c.patches[0] as usize + i;
        let wipe_length = c.wipe_length;
        if let Some(d) = self.dirt.get_mut(k)
            && *d > 0.0
        {
            *d = (*d - travel / wipe_length).max(0.0);
            if *d == 0.0 {
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::TargetReached {
                        reach: k,
                        duration: self.time,
                    },
                });
            }
        }
    }

    fn finish(&mut self, completed: bool, events: &mut Vec<GameEvent>) {
        let c = &self.config;
        let cleaned = self.dirt.iter().filter(|d| **d <= 0.0).count();
        let quality = if self.wiping_time > 0.0 {
            self.in_band_time / self.wiping_time
        } else {
            0.0
        };
        let score = if completed {
            (c.reference_time / self.time.max(c.reference_time) + quality) / 2.0
        } else {
            0.0
        };
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Score {
                what: "wiping".into(),
                score,
            },
        });
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::Completed {
                reached: cleaned,
                total: self.dirt.len(),
            },
        });
        self.outcome = Some(WipingOutcome {
            completed,
            cleaned,
            time: self.time,
            wiping_time: self.wiping_time,
            in_band_time: self.in_band_time,
            too_hard_time: self.too_hard_time,
            score,
        });
    }

    /// What to draw: the table, the patches (fading as they get clean), the sponge, and a force
    /// bar as text.
    pub fn scene(&self) -> Scene {
        let c = &self.config;
        let mut items = vec![SceneItem {
            name: "table".into(),
            shape: Shape::Cuboid {
                half_extents: [0.35, 0.3, 0.02],
            },
            position: [0.0, 0.0, c.table_height - 0.02],
            colour: Colour::TABLE,
            material: Material::WOOD,
        }];
        let [nx, ny] = c.patches;
        for j in 0..ny {
            for i in 0..nx {
                let k = (j * nx + i) as usize;
                let dirt = self.dirt.get(k).copied().unwrap_or(0.0);
                if dirt <= 0.0 {
                    continue;
                }
                let mut colour = Colour::DIRT;
                colour.0[3] = (0.25 + 0.75 * dirt) as f32;
                items.push(SceneItem {
                    name: format!("patch_{i}_{j}"),
                    shape: Shape::Cuboid {
                        half_extents: [
                            0.45 * c.area_size[0] / f64::from(nx),
                            0.45 * c.area_size[1] / f64::from(ny),
                            0.0005,
                        ],
                    },
                    position: {
                        let p = c.patch_centre(i, j);
                        [p[0], p[1], c.table_height + 0.0005]
                    },
                    colour,
                    material: Default::default(),
                });
            }
        }
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere {
                radius: c.sponge_radius,
            },
            position: self.world.proxy_position(),
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let [least, most] = c.force_band;
        let cue = if self.pressing_force > most {
            "wiping-press-gently"
        } else if self.pressing_force < least {
            "wiping-press-harder"
        } else {
            "wiping-good-pressure"
        };
        let mut text = vec![
            Phrase::new("wiping-wipe"),
            Phrase::new("wiping-pressure")
                .number("force", self.pressing_force, 1)
                .message("cue", cue),
        ];
        if let Some(o) = &self.outcome {
            text = vec![if o.completed {
                Phrase::new("wiping-spotless").number("score", o.score * 100.0, 0)
            } else {
                Phrase::new("wiping-partly")
                    .count("cleaned", o.cleaned)
                    .count("total", self.dirt.len())
            }];
        }
        Scene {
            items,
            text,
            camera: CameraPreset::Perspective,
        }
    }
}

impl crate::game::Game for WipingTask {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Wiping
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput::frame(WipingTask::step(self, hand, events))
    }

    fn scene(&self, _hand: &HandState) -> Scene {
        WipingTask::scene(self)
    }

    fn is_done(&self) -> bool {
        WipingTask::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        let total = self.dirt().len();
        (total - self.dirty_patches().len(), total)
    }

    fn arm(&self) -> Option<&ArmGeometry> {
        Some(&self.config().arm)
    }

    /// Back and forth across the first dirty patch every 1.5 s, pressing 1.2 cm into the table.
    fn patient_aim(&self, _hand: &HandState, time: f64) -> Option<[f64; 3]> {
        let c = self.config();
        let (i, j) = self.dirty_patches().first().copied()?;
        let p = c.patch_centre(i, j);
        let side = if (time / 1.5) as i64 % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        let half = c.area_size[0] / f64::from(c.patches[0]);
        Some([p[0] + side * half, p[1], c.hand_height() - 0.012])
    }
}

#[cfg(test)]
mod tests;
