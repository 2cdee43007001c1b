//! The project's 3D scene renderer on wgpu: a game's render-agnostic [`Scene`] as lit, coloured
//! meshes (procedural spheres, boxes and cylinders; segments are cylinders), seen through the
//! game's camera preset.
//!
//! One code path draws into an offscreen colour + depth texture ([`SceneRenderer::render`]); the
//! window shows that texture inside egui through egui-wgpu's paint callback ([`SceneCallback`],
//! which renders in `prepare` and blits in `paint`), and headless replay reads it back to pixels
//! ([`OffscreenRenderer`], which finds lavapipe on a machine without a GPU).
//!
//! Conventions: the device frame (x right, y forward, z up, metres); colours are linear RGBA
//! into an sRGB target. Translucent items (alpha < 1) are drawn after the opaque ones, farthest
//! first, without writing depth. A frame is two passes: the opaque items into a shadow map from
//! the window's light, then the scene (multisampled and resolved into the image), lit by that
//! light (shadowed), a sky/ground ambient term and a highlight by each item's roughness. The
//! [`RenderQuality`] sets the samples, the shadow map's size and its filter: full on a GPU, fast
//! on a CPU rasteriser.
//!
//! Uses nothing else of the app (only the games' scene description): the window (`ui`) and the
//! replay (`replay`) draw through it.

mod camera;
mod mesh;
mod offscreen;
mod pipelines;
mod quality;
mod renderer;
mod window;

pub use camera::{Camera, FIELD_OF_VIEW_Y};
pub use offscreen::{FramePixels, OffscreenRenderer};
use pipelines::Pipelines;
pub use quality::RenderQuality;
pub use renderer::SceneRenderer;
pub use window::{FillCallback, SceneCallback, WindowScene};

use bytemuck::{Pod, Zeroable};
use nalgebra::{Matrix3, Matrix4, Orthographic3, Perspective3, Point3, Vector3};
use rehab_games::scene::{CameraPreset, Scene, Shape};
use std::sync::Arc;

/// Colour format of the offscreen image (linear in, sRGB stored).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// [`COLOR_FORMAT`] without its sRGB decoding: the same bytes, read as they are (the window's
/// blit into egui's non-sRGB target).
pub const ENCODED_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Most items one frame draws (a 40 × 40 maze has ~3 300 walls).
pub const MAX_INSTANCES: usize = 8192;
/// Background (a calm, light blue-grey), linear RGBA.
pub const BACKGROUND: [f64; 4] = [0.62, 0.68, 0.74, 1.0];

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter (GPU or lavapipe) was found.
    #[error(
        "no graphics adapter found (on a machine without a GPU install Mesa's lavapipe: \
         Debian package mesa-vulkan-drivers): {0}"
    )]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the graphics adapter refused a device: {0}")]
    Device(String),
    /// The image could not be read back.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    /// The requested size is unusable.
    #[error("image size {0}×{1} is out of range: expected 16–8192 pixels a side")]
    Size(u32, u32),
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    /// xyz: the direction the light travels; w: the shadow filter's radius, texels.
    light_dir: [f32; 4],
    light_view_proj: [[f32; 4]; 4],
}

/// The direction the light travels: the window's daylight, from in front (+y), to the left and
/// above the workspace, down towards the patient (a shadow falls towards them and to the right).
pub const LIGHT_DIRECTION: [f64; 3] = [0.25, -0.45, -1.0];

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Instance {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
    colour: [f32; 4],
    /// x: roughness.
    material: [f32; 4],
}

/// Which mesh an item uses: its shape and, for the round ones, how finely it is divided (by its
/// radius on the screen: [`MeshKind::for_radius_on_screen`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum MeshKind {
    /// 24 sectors × 16 stacks (768 triangles).
    Sphere,
    /// 16 × 10 (320 triangles).
    Sphere16,
    /// 12 × 8 (192 triangles).
    Sphere12,
    /// 8 × 6 (96 triangles).
    Sphere8,
    Cube,
    /// 32 sectors (128 triangles).
    Cylinder,
    /// 16 sectors.
    Cylinder16,
    /// 8 sectors.
    Cylinder8,
}

impl MeshKind {
    /// Every mesh, in the order of the renderer's table of them (their discriminants').
    const ALL: [MeshKind; 8] = [
        MeshKind::Sphere,
        MeshKind::Sphere16,
        MeshKind::Sphere12,
        MeshKind::Sphere8,
        MeshKind::Cube,
        MeshKind::Cylinder,
        MeshKind::Cylinder16,
        MeshKind::Cylinder8,
    ];

    /// The unit mesh: vertices and triangles' indices.
    fn build(self) -> (Vec<mesh::Vertex>, Vec<u32>) {
        match self {
            MeshKind::Sphere => mesh::sphere(24, 16),
            MeshKind::Sphere16 => mesh::sphere(16, 10),
            MeshKind::Sphere12 => mesh::sphere(12, 8),
            MeshKind::Sphere8 => mesh::sphere(8, 6),
            MeshKind::Cube => mesh::cube(),
            MeshKind::Cylinder => mesh::cylinder(32),
            MeshKind::Cylinder16 => mesh::cylinder(16),
            MeshKind::Cylinder8 => mesh::cylinder(8),
        }
    }

