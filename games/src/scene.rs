//! What a game asks to be drawn, independent of any renderer: shapes or meshes by asset name,
//! colours, text and a camera preset. The app's renderer turns it into pixels; tests read it.

pub use crate::language::Phrase;
use serde::{Deserialize, Serialize};

/// The version of what the games draw: raised whenever a game's scene changes for the same play
/// (a colour, an effect, a field), so a replay knows whether re-running a recorded session must
/// give the recorded scenes byte for byte. 1: before materials, the colour-blind-safe palette and
/// the effects (recordings without a version); 2: those; 3: the text lines as messages and their
/// values ([`Phrase`]), put into the viewer's language where they are shown; 4: positions and
/// lengths on a binary grid of 2⁻²⁰ m ([`Scene::on_grid`]).
pub const SCENE_VERSION: u32 = 4;

/// Linear RGBA, 0–1.
///
/// The task's colours (the path, the target, the goal, the hand, what is inactive) are Okabe and
/// Ito's colour-blind-safe palette (sRGB values converted to linear; the hand a deeper blue than
/// theirs, to stay apart from the goal's bluish green for tritanopes): the seeds' meaning kept,
/// the path red (vermillion) until reached and green (bluish green) after, and every pair apart
/// under protanopia, deuteranopia and tritanopia (a test simulates them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Colour(pub [f32; 4]);

impl Colour {
    /// The desired path before the target is reached.
    pub const PATH_PENDING: Self = Self([0.665, 0.112, 0.0, 1.0]);
    /// The desired path once the target is reached.
    pub const PATH_DONE: Self = Self([0.0, 0.342, 0.171, 1.0]);
    /// A target waiting to be reached.
    pub const TARGET: Self = Self([0.871, 0.776, 0.054, 1.0]);
    /// Inactive targets.
    pub const INACTIVE: Self = Self([0.6, 0.6, 0.65, 1.0]);
    /// The hand cursor.
    pub const HAND: Self = Self([0.0, 0.045, 0.578, 1.0]);
    /// The patient's skin (the avatar's forearm and hand).
    pub const SKIN: Self = Self([0.80, 0.58, 0.45, 1.0]);
    /// The sleeve over the avatar's upper arm.
    pub const SLEEVE: Self = Self([0.22, 0.42, 0.50, 1.0]);
    /// Walls and furniture.
    pub const WALL: Self = Self([0.45, 0.5, 0.6, 1.0]);
    /// A goal or a place to put something.
    pub const GOAL: Self = Self([0.0, 0.342, 0.171, 1.0]);
    /// A table top.
    pub const TABLE: Self = Self([0.72, 0.62, 0.5, 1.0]);
    /// The room's wooden floor.
    pub const FLOOR: Self = Self([0.45, 0.33, 0.24, 1.0]);
    /// The room's walls.
    pub const ROOM_WALL: Self = Self([0.86, 0.84, 0.78, 1.0]);
    /// The window's daylight.
    pub const WINDOW: Self = Self([0.70, 0.85, 1.0, 1.0]);
    /// A glass (translucent).
    pub const GLASS: Self = Self([0.7, 0.85, 0.95, 0.6]);
    /// Water to steer on (the gates game's river).
    pub const RIVER: Self = Self([0.62, 0.84, 0.78, 1.0]);
    /// Something still to be done (dirt to wipe).
    pub const DIRT: Self = Self([0.5, 0.38, 0.25, 1.0]);
    /// A wall where the hand touches it (the maze's walls light up).
    pub const WALL_LIT: Self = Self([0.95, 0.55, 0.12, 1.0]);

    /// This colour moved towards `other` by `t` (0: this, 1: other), alpha included.
    pub fn mix(self, other: Self, t: f64) -> Self {
        let t = t.clamp(0.0, 1.0) as f32;
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o += (b - *o) * t;
        }
        Self(out)
    }
}

/// A shape, in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A line segment (drawn as a tube).
    Segment {
        /// Start, m.
        from: [f64; 3],
        /// End, m.
        to: [f64; 3],
        /// Width, m.
        width: f64,
    },
    /// A box.
    Cuboid {
        /// Half extents, m.
        half_extents: [f64; 3],
    },
    /// A cylinder about `axis` (a unit vector; (0, 0, 1) stands upright), centred on the item's
    /// position.
    Cylinder {
        /// Half height, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
        /// Axis direction.
        axis: [f64; 3],
    },
    /// A mesh from `assets/` by name.
    Mesh {
        /// Asset name.
        asset: String,
    },
}

