//! The camera of a scene: its presets (top, perspective, first person) framed on what the scene
//! holds.

use super::*;

/// A perspective camera's vertical field of view, rad (45°).
pub const FIELD_OF_VIEW_Y: f64 = std::f64::consts::FRAC_PI_4;

/// Where the camera is and what it sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, m.
    pub eye: [f64; 3],
    /// Point looked at, m.
    pub target: [f64; 3],
    /// The direction that is up on the screen.
    pub up: [f64; 3],
    /// `Some(half height, m)`: orthographic; `None`: perspective ([`FIELD_OF_VIEW_Y`]).
    pub orthographic_half_height: Option<f64>,
}

impl Camera {
    /// The camera of a preset, framed on the scene's items.
    pub fn for_scene(preset: CameraPreset, scene: &Scene) -> Self {
        let (centre, half) = bounds(scene);
        match preset {
            CameraPreset::Top => Self {
                eye: [centre[0], centre[1], centre[2] + 2.0],
                target: centre,
                // Forward (+y, away from the patient) is up on the screen.
                up: [0.0, 1.0, 0.0],
                orthographic_half_height: Some((half[0].max(half[1]) * 1.15).max(0.05)),
            },
            CameraPreset::Perspective => {
                let d = 2.4 * half[0].max(half[1]).max(half[2]).max(0.08);
                Self {
                    eye: [centre[0], centre[1] - d, centre[2] + 0.9 * d],
                    target: centre,
                    up: [0.0, 0.0, 1.0],
                    orthographic_half_height: None,
                }
            }
            CameraPreset::ThirdPerson => {
                // Over the shoulder of the side the task leans to (the playing arm's), from behind
                // the patient's head: far enough back that the arm and the task are both seen.
                let d = 3.0 * half[0].max(half[1]).max(half[2]).max(0.08);
                let side = if centre[0] < 0.0 { -1.0 } else { 1.0 };
                Self {
                    eye: [
                        centre[0] + side * 0.35 * d,
                        centre[1] - 1.1 * d - 0.3,
                        centre[2] + 0.8 * d + 0.25,
                    ],
                    target: centre,
                    up: [0.0, 0.0, 1.0],
                    orthographic_half_height: None,
                }
            }
            CameraPreset::FirstPerson => Self {
                // The patient's eyes: behind the workspace and above it.
                eye: [0.0, centre[1] - 0.5, centre[2] + 0.35],
                target: [centre[0], centre[1] + 0.05, centre[2]],
                up: [0.0, 0.0, 1.0],
                orthographic_half_height: None,
            },
        }
    }

    /// The pixels that a metre at `point`, across the line of sight, spans on a screen `height`
    /// pixels high (infinite at the eye or behind it).
    pub fn pixels_per_metre(&self, point: Vector3<f64>, height: u32) -> f64 {
        let half_height_px = f64::from(height) / 2.0;
        if let Some(h) = self.orthographic_half_height {
            return half_height_px / h;
        }
        let eye = Vector3::from(self.eye);
        let forward = (Vector3::from(self.target) - eye).normalize();
        let depth = (point - eye).dot(&forward);
        if depth.is_nan() || depth <= 1e-3 {
            return f64::INFINITY;
        }
        half_height_px / (depth * (FIELD_OF_VIEW_Y / 2.0).tan())
    }

    /// View-projection for wgpu's clip space (z in 0–1), column-major f32.
    pub fn view_projection(&self, aspect: f64) -> Matrix4<f32> {
        let eye = Point3::from(self.eye);
        let target = Point3::from(self.target);
        let view = Matrix4::look_at_rh(&eye, &target, &Vector3::from(self.up));
        let distance = (target - eye).norm();
        let projection = match self.orthographic_half_height {
            Some(h) => {
                Orthographic3::new(-h * aspect, h * aspect, -h, h, 0.01, distance * 4.0 + 1.0)
                    .to_homogeneous()
            }
            None => Perspective3::new(aspect, FIELD_OF_VIEW_Y, 0.01, distance * 6.0 + 2.0)
                .to_homogeneous(),
        };
        (gl_to_wgpu() * projection * view).cast::<f32>()
    }
}