    /// The chords of the mesh's outline around a full turn, the fewest it shows from any side (a
    /// sphere's sectors, fewer than twice its stacks); none for the cube.
    fn outline_chords(self) -> Option<u32> {
        match self {
            MeshKind::Sphere => Some(24),
            MeshKind::Cylinder => Some(32),
            MeshKind::Sphere16 | MeshKind::Cylinder16 => Some(16),
            MeshKind::Sphere12 => Some(12),
            MeshKind::Sphere8 | MeshKind::Cylinder8 => Some(8),
            MeshKind::Cube => None,
        }
    }

    /// The meshes of the same shape, coarsest first.
    fn ladder(self) -> &'static [MeshKind] {
        match self {
            MeshKind::Sphere | MeshKind::Sphere16 | MeshKind::Sphere12 | MeshKind::Sphere8 => &[
                MeshKind::Sphere8,
                MeshKind::Sphere12,
                MeshKind::Sphere16,
                MeshKind::Sphere,
            ],
            MeshKind::Cylinder | MeshKind::Cylinder16 | MeshKind::Cylinder8 => &[
                MeshKind::Cylinder8,
                MeshKind::Cylinder16,
                MeshKind::Cylinder,
            ],
            MeshKind::Cube => &[MeshKind::Cube],
        }
    }

    /// The coarsest mesh of the same shape whose outline, for a radius of `px` pixels on the
    /// screen, strays from the circle by at most `error_px` (n chords stray r (1 − cos(π/n))),
    /// the finest where none does. On a CPU rasteriser a small item's time goes by its
    /// triangles, not its pixels: the 3D clock's replay spent about a third of its CPU time on
    /// round items' triangles of a few pixels each (BENCHMARKS.md, issue 22).
    fn for_radius_on_screen(self, px: f64, error_px: f64) -> MeshKind {
        let ladder = self.ladder();
        let fits = |m: &&MeshKind| {
            m.outline_chords().is_some_and(|n| {
                px * (1.0 - (std::f64::consts::PI / f64::from(n)).cos()) <= error_px
            })
        };
        let finest = ladder.last().copied().unwrap_or(self);
        ladder.iter().find(fits).copied().unwrap_or(finest)
    }
}

/// One drawable: mesh, transform, colour.
#[derive(Debug, Clone, Copy)]
struct Drawable {
    mesh: MeshKind,
    model: Matrix4<f64>,
    colour: [f32; 4],
    roughness: f32,
    /// Whether it casts a shadow (the room's walls and floor only receive them: the window's
    /// light comes in through the front wall, which would otherwise shade the whole room).
    casts_shadow: bool,
}

/// A run of instances drawn with one mesh.
#[derive(Debug, Clone, Copy)]
struct Batch {
    mesh: MeshKind,
    start: u32,
    end: u32,
    translucent: bool,
    casts_shadow: bool,
}

/// Turns the scene into drawables (items of an unsupported kind are skipped and counted).
fn drawables(scene: &Scene) -> (Vec<Drawable>, usize) {
    let mut out = Vec::with_capacity(scene.items.len());
    let mut skipped = 0;
    for item in &scene.items {
        let colour = item.colour.0;
        let roughness = item.material.roughness;
        let casts_shadow = !item.name.starts_with("room_");
        let at = Vector3::from(item.position);
        let d = match &item.shape {
            Shape::Sphere { radius } => Drawable {
                mesh: MeshKind::Sphere,
                model: Matrix4::new_translation(&at) * Matrix4::new_scaling(*radius),
                colour,
                roughness,
                casts_shadow,
            },
            Shape::Cuboid { half_extents } => Drawable {
                mesh: MeshKind::Cube,
                model: Matrix4::new_translation(&at)
                    * Matrix4::new_nonuniform_scaling(&Vector3::from(*half_extents)),
                colour,
                roughness,
                casts_shadow,
            },
            Shape::Cylinder {
                half_height,
                radius,
                axis,
            } => Drawable {
                mesh: MeshKind::Cylinder,
                model: Matrix4::new_translation(&at)
                    * rotation_z_to(Vector3::from(*axis))
                    * Matrix4::new_nonuniform_scaling(&Vector3::new(
                        *radius,
                        *radius,
                        *half_height,
                    )),
                colour,
                roughness,
                casts_shadow,
            },
            Shape::Segment { from, to, width } => {
                let a = Vector3::from(*from);
                let b = Vector3::from(*to);
                let length = (b - a).norm();
                if length < 1e-9 {
                    skipped += 1;
                    continue;
                }
                Drawable {
                    mesh: MeshKind::Cylinder,
                    model: Matrix4::new_translation(&((a + b) / 2.0))
                        * rotation_z_to(b - a)
                        * Matrix4::new_nonuniform_scaling(&Vector3::new(
                            width / 2.0,
                            width / 2.0,
                            length / 2.0,
                        )),
                    colour,
                    roughness,
                    casts_shadow,
                }
            }
            // No game ships meshes yet; an asset loader comes with the first one.
            Shape::Mesh { .. } => {
                skipped += 1;
                continue;
            }
        };
        out.push(d);
    }
    (out, skipped)
}