/// One thing to draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneItem {
    /// Stable name (for tests and for the renderer's caches).
    pub name: String,
    /// Shape.
    pub shape: Shape,
    /// Position of its origin, m.
    pub position: [f64; 3],
    /// Colour.
    pub colour: Colour,
    /// What its surface is like (absent in recordings older than it: the default, matte).
    #[serde(default)]
    pub material: Material,
}

/// How a surface reflects light; its transparency is its colour's alpha.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// 0 (a mirror-like highlight) to 1 (no highlight at all).
    pub roughness: f32,
}

impl Material {
    /// Painted walls, cloth, dirt.
    pub const MATTE: Self = Self { roughness: 0.85 };
    /// Wood (the table, the floor).
    pub const WOOD: Self = Self { roughness: 0.6 };
    /// Skin.
    pub const SKIN: Self = Self { roughness: 0.5 };
    /// Targets, the hand's marker, the robot's handle: smooth plastic.
    pub const PLASTIC: Self = Self { roughness: 0.3 };
    /// Glass and water.
    pub const GLASS: Self = Self { roughness: 0.05 };
}

impl Default for Material {
    fn default() -> Self {
        Self::MATTE
    }
}

/// Camera presets a game offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraPreset {
    /// Looking down on the workspace.
    #[default]
    Top,
    /// A perspective view from in front and above.
    Perspective,
    /// From the patient's eyes.
    FirstPerson,
    /// From behind and above the patient, over the playing shoulder: the patient's own arm
    /// reaching into the task.
    ThirdPerson,
}

/// The avatar's palm, m: its radius, and how far behind the grip point its centre is.
const HAND_RADIUS: f64 = 0.022;
const HAND_BACK: f64 = 0.035;

impl Scene {
    /// What the patient sees before a game starts: the table in front of them and their hand on
    /// it at `hand` (m), so the screen shows where they are, not an empty rectangle.
    pub fn idle(hand: [f64; 3]) -> Self {
        Self {
            items: vec![
                SceneItem {
                    name: "table".into(),
                    shape: Shape::Cuboid {
                        half_extents: [0.3, 0.22, 0.01],
                    },
                    position: [0.0, 0.0, hand[2].min(0.0) - 0.03],
                    colour: Colour::TABLE,
                    material: Material::WOOD,
                },
                SceneItem {
                    name: "hand".into(),
                    shape: Shape::Sphere { radius: 0.012 },
                    position: hand,
                    colour: Colour::HAND,
                    material: Material::PLASTIC,
                },
            ],
            text: Vec::new(),
            camera: CameraPreset::Perspective,
        }
    }

    /// The patient's arm drawn into the scene: the upper arm in a sleeve and the forearm as
    /// tubes, rounded by spheres at the shoulder and the elbow, and the hand (segment-rigid,
    /// generated in code). `shoulder`, `elbow`, `hand`: the reconstructed arm's joints in device
    /// coordinates, m, `hand` where it holds the handle (a left arm's are already mirrored).
    ///
    /// The arm is between the patient's eyes (and the cameras behind them) and the task: the
    /// forearm stops and the palm sits just behind the grip point (the game's own hand marker
    /// stays the hand's point, and a target the hand is on stays seen), and the arm is drawn
    /// see-through (more so from above, where it lies over the workspace), so it never hides a
    /// target.
    pub fn with_arm(mut self, shoulder: [f64; 3], elbow: [f64; 3], hand: [f64; 3]) -> Self {
        let alpha = if self.camera == CameraPreset::Top {
            0.45
        } else {
            0.6
        };
        let item = |name: &str, shape, position, colour: Colour| SceneItem {
            name: name.into(),
            shape,
            position,
            colour: Colour([colour.0[0], colour.0[1], colour.0[2], alpha]),
            material: if colour == Colour::SKIN {
                Material::SKIN
            } else {
                Material::MATTE
            },
        };
        // Back from the grip point along the forearm by `d` m.
        let forearm = [hand[0] - elbow[0], hand[1] - elbow[1], hand[2] - elbow[2]];
        let length = (forearm[0].powi(2) + forearm[1].powi(2) + forearm[2].powi(2)).sqrt();
        let back = |d: f64| {
            let k = if length > 1e-9 { d / length } else { 0.0 };
            [
                hand[0] - forearm[0] * k,
                hand[1] - forearm[1] * k,
                hand[2] - forearm[2] * k,
            ]
        };
        let arm = [
            item(
                "arm_upper",
                Shape::Segment {
                    from: shoulder,
                    to: elbow,
                    width: 0.085,
                },
                shoulder,
                Colour::SLEEVE,
            ),
            item(
                "arm_shoulder",
                Shape::Sphere { radius: 0.05 },
                shoulder,
                Colour::SLEEVE,
            ),
            item(
                "arm_elbow",
                Shape::Sphere { radius: 0.036 },
                elbow,
                Colour::SKIN,
            ),
            item(
                "arm_forearm",
                Shape::Segment {
                    from: elbow,
                    to: back(HAND_BACK + HAND_RADIUS),
                    width: 0.06,
                },
                elbow,
                Colour::SKIN,
            ),
            item(
                "arm_hand",
                Shape::Sphere {
                    radius: HAND_RADIUS,
                },
                back(HAND_BACK),
                Colour::SKIN,
            ),
        ];
        self.items.splice(0..0, arm);
        self
    }

