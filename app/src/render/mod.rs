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
//! first, without writing depth.
//!
//! Uses nothing else of the app (only the games' scene description): the window (`ui`) and the
//! replay (`replay`) draw through it.

mod camera;
mod mesh;
mod offscreen;
mod window;

pub use camera::Camera;
pub use offscreen::OffscreenRenderer;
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
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Instance {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
    colour: [f32; 4],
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
}

/// Turns the scene into drawables (items of an unsupported kind are skipped and counted).
fn drawables(scene: &Scene) -> (Vec<Drawable>, usize) {
    let mut out = Vec::with_capacity(scene.items.len());
    let mut skipped = 0;
    for item in &scene.items {
        let colour = item.colour.0;
        let at = Vector3::from(item.position);
        let d = match &item.shape {
            Shape::Sphere { radius } => Drawable {
                mesh: MeshKind::Sphere,
                model: Matrix4::new_translation(&at) * Matrix4::new_scaling(*radius),
                colour,
            },
            Shape::Cuboid { half_extents } => Drawable {
                mesh: MeshKind::Cube,
                model: Matrix4::new_translation(&at)
                    * Matrix4::new_nonuniform_scaling(&Vector3::from(*half_extents)),
                colour,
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
    }
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// The scene pipeline and its resources, for one image size.
pub struct SceneRenderer {
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    camera_buffer: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    meshes: [GpuMesh; 3],
    target: Option<(
        wgpu::Texture,
        wgpu::TextureView,
        wgpu::TextureView,
        [u32; 2],
    )>,
    /// Items skipped in the last frame (unsupported shapes, or over [`MAX_INSTANCES`]).
    pub skipped: usize,
}

impl SceneRenderer {
    /// Builds the pipelines on `device`.
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::util::DeviceExt;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera group"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buffer.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene layout"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: size_of::<mesh::Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
        };
        let instance_layout = wgpu::VertexBufferLayout {
            array_stride: size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![
                2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
                6 => Float32x4, 7 => Float32x4, 8 => Float32x4, 9 => Float32x4
            ],
        };
        let pipeline = |label, blend, depth_write| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[Some(vertex_layout.clone()), Some(instance_layout.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let opaque = pipeline("scene opaque", None, true);
        let translucent = pipeline(
            "scene translucent",
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
        );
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
            opaque,
            translucent,
            camera_buffer,
            camera_group,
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
        self.target.as_ref().map(|t| &t.0)
    }

    /// A view of the offscreen colour texture (after [`Self::render`]).
    pub fn color_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.1)
    }

    fn ensure_target(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        if self.target.as_ref().is_some_and(|t| t.3 == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("scene colour"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("scene depth"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
        self.target = Some((color, color_view, depth_view, size));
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
        let aspect = f64::from(size[0]) / f64::from(size[1]);
        let light = Vector3::new(-0.3, 0.4, -1.0).normalize();
        let uniform = CameraUniform {
            view_proj: camera.view_projection(aspect).into(),
            eye: [
                camera.eye[0] as f32,
                camera.eye[1] as f32,
                camera.eye[2] as f32,
                1.0,
            ],
            light_dir: [light.x as f32, light.y as f32, light.z as f32, 0.0],
        };
        queue.write_buffer(&self.camera_buffer, 0, bytemuck::bytes_of(&uniform));

        let (mut items, skipped) = drawables(scene);
        self.skipped = skipped + items.len().saturating_sub(MAX_INSTANCES);
        items.truncate(MAX_INSTANCES);
        // Opaque first (grouped by mesh), then translucent farthest first.
        let eye = Vector3::from(camera.eye);
        let (opaque, mut translucent): (Vec<Drawable>, Vec<Drawable>) =
            items.into_iter().partition(|d| d.colour[3] >= 0.999);
        let depth_of = |d: &Drawable| (d.model.column(3).xyz() - eye).norm();
        translucent.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
        let mut batches: Vec<(MeshKind, u32, u32, bool)> = Vec::new();
        let mut data: Vec<Instance> = Vec::with_capacity(opaque.len() + translucent.len());
        for kind in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Cylinder] {
            let start = data.len() as u32;
            data.extend(opaque.iter().filter(|d| d.mesh == kind).map(instance));
            let end = data.len() as u32;
            if end > start {
                batches.push((kind, start, end, false));
            }
        }
        for d in &translucent {
            let i = data.len() as u32;
            data.push(instance(d));
            batches.push((d.mesh, i, i + 1, true));
        }
        if !data.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&data));
        }
        let Some((_, color_view, depth_view, _)) = &self.target else {
            return;
        };
        let [r, g, b, a] = BACKGROUND;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth_view,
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
        pass.set_bind_group(0, &self.camera_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let mut translucent_set = false;
        pass.set_pipeline(&self.opaque);
        for (kind, start, end, is_translucent) in batches {
            if is_translucent && !translucent_set {
                pass.set_pipeline(&self.translucent);
                translucent_set = true;
            }
            let mesh = &self.meshes[kind as usize];
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, start..end);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::scene::{Colour, SceneItem};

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
