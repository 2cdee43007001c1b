//! What a game asks to be drawn, independent of any renderer: shapes or meshes by asset name,
//! colours, text and a camera preset. The app's renderer turns it into pixels; tests read it.

use serde::{Deserialize, Serialize};

/// Linear RGBA, 0–1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Colour(pub [f32; 4]);

impl Colour {
    /// The desired path before the target is reached.
    pub const PATH_PENDING: Self = Self([0.85, 0.2, 0.2, 1.0]);
    /// The desired path once the target is reached.
    pub const PATH_DONE: Self = Self([0.2, 0.75, 0.3, 1.0]);
    /// A target waiting to be reached.
    pub const TARGET: Self = Self([0.95, 0.75, 0.2, 1.0]);
    /// Inactive targets.
    pub const INACTIVE: Self = Self([0.6, 0.6, 0.65, 1.0]);
    /// The hand cursor.
    pub const HAND: Self = Self([0.2, 0.45, 0.9, 1.0]);
    /// The patient's skin (the avatar's forearm and hand).
    pub const SKIN: Self = Self([0.80, 0.58, 0.45, 1.0]);
    /// The sleeve over the avatar's upper arm.
    pub const SLEEVE: Self = Self([0.22, 0.42, 0.50, 1.0]);
    /// Walls and furniture.
    pub const WALL: Self = Self([0.45, 0.5, 0.6, 1.0]);
    /// A goal or a place to put something.
    pub const GOAL: Self = Self([0.2, 0.75, 0.3, 1.0]);
    /// A table top.
    pub const TABLE: Self = Self([0.72, 0.62, 0.5, 1.0]);
    /// A glass (translucent).
    pub const GLASS: Self = Self([0.7, 0.85, 0.95, 0.6]);
    /// Water to steer on (the gates game's river).
    pub const RIVER: Self = Self([0.62, 0.84, 0.78, 1.0]);
    /// Something still to be done (dirt to wipe).
    pub const DIRT: Self = Self([0.5, 0.38, 0.25, 1.0]);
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
}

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
                },
                SceneItem {
                    name: "hand".into(),
                    shape: Shape::Sphere { radius: 0.012 },
                    position: hand,
                    colour: Colour::HAND,
                },
            ],
            text: Vec::new(),
            camera: CameraPreset::Perspective,
        }
    }

    /// The patient's arm drawn into the scene: the upper arm in a sleeve and the forearm as
    /// tubes, rounded by a sphere at the shoulder, the elbow and the hand (segment-rigid,
    /// generated in code). `shoulder`, `elbow`, `hand`: the reconstructed arm's joints in device
    /// coordinates, m (a left arm's are already mirrored). Seen from above (the planar games),
    /// the arm is over the workspace and would hide the targets and the hand's marker under it:
    /// there it is see-through.
    pub fn with_arm(mut self, shoulder: [f64; 3], elbow: [f64; 3], hand: [f64; 3]) -> Self {
        let alpha = if self.camera == CameraPreset::Top {
            0.45
        } else {
            1.0
        };
        let item = |name: &str, shape, position, colour: Colour| SceneItem {
            name: name.into(),
            shape,
            position,
            colour: Colour([colour.0[0], colour.0[1], colour.0[2], alpha]),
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
                    to: hand,
                    width: 0.065,
                },
                elbow,
                Colour::SKIN,
            ),
            item(
                "arm_hand",
                Shape::Sphere { radius: 0.03 },
                hand,
                Colour::SKIN,
            ),
        ];
        self.items.splice(0..0, arm);
        self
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
    /// Lines of text for the HUD (large, one thing at a time).
    pub text: Vec<String>,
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
        let hand = with.items.iter().find(|i| i.name == "arm_hand");
        assert_eq!(hand.map(|i| i.position), Some(h));
        // The idle scene is seen in perspective: opaque; a top view: see-through.
        assert!(with.items[..5].iter().all(|i| i.colour.0[3] == 1.0));
        let top = Scene {
            camera: CameraPreset::Top,
            ..game
        }
        .with_arm(s, e, h);
        assert!(top.items[..5].iter().all(|i| i.colour.0[3] < 1.0));
    }
}