    /// NeReBot's display (001 §V): at the cuff `hand` (m), an arrow along each wire towards its
    /// anchor (m), as long as its tension (N) asks (0.15 m at `max_tension`), so the patient sees
    /// the forces the wires apply to the limb and so the way the motion is meant to go. Named
    /// `arm_wire_…` (not framed by the camera).
    pub fn with_wire_tensions(
        mut self,
        hand: [f64; 3],
        anchors: &[[f64; 3]],
        tensions: &[f64],
        max_tension: f64,
    ) -> Self {
        const LONGEST: f64 = 0.15;
        for (i, (a, t)) in anchors.iter().zip(tensions).enumerate() {
            let d = [a[0] - hand[0], a[1] - hand[1], a[2] - hand[2]];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if n < 1e-9 || !t.is_finite() || max_tension <= 0.0 {
                continue;
            }
            let k = LONGEST * (t / max_tension).clamp(0.0, 1.0) / n;
            let to = [hand[0] + d[0] * k, hand[1] + d[1] * k, hand[2] + d[2] * k];
            self.items.push(SceneItem {
                name: format!("arm_wire_{i}"),
                shape: Shape::Segment {
                    from: hand,
                    to,
                    width: 0.006,
                },
                position: hand,
                colour: Colour::WALL_LIT,
                material: Material::PLASTIC,
            });
            self.items.push(SceneItem {
                name: format!("arm_wire_{i}_head"),
                shape: Shape::Sphere { radius: 0.007 },
                position: to,
                colour: Colour::WALL_LIT,
                material: Material::PLASTIC,
            });
        }
        self
    }

    /// The room around the task, for the views (`view`: the one the scene is seen in) that look
    /// across it (perspective, first person; seen from above the workspace fills the view): a
    /// wooden floor a table's height below the workspace, the wall in front of the patient with a
    /// window's daylight in it, and a side wall. A table only where the task has one (a 3D task
    /// moves below the workspace's centre). Its items are named `room_…`: the camera frames the
    /// task, not them ([`Self::framed_items`]). Chosen dimensions: a 3.2 m wide room, the floor
    /// 0.75 m below the workspace's centre.
    pub fn with_room(mut self, view: CameraPreset) -> Self {
        if view == CameraPreset::Top {
            return self;
        }
        let floor = -0.75;
        let item = |name: &str, half_extents: [f64; 3], position: [f64; 3], colour| SceneItem {
            name: name.into(),
            shape: Shape::Cuboid { half_extents },
            position,
            colour,
            material: if colour == Colour::FLOOR {
                Material::WOOD
            } else {
                Material::MATTE
            },
        };
        let room = [
            item(
                "room_floor",
                [1.6, 1.6, 0.01],
                [0.0, 0.5, floor - 0.01],
                Colour::FLOOR,
            ),
            item(
                "room_front_wall",
                [1.6, 0.02, 1.2],
                [0.0, 1.6, floor + 1.2],
                Colour::ROOM_WALL,
            ),
            item(
                "room_side_wall",
                [0.02, 1.6, 1.2],
                [1.6, 0.5, floor + 1.2],
                Colour::ROOM_WALL,
            ),
            item(
                "room_window",
                [0.55, 0.01, 0.4],
                [-0.4, 1.575, 0.35],
                Colour::WINDOW,
            ),
        ];
        self.items.splice(0..0, room);
        self
    }

