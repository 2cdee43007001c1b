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
//! the window's light ([`SHADOW_SIZE`]²), then the scene with 4× MSAA ([`SAMPLES`]) resolved
//! into the image, lit by that light (shadowed), a sky/ground ambient term and a highlight by
//! each item's roughness.
//!
//! Uses nothing else of the app (only the games' scene description): the window (`ui`) and the
//! replay (`replay`) draw through it.

mod camera;
mod mesh;
mod offscreen;
mod pipelines;
mod window;

pub use camera::Camera;
pub use offscreen::OffscreenRenderer;
use pipelines::Pipelines;
pub use pipelines::{SAMPLES, SHADOW_SIZE};
pub use window::{SceneCallback, WindowScene};

use bytemuck::{Pod, Zeroable};
use nalgebra::{Matrix3, Matrix4, Orthographic3, Perspective3, Point3, Vector3};
use rehab_games::scene::{CameraPreset, Scene, Shape};
use std::sync::Arc;

/// Colour format of the offscreen image (linear in, sRGB stored).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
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

/// Which mesh an item uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum MeshKind {
    Sphere,
    Cube,
    Cylinder,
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

/// The image a scene renders into, for one size: the multisampled colour and depth, and the
/// single-sampled colour they resolve to (what the window shows and the replay reads back).
struct Target {
    msaa_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    size: [u32; 2],
}

/// The scene pipeline and its resources, for one image size.
pub struct SceneRenderer {
    pipelines: Pipelines,
    instances: wgpu::Buffer,
    meshes: [GpuMesh; 3],
    target: Option<Target>,
    /// Items skipped in the last frame (unsupported shapes, or over [`MAX_INSTANCES`]).
    pub skipped: usize,
}