/// Rotation taking +z to `axis` (identity for a zero axis).
fn rotation_z_to(axis: Vector3<f64>) -> Matrix4<f64> {
    let n = axis.norm();
    if n < 1e-12 {
        return Matrix4::identity();
    }
    let a = axis / n;
    nalgebra::Rotation3::rotation_between(&Vector3::z(), &a)
        .unwrap_or_else(|| {
            nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        })
        .to_homogeneous()
}

fn instance(d: &Drawable) -> Instance {
    let m = d.model.cast::<f32>();
    let upper: Matrix3<f32> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let normal = upper
        .try_inverse()
        .map(|i| i.transpose())
        .unwrap_or_else(Matrix3::identity);
    let col4 = |i: usize| [m[(0, i)], m[(1, i)], m[(2, i)], m[(3, i)]];
    let ncol = |i: usize| [normal[(0, i)], normal[(1, i)], normal[(2, i)], 0.0];
    Instance {
        model: [col4(0), col4(1), col4(2), col4(3)],
        normal: [ncol(0), ncol(1), ncol(2)],
        colour: d.colour,
        material: [d.roughness, 0.0, 0.0, 0.0],
    }
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::scene::{Colour, Material, SceneItem};

    #[test]
    fn the_mesh_table_is_in_the_order_of_the_kinds() {
        for (i, kind) in MeshKind::ALL.iter().enumerate() {
            assert_eq!(*kind as usize, i, "{kind:?}");
        }
    }

    /// Whatever a round item's size on the screen, its mesh's outline strays from the circle by
    /// no more than the quality allows, or it is the finest there is; small items get coarse
    /// meshes, large ones the finest.
    #[test]
    fn a_round_items_mesh_is_as_coarse_as_its_size_on_the_screen_allows() {
        for error in [
            RenderQuality::Fast.outline_error_px(),
            RenderQuality::Full.outline_error_px(),
        ] {
            for kind in [MeshKind::Sphere, MeshKind::Cylinder] {
                let mut previous_chords = 0;
                for step in 0..400 {
                    let px = f64::from(step) * 0.25;
                    let mesh = kind.for_radius_on_screen(px, error);
                    let n = mesh.outline_chords().unwrap();
                    let stray = px * (1.0 - (std::f64::consts::PI / f64::from(n)).cos());
                    let finest = kind.ladder().last().copied() == Some(mesh);
                    assert!(stray <= error || finest, "{px} px: {mesh:?} strays {stray}");
                    assert!(
                        n >= previous_chords,
                        "coarser for a larger radius at {px} px"
                    );
                    previous_chords = n;
                    assert_eq!(mesh.ladder(), kind.ladder(), "the shape kept");
                }
            }
            assert_eq!(
                MeshKind::Sphere.for_radius_on_screen(2.0, error),
                MeshKind::Sphere8
            );
            assert_eq!(
                MeshKind::Sphere.for_radius_on_screen(200.0, error),
                MeshKind::Sphere
            );
        }
        assert_eq!(
            MeshKind::Cube.for_radius_on_screen(1.0, 0.5),
            MeshKind::Cube
        );
    }

    #[test]
    fn segments_become_cylinders_along_them() {
        let scene = Scene {
            items: vec![SceneItem {
                name: "s".into(),
                shape: Shape::Segment {
                    from: [0.0, 0.0, 0.0],
                    to: [0.1, 0.0, 0.0],
                    width: 0.01,
                },
                position: [0.0; 3],
                colour: Colour::WALL,
                material: Default::default(),
            }],
            ..Scene::default()
        };
        let (d, skipped) = drawables(&scene);
        assert_eq!((d.len(), skipped), (1, 0));
        // The cylinder's +z end (0, 0, 1) lands at the segment's end.
        let end = d[0].model * nalgebra::Vector4::new(0.0, 0.0, 1.0, 1.0);
        assert!((end.x - 0.1).abs() < 1e-12 && end.y.abs() < 1e-12 && end.z.abs() < 1e-12);
    }

    #[test]
    fn top_camera_frames_the_scene() {
        let scene = Scene {
            items: vec![SceneItem {
                name: "t".into(),
                shape: Shape::Sphere { radius: 0.01 },
                position: [0.14, 0.0, 0.0],
                colour: Colour::TARGET,
                material: Material::PLASTIC,
            }],
            ..Scene::default()
        };
        let c = Camera::for_scene(CameraPreset::Top, &scene);
        let vp = c.view_projection(1.0);
        let p = vp * nalgebra::Vector4::new(0.14_f32, 0.0, 0.0, 1.0);
        let ndc = p / p.w;
        assert!(
            ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z),
            "{ndc:?}"
        );
    }
}