    /// The task's items: not the room's (`room_…`), the patient's arm (`arm_…`: it reaches back
    /// to the shoulder, out of the task's space) nor the passing effects (`fx_…`: a burst would
    /// make the camera jump). A camera is framed on them (the app's leaves out the patient's hand
    /// and the force arrow as well: they move with the patient), and a target's side is measured
    /// against them ([`Self::target_offset_x`]).
    pub fn framed_items(&self) -> impl Iterator<Item = &SceneItem> {
        self.items.iter().filter(|i| {
            !i.name.starts_with("room_")
                && !i.name.starts_with("arm_")
                && !i.name.starts_with("fx_")
        })
    }

    /// The target waiting to be reached: the first framed item coloured [`Colour::TARGET`].
    pub fn waiting_target(&self) -> Option<&SceneItem> {
        self.framed_items().find(|i| i.colour == Colour::TARGET)
    }

    /// How far (m, along x: + right, − left on the screen) the target waiting to be reached (the
    /// first framed item coloured [`Colour::TARGET`]) lies from the middle of the task's items;
    /// `None` without one. What a neglect cue points at.
    pub fn target_offset_x(&self) -> Option<f64> {
        let target = self.waiting_target()?;
        let (lo, hi) = self
            .framed_items()
            .map(|i| i.position[0])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        Some(target.position[0] - (lo + hi) / 2.0)
    }

    /// The scene mirrored about x = 0 (left-arm play of a layout made for the right arm).
    pub fn mirrored_x(mut self) -> Self {
        let flip = |p: &mut [f64; 3]| p[0] = -p[0];
        for item in &mut self.items {
            flip(&mut item.position);
            match &mut item.shape {
                Shape::Segment { from, to, .. } => {
                    flip(from);
                    flip(to);
                }
                Shape::Cylinder { axis, .. } => flip(axis),
                Shape::Sphere { .. } | Shape::Cuboid { .. } | Shape::Mesh { .. } => {}
            }
        }
        self
    }
}

