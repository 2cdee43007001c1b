//! The camera of a scene: its presets (top, perspective, first person) framed on what the scene
//! holds.

use super::*;

/// Where the camera is and what it sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, m.
    pub eye: [f64; 3],
    /// Point looked at, m.
    pub target: [f64; 3],
    /// The direction that is up on the screen.
    pub up: [f64; 3],
    /// `Some(half height, m)`: orthographic; `None`: perspective with a 45° field of view.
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
            None => Perspective3::new(
                aspect,
                std::f64::consts::FRAC_PI_4,
                0.01,
                distance * 6.0 + 2.0,
            )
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

/// Centre and half extents of the scene's items, m.
fn bounds(scene: &Scene) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3], r: f64| {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i] - r);
            hi[i] = hi[i].max(p[i] + r);
        }
    };
    for item in scene.framed_items() {
        match &item.shape {
            Shape::Segment { from, to, width } => {
                grow(*from, *width);
                grow(*to, *width);
            }
            Shape::Sphere { radius } => grow(item.position, *radius),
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