impl SceneRenderer {
    /// Builds the pipelines on `device`.
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::util::DeviceExt;
        let instances = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("instances"),
            size: (MAX_INSTANCES * size_of::<Instance>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let upload = |(vertices, indices): (Vec<mesh::Vertex>, Vec<u32>)| GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            count: indices.len() as u32,
        };
        Self {
            pipelines: Pipelines::new(device),
            instances,
            meshes: [
                upload(mesh::sphere(24, 16)),
                upload(mesh::cube()),
                upload(mesh::cylinder(32)),
            ],
            target: None,
            skipped: 0,
        }
    }

    /// The offscreen colour texture (after [`Self::render`]).
    pub fn color_texture(&self) -> Option<&wgpu::Texture> {
        self.target.as_ref().map(|t| &t.resolved)
    }

    /// A view of the offscreen colour texture (after [`Self::render`]).
    pub fn color_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.resolved_view)
    }

    fn ensure_target(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        if self.target.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label, sample_count, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let msaa = texture("scene colour (MSAA)", SAMPLES, COLOR_FORMAT, attachment);
        let depth = texture("scene depth", SAMPLES, DEPTH_FORMAT, attachment);
        let resolved = texture(
            "scene colour",
            1,
            COLOR_FORMAT,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        );
        self.target = Some(Target {
            msaa_view: view(&msaa),
            depth_view: view(&depth),
            resolved_view: view(&resolved),
            resolved,
            size,
        });
    }

    /// Records the scene into the offscreen texture of `size` pixels.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &Scene,
        camera: &Camera,
        size: [u32; 2],
    ) {
        let size = [size[0].clamp(1, 8192), size[1].clamp(1, 8192)];
        self.ensure_target(device, size);
        let (mut items, skipped) = drawables(scene);
        self.skipped = skipped + items.len().saturating_sub(MAX_INSTANCES);
        items.truncate(MAX_INSTANCES);
        // Opaque first (grouped by mesh), then translucent farthest first.
        let eye = Vector3::from(camera.eye);
        let (opaque, mut translucent): (Vec<Drawable>, Vec<Drawable>) =
            items.into_iter().partition(|d| d.colour[3] >= 0.999);
        let depth_of = |d: &Drawable| (d.model.column(3).xyz() - eye).norm();
        translucent.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
        let mut batches: Vec<Batch> = Vec::new();
        let mut data: Vec<Instance> = Vec::with_capacity(opaque.len() + translucent.len());
        for casts_shadow in [true, false] {
            for mesh in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Cylinder] {
                let start = data.len() as u32;
                data.extend(
                    opaque
                        .iter()
                        .filter(|d| d.mesh == mesh && d.casts_shadow == casts_shadow)
                        .map(instance),
                );
                let end = data.len() as u32;
                if end > start {
                    batches.push(Batch {
                        mesh,
                        start,
                        end,
                        translucent: false,
                        casts_shadow,
                    });
                }
            }
        }
        for d in &translucent {
            let i = data.len() as u32;
            data.push(instance(d));
            batches.push(Batch {
                mesh: d.mesh,
                start: i,
                end: i + 1,
                translucent: true,
                casts_shadow: false,
            });
        }
        if !data.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&data));
        }
        let aspect = f64::from(size[0]) / f64::from(size[1]);
        let light = Vector3::from(LIGHT_DIRECTION).normalize();
        let casting: Vec<Drawable> = opaque.iter().copied().filter(|d| d.casts_shadow).collect();
        let (centre, radius) = opaque_bounds(&casting);
        let uniform = CameraUniform {
            view_proj: camera.view_projection(aspect).into(),
            eye: [
                camera.eye[0] as f32,
                camera.eye[1] as f32,
                camera.eye[2] as f32,
                1.0,
            ],
            light_dir: [light.x as f32, light.y as f32, light.z as f32, 0.0],
            light_view_proj: camera::light_view_projection(light, centre, radius).into(),
        };
        queue.write_buffer(
            &self.pipelines.camera_buffer,
            0,
            bytemuck::bytes_of(&uniform),
        );
        self.shadow_pass(encoder, &batches);
        self.scene_pass(encoder, &batches);
    }

    /// The opaque batches' depth from the light into the shadow map.
    fn shadow_pass(&self, encoder: &mut wgpu::CommandEncoder, batches: &[Batch]) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.pipelines.shadow_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipelines.shadow);
        pass.set_bind_group(0, &self.pipelines.camera_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for b in batches.iter().filter(|b| b.casts_shadow) {
            let mesh = &self.meshes[b.mesh as usize];
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, b.start..b.end);
        }
    }

    /// Every batch, lit and shadowed, multisampled and resolved into the image.
    fn scene_pass(&self, encoder: &mut wgpu::CommandEncoder, batches: &[Batch]) {
        let Some(target) = &self.target else {
            return;
        };
        let [r, g, b, a] = BACKGROUND;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.msaa_view,
                depth_slice: None,
                resolve_target: Some(&target.resolved_view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                    // The samples are only needed until they are resolved.
                    store: wgpu::StoreOp::Discard,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.pipelines.camera_group, &[]);
        pass.set_bind_group(1, &self.pipelines.shadow_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let mut translucent_set = false;
        pass.set_pipeline(&self.pipelines.opaque);
        for b in batches {
            if b.translucent && !translucent_set {
                pass.set_pipeline(&self.pipelines.translucent);
                translucent_set = true;
            }
            let mesh = &self.meshes[b.mesh as usize];
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, b.start..b.end);
        }
    }
}

/// The centre and radius (m) of a sphere around the opaque drawables (what casts shadows).
fn opaque_bounds(opaque: &[Drawable]) -> (Vector3<f64>, f64) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for d in opaque {
        let at = d.model.column(3).xyz();
        // The largest of the unit mesh's axes once transformed bounds it.
        let reach = (0..3)
            .map(|i| d.model.column(i).xyz().norm())
            .fold(0.0, f64::max)
            * 3f64.sqrt();
        lo = lo.inf(&(at - Vector3::repeat(reach)));
        hi = hi.sup(&(at + Vector3::repeat(reach)));
    }
    if !lo.x.is_finite() {
        return (Vector3::zeros(), 0.5);
    }
    ((lo + hi) / 2.0, ((hi - lo).norm() / 2.0).max(0.05))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::scene::{Colour, Material, SceneItem};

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