/// A whole frame's description.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Scene {
    /// Items.
    pub items: Vec<SceneItem>,
    /// Lines of text for the HUD (large, one thing at a time), as messages the screen puts into
    /// the patient's language.
    pub text: Vec<Phrase>,
    /// The camera this game suggests now (the patient may choose another).
    pub camera: CameraPreset,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_goes_under_the_games_items_and_is_see_through_from_above() {
        let game = Scene::idle([0.0, 0.0, 0.0]);
        let n = game.items.len();
        let (s, e, h) = ([0.16, -0.33, 0.05], [0.2, -0.15, -0.1], [0.0, 0.0, 0.0]);
        let with = game.clone().with_arm(s, e, h);
        assert_eq!(with.items.len(), n + 5);
        assert!(with.items[..5].iter().all(|i| i.name.starts_with("arm_")));
        assert_eq!(
            with.items[5..],
            game.items[..],
            "the game's own items follow, unchanged"
        );
        // The palm just behind the grip point, towards the elbow; nothing of the arm on it.
        let palm = with.items.iter().find(|i| i.name == "arm_hand").unwrap();
        let d = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        assert!((d(palm.position, h) - 0.035).abs() < 1e-12);
        assert!(d(palm.position, e) < d(h, e));
        // See-through, more so from above; never framed by the camera.
        assert!(with.items[..5].iter().all(|i| i.colour.0[3] == 0.6));
        assert_eq!(with.framed_items().count(), n);
        let top = Scene {
            camera: CameraPreset::Top,
            ..game
        }
        .with_arm(s, e, h);
        assert!(top.items[..5].iter().all(|i| i.colour.0[3] < 0.6));
    }

    #[test]
    fn each_wire_gets_an_arrow_as_long_as_its_tension() {
        let anchors = [[0.6, 0.0, 0.8], [-0.3, 0.52, 0.8], [-0.3, -0.52, 0.8]];
        let hand = [0.0, 0.0, 0.0];
        let scene = Scene::default().with_wire_tensions(hand, &anchors, &[100.0, 50.0, 2.0], 100.0);
        let length = |i: usize| {
            let item = scene
                .items
                .iter()
                .find(|it| it.name == format!("arm_wire_{i}"))
                .unwrap();
            let Shape::Segment { from, to, .. } = item.shape else {
                panic!("{item:?}")
            };
            let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
            // Along the wire, towards its anchor.
            let a = anchors[i];
            let cos = (d[0] * a[0] + d[1] * a[1] + d[2] * a[2])
                / ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                    * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt());
            assert!((cos - 1.0).abs() < 1e-9);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        assert!((length(0) - 0.15).abs() < 1e-12);
        assert!((length(1) - 0.075).abs() < 1e-12);
        assert!(length(2) < 0.01);
        assert_eq!(
            scene.framed_items().count(),
            0,
            "the arrows are the limb's, not framed"
        );
    }

    #[test]
    fn the_room_surrounds_the_task_without_being_framed_and_not_from_above() {
        let idle = Scene::idle([0.0, 0.0, 0.0]);
        let room = idle.clone().with_room(CameraPreset::Perspective);
        let names: Vec<&str> = room.items.iter().map(|i| i.name.as_str()).collect();
        for n in [
            "room_floor",
            "room_front_wall",
            "room_side_wall",
            "room_window",
        ] {
            assert!(names.contains(&n), "{names:?}");
        }
        assert!(
            !names.contains(&"room_table"),
            "a table only where the task has one"
        );
        assert_eq!(room.framed_items().count(), idle.items.len());
        assert_eq!(idle.clone().with_room(CameraPreset::Top), idle);
    }

    /// Machado, Oliveira and Fernandes (2009), severity 1.0, on linear RGB: what a protanope, a
    /// deuteranope and a tritanope see; every pair of the task's colours stays apart (distance in
    /// sRGB-encoded simulated colour ≥ 0.2 of full scale), the path's two states most of all.
    #[test]
    fn the_task_palette_stays_apart_for_colour_blind_eyes() {
        let simulations = [
            (
                "protanopia",
                [
                    [0.152286, 1.052583, -0.204868],
                    [0.114503, 0.786281, 0.099216],
                    [-0.003882, -0.048116, 1.051998],
                ],
            ),
            (
                "deuteranopia",
                [
                    [0.367322, 0.860646, -0.227968],
                    [0.280085, 0.672501, 0.047413],
                    [-0.011820, 0.042940, 0.968881],
                ],
            ),
            (
                "tritanopia",
                [
                    [1.255528, -0.076749, -0.178779],
                    [-0.078411, 0.930809, 0.147602],
                    [0.004733, 0.691367, 0.303900],
                ],
            ),
            (
                "normal vision",
                [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            ),
        ];
        let palette = [
            ("path pending", Colour::PATH_PENDING),
            ("path done", Colour::PATH_DONE),
            ("target", Colour::TARGET),
            ("inactive", Colour::INACTIVE),
            ("hand", Colour::HAND),
        ];
        let srgb = |c: f32| {
            let c = c.clamp(0.0, 1.0);
            if c <= 0.003_130_8 {
                12.92 * c
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            }
        };
        for (eyes, m) in simulations {
            let seen = |c: Colour| -> [f32; 3] {
                std::array::from_fn(|i| srgb((0..3).map(|j| m[i][j] * c.0[j]).sum()))
            };
            for (a, (name_a, ca)) in palette.iter().enumerate() {
                for (name_b, cb) in &palette[a + 1..] {
                    let (x, y) = (seen(*ca), seen(*cb));
                    let d = (0..3).map(|i| (x[i] - y[i]).powi(2)).sum::<f32>().sqrt();
                    assert!(d >= 0.2, "{name_a} and {name_b} under {eyes}: {d}");
                }
            }
            let (p, q) = (seen(Colour::PATH_PENDING), seen(Colour::PATH_DONE));
            let d = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f32>().sqrt();
            assert!(d >= 0.4, "the path's states under {eyes}: {d}");
        }
    }
}
