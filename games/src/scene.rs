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