/// nalgebra projects z to −1…1 (OpenGL); wgpu clips to 0…1.
fn gl_to_wgpu() -> Matrix4<f64> {
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 0.5, 0.5,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// The shadow map's view-projection: an orthographic view along the light's direction
/// `light` (unit) that holds a sphere of `radius` (m) about `centre`.
pub(super) fn light_view_projection(
    light: Vector3<f64>,
    centre: Vector3<f64>,
    radius: f64,
) -> Matrix4<f32> {
    let eye = Point3::from(centre - light * (radius + 1.0));
    // Any up not along the light; the light never travels straight along y.
    let up = if light.y.abs() > 0.99 {
        Vector3::z()
    } else {
        Vector3::y()
    };
    let view = Matrix4::look_at_rh(&eye, &Point3::from(centre), &up);
    let projection = Orthographic3::new(-radius, radius, -radius, radius, 0.5, 2.0 * radius + 1.5)
        .to_homogeneous();
    (gl_to_wgpu() * projection * view).cast::<f32>()
}

/// Items the camera does not frame although the scene does ([`Scene::framed_items`]): the
/// patient's own hand and the force arrow at it. Framed, they moved the whole view (the room
/// included) whenever the hand left the task's plane or the robot pushed: the room swayed with
/// the patient's movement, and a CPU rasteriser drew the room's background again on a quarter of
/// a replay's frames (BENCHMARKS.md, issue 22).
const UNFRAMED: [&str; 2] = ["hand", "force"];

/// How far (m) about its centre a sphere is framed, whatever its radius now: the target waiting
/// to be reached pulses (±15 %), and the view must not breathe with it. A larger sphere reaches
/// past the framing by the rest of its radius, which the presets' margins hold.
const FRAMED_SPHERE_REACH: f64 = 0.02;

/// Centre and half extents of what the camera frames of the scene, m.
fn bounds(scene: &Scene) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3], r: f64| {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i] - r);
            hi[i] = hi[i].max(p[i] + r);
        }
    };
    let framed = scene
        .framed_items()
        .filter(|i| !UNFRAMED.contains(&i.name.as_str()));
    for item in framed {
        match &item.shape {
            Shape::Segment { from, to, width } => {
                grow(*from, *width);
                grow(*to, *width);
            }
            Shape::Sphere { .. } => grow(item.position, FRAMED_SPHERE_REACH),
            Shape::Cuboid { half_extents } => grow(
                item.position,
                half_extents[0].max(half_extents[1]).max(half_extents[2]),
            ),
            Shape::Cylinder {
                half_height,
                radius,
                ..
            } => grow(item.position, half_height.max(*radius)),
            Shape::Mesh { .. } => grow(item.position, 0.01),
        }
    }
    if !lo[0].is_finite() {
        return ([0.0; 3], [0.15; 3]);
    }
    (
        [
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        ],
        [
            (hi[0] - lo[0]) / 2.0,
            (hi[1] - lo[1]) / 2.0,
            (hi[2] - lo[2]) / 2.0,
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::scene::{Colour, SceneItem};

    /// A centimetre across the line of sight, projected by the camera's own view-projection,
    /// spans the pixels `pixels_per_metre` says, in perspective and from above.
    #[test]
    fn pixels_per_metre_agrees_with_the_projection() {
        let [w, h] = [1280_u32, 720];
        let to_pixels = |camera: &Camera, p: Vector3<f64>| {
            let clip = camera
                .view_projection(f64::from(w) / f64::from(h))
                .cast::<f64>()
                * p.push(1.0);
            let ndc = clip.xyz() / clip.w;
            Vector3::new(ndc.x * f64::from(w) / 2.0, ndc.y * f64::from(h) / 2.0, 0.0)
        };
        let perspective = Camera {
            eye: [0.1, -0.6, 0.5],
            target: [0.0, 0.3, 0.0],
            up: [0.0, 0.0, 1.0],
            orthographic_half_height: None,
        };
        let top = Camera {
            eye: [0.0, 0.0, 2.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            orthographic_half_height: Some(0.3),
        };
        for camera in [perspective, top] {
            let eye = Vector3::from(camera.eye);
            let forward = (Vector3::from(camera.target) - eye).normalize();
            let across = forward.cross(&Vector3::from(camera.up)).normalize();
            let p = Vector3::from(camera.target);
            let spanned = (to_pixels(&camera, p + across * 0.01) - to_pixels(&camera, p)).norm();
            let said = 0.01 * camera.pixels_per_metre(p, h);
            assert!(
                (spanned - said).abs() < 1e-3 * said,
                "{spanned} px, said {said}"
            );
        }
        assert!(
            perspective
                .pixels_per_metre(Vector3::from(perspective.eye), h)
                .is_infinite()
        );
    }

    fn sphere(name: &str, position: [f64; 3], radius: f64) -> SceneItem {
        SceneItem {
            name: name.into(),
            shape: Shape::Sphere { radius },
            position,
            colour: Colour::TARGET,
            material: Default::default(),
        }
    }

    /// A clock's targets, the waiting one (3 o'clock) of `pulse` radius, the hand at `hand` and
    /// a force arrow to `force_to` (none: `None`).
    fn clock(pulse: f64, hand: [f64; 3], force_to: Option<[f64; 3]>) -> Scene {
        let mut items = vec![
            sphere("target_3", [0.15, 0.3, 0.0], pulse),
            sphere("target_6", [0.0, 0.3, -0.15], 0.01),
            sphere("target_9", [-0.15, 0.3, 0.0], 0.01),
            sphere("target_12", [0.0, 0.3, 0.15], 0.01),
            sphere("hand", hand, 0.008),
        ];
        if let Some(to) = force_to {
            items.push(SceneItem {
                name: "force".into(),
                shape: Shape::Segment {
                    from: hand,
                    to,
                    width: 0.004,
                },
                position: hand,
                colour: Colour::TARGET,
                material: Default::default(),
            });
        }
        Scene {
            items,
            ..Scene::default()
        }
    }

    #[test]
    fn the_view_stays_while_the_hand_moves_the_robot_pushes_and_the_target_pulses() {
        let at_rest = clock(0.01, [0.0, 0.3, 0.0], None);
        let moved = [
            // The hand off the clock's plane and past its rim, the robot pushing it back.
            clock(0.01, [0.2, 0.25, 0.05], Some([0.1, 0.4, 0.0])),
            // The waiting target at the top of its pulse.
            clock(0.0115, [0.0, 0.3, 0.0], None),
        ];
        for preset in [
            CameraPreset::Top,
            CameraPreset::Perspective,
            CameraPreset::ThirdPerson,
            CameraPreset::FirstPerson,
        ] {
            let still = Camera::for_scene(preset, &at_rest);
            for scene in &moved {
                assert_eq!(Camera::for_scene(preset, scene), still, "{preset:?}");
            }
        }
        // What the task holds still moves it: a target further out.
        let mut wider = at_rest.clone();
        wider.items[0].position[0] = 0.25;
        assert_ne!(
            Camera::for_scene(CameraPreset::FirstPerson, &wider),
            Camera::for_scene(CameraPreset::FirstPerson, &at_rest)
        );
    }
}
