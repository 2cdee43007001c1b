//! The scene renderer: the items into an offscreen image through the shadow pass and the scene
//! pass. At fast quality the room (its floor, walls and window: static while the camera stays,
//! and casting no shadow) is drawn once per camera and size into a background that each frame
//! starts from, so a CPU rasteriser shades only the task's items every frame; the room then
//! receives no shadow from them (full quality draws everything every frame).

use super::*;

/// The image a scene renders into, for one size: the multisampled colour (none without
/// multisampling) and depth, and the single-sampled colour they resolve to (what the window shows
/// and the replay reads back).
struct Target {
    msaa_view: Option<wgpu::TextureView>,
    /// The depth's view (which keeps its texture).
    depth_view: wgpu::TextureView,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    /// `resolved` as [`ENCODED_COLOR_FORMAT`] (none where the adapter has no view formats:
    /// OpenGL ES / WebGL).
    encoded_view: Option<wgpu::TextureView>,
    size: [u32; 2],
    /// Fast quality: the room alone, as the frames start from it.
    background: Option<Background>,
}

/// The room drawn alone (colour, single-sampled; the depth its own pass needs) and what it was
/// drawn for: the camera, the size and the room's instances, as bytes (empty: not drawn yet).
struct Background {
    colour: wgpu::Texture,
    colour_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    key: Vec<u8>,
}

/// Whether a batch is the room's (opaque and casting no shadow: `room_…` items).
fn is_room(b: &Batch) -> bool {
    !b.translucent && !b.casts_shadow
}

/// The scene pipeline and its resources, for one image size.
pub struct SceneRenderer {
    pipelines: Pipelines,
    instances: wgpu::Buffer,
    meshes: [GpuMesh; MeshKind::ALL.len()],
    target: Option<Target>,
    quality: RenderQuality,
    /// Whether the adapter can view a texture in another format (`DownlevelFlags::VIEW_FORMATS`;
    /// not on OpenGL): the image's encoded view needs it.
    view_formats: bool,
    /// Items skipped in the last frame (unsupported shapes, or over [`MAX_INSTANCES`]).
    pub skipped: usize,
}

impl SceneRenderer {
    /// Builds the pipelines on `device` (of `adapter`) for `quality` (resolved: not
    /// [`RenderQuality::Auto`], which draws as full).
    pub fn new(adapter: &wgpu::Adapter, device: &wgpu::Device, quality: RenderQuality) -> Self {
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
            pipelines: Pipelines::new(device, quality),
            instances,
            meshes: MeshKind::ALL.map(|kind| upload(kind.build())),
            target: None,
            quality,
            view_formats: adapter
                .get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::VIEW_FORMATS),
            skipped: 0,
        }
    }

    /// The quality it draws with.
    pub fn quality(&self) -> RenderQuality {
        self.quality
    }

    /// The offscreen colour texture (after [`Self::render`]).
    pub fn color_texture(&self) -> Option<&wgpu::Texture> {
        self.target.as_ref().map(|t| &t.resolved)
    }

    /// A view of the offscreen colour texture (after [`Self::render`]).
    pub fn color_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.resolved_view)
    }

    /// The same texture viewed as [`ENCODED_COLOR_FORMAT`]: its sRGB-encoded bytes, not decoded
    /// (none where the adapter cannot view a texture in another format).
    pub fn encoded_color_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().and_then(|t| t.encoded_view.as_ref())
    }

    /// Whether [`Self::encoded_color_view`] exists on this adapter.
    pub fn has_encoded_view(&self) -> bool {
        self.view_formats
    }

    fn ensure_target(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        if self.target.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label, sample_count, format, usage, view_formats: &[wgpu::TextureFormat]| {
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
                view_formats,
            })
        };
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let copies = wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST;
        let samples = self.quality.samples();
        let msaa = (samples > 1).then(|| {
            texture(
                "scene colour (MSAA)",
                samples,
                COLOR_FORMAT,
                attachment,
                &[],
            )
        });
        let depth = texture("scene depth", samples, DEPTH_FORMAT, attachment, &[]);
        let resolved = texture(
            "scene colour",
            1,
            COLOR_FORMAT,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING | copies,
            if self.view_formats {
                &[ENCODED_COLOR_FORMAT]
            } else {
                &[]
            },
        );
        let background = (self.quality == RenderQuality::Fast).then(|| {
            let colour = texture("room colour", 1, COLOR_FORMAT, attachment | copies, &[]);
            let depth = texture("room depth", 1, DEPTH_FORMAT, attachment, &[]);
            Background {
                colour_view: view(&colour),
                depth_view: view(&depth),
                colour,
                key: Vec::new(),
            }
        });
        self.target = Some(Target {
            msaa_view: msaa.as_ref().map(view),
            depth_view: view(&depth),
            resolved_view: view(&resolved),
            encoded_view: self.view_formats.then(|| {
                resolved.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(ENCODED_COLOR_FORMAT),
                    ..wgpu::TextureViewDescriptor::default()
                })
            }),
            resolved,
            size,
            background,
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
        for d in &mut items {
            // A round item's radius: its model's scale across its axis (x).
            let radius = d.model.fixed_view::<3, 1>(0, 0).norm();
            let centre = d.model.column(3).xyz();
            let px = radius * camera.pixels_per_metre(centre, size[1]);
            d.mesh = d
                .mesh
                .for_radius_on_screen(px, self.quality.outline_error_px());
        }
        // Opaque first (grouped by mesh), then translucent farthest first.
        let eye = Vector3::from(camera.eye);
        let (opaque, mut translucent): (Vec<Drawable>, Vec<Drawable>) =
            items.into_iter().partition(|d| d.colour[3] >= 0.999);
        let depth_of = |d: &Drawable| (d.model.column(3).xyz() - eye).norm();
        translucent.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
        let mut batches: Vec<Batch> = Vec::new();
        let mut data: Vec<Instance> = Vec::with_capacity(opaque.len() + translucent.len());
        for casts_shadow in [true, false] {
            for mesh in MeshKind::ALL {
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
        let (centre, radius) = opaque_bounds(opaque.iter().filter(|d| d.casts_shadow));
        let uniform = CameraUniform {
            view_proj: camera.view_projection(aspect).into(),
            eye: [
                camera.eye[0] as f32,
                camera.eye[1] as f32,
                camera.eye[2] as f32,
                1.0,
            ],
            light_dir: [
                light.x as f32,
                light.y as f32,
                light.z as f32,
                self.quality.shadow_filter_radius() as f32,
            ],
            light_view_proj: camera::light_view_projection(light, centre, radius).into(),
        };
        queue.write_buffer(
            &self.pipelines.camera_buffer,
            0,
            bytemuck::bytes_of(&uniform),
        );
        self.shadow_pass(encoder, &batches);
        let room_drawn = self.room_background(encoder, &batches, &data, &uniform);
        self.scene_pass(encoder, &batches, room_drawn);
    }

    /// Fast quality: brings the room's background up to date (drawn again only when the camera,
    /// the size or the room changed) and copies its colour into the image to start the frame
    /// from; true when it did (the scene pass then draws the rest over it, its depth cleared).
    fn room_background(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        batches: &[Batch],
        data: &[Instance],
        uniform: &CameraUniform,
    ) -> bool {
        let Some(target) = &mut self.target else {
            return false;
        };
        let Some(background) = &mut target.background else {
            return false;
        };
        // No room (the top view): nothing to keep; the scene pass clears instead of copying.
        if !batches.iter().any(is_room) {
            return false;
        }
        let mut key = Vec::with_capacity(256);
        key.extend_from_slice(bytemuck::bytes_of(&uniform.view_proj));
        key.extend_from_slice(bytemuck::bytes_of(&uniform.eye));
        key.extend_from_slice(bytemuck::bytes_of(&uniform.light_dir));
        key.extend_from_slice(bytemuck::bytes_of(&target.size));
        for b in batches.iter().filter(|b| is_room(b)) {
            let room = data
                .get(b.start as usize..b.end as usize)
                .unwrap_or_default();
            key.extend_from_slice(bytemuck::cast_slice(room));
        }
        if background.key != key {
            draw_room(
                encoder,
                &self.pipelines,
                &self.meshes,
                &self.instances,
                background,
                batches,
            );
            background.key = key;
        }
        let extent = wgpu::Extent3d {
            width: target.size[0],
            height: target.size[1],
            depth_or_array_layers: 1,
        };
        encoder.copy_texture_to_texture(
            background.colour.as_image_copy(),
            target.resolved.as_image_copy(),
            extent,
        );
        // Only the colour: the room (floor, walls, window) is behind everything else drawn, so
        // the scene pass starts from a cleared depth instead of the room's (a full-image copy
        // fewer a frame on a CPU rasteriser; the golden frames hold it to the same pixels).
        true
    }

    /// The opaque batches' depth from the light into the shadow map.
    fn shadow_pass(&self, encoder: &mut wgpu::CommandEncoder, batches: &[Batch]) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth_attachment(
                &self.pipelines.shadow_view,
                wgpu::LoadOp::Clear(1.0),
                wgpu::StoreOp::Store,
            )),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipelines.shadow);
        pass.set_bind_group(0, &self.pipelines.camera_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for b in batches.iter().filter(|b| b.casts_shadow) {
            draw_batch(&mut pass, &self.meshes, b);
        }
    }

    /// Every batch, lit and shadowed, into the image (multisampled and resolved into it); over
    /// the room's background without the room when `room_drawn`.
    fn scene_pass(&self, encoder: &mut wgpu::CommandEncoder, batches: &[Batch], room_drawn: bool) {
        let Some(target) = &self.target else {
            return;
        };
        let [r, g, b, a] = BACKGROUND;
        let (colour_load, depth_load) = if room_drawn {
            (wgpu::LoadOp::Load, wgpu::LoadOp::Clear(1.0))
        } else {
            (
                wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                wgpu::LoadOp::Clear(1.0),
            )
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.msaa_view.as_ref().unwrap_or(&target.resolved_view),
                depth_slice: None,
                resolve_target: target.msaa_view.as_ref().map(|_| &target.resolved_view),
                ops: wgpu::Operations {
                    load: colour_load,
                    // The samples are only needed until they are resolved.
                    store: if target.msaa_view.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(depth_attachment(
                &target.depth_view,
                depth_load,
                wgpu::StoreOp::Discard,
            )),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.pipelines.camera_group, &[]);
        pass.set_bind_group(1, &self.pipelines.shadow_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let mut translucent_set = false;
        pass.set_pipeline(&self.pipelines.opaque);
        for b in batches.iter().filter(|b| !(room_drawn && is_room(b))) {
            if b.translucent && !translucent_set {
                pass.set_pipeline(&self.pipelines.translucent);
                translucent_set = true;
            }
            draw_batch(&mut pass, &self.meshes, b);
        }
    }
}

/// The centre and radius (m) of a sphere around the opaque drawables (what casts shadows).
fn opaque_bounds<'a>(opaque: impl Iterator<Item = &'a Drawable>) -> (Vector3<f64>, f64) {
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

/// The room's batches alone into `background` (cleared first), unshadowed: the task's items that
/// cast shadows move, the background stays.
fn draw_room(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    meshes: &[GpuMesh; MeshKind::ALL.len()],
    instances: &wgpu::Buffer,
    background: &Background,
    batches: &[Batch],
) {
    let [r, g, b, a] = BACKGROUND;
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("room pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &background.colour_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(depth_attachment(
            &background.depth_view,
            wgpu::LoadOp::Clear(1.0),
            wgpu::StoreOp::Store,
        )),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(&pipelines.room);
    pass.set_bind_group(0, &pipelines.camera_group, &[]);
    pass.set_bind_group(1, &pipelines.shadow_group, &[]);
    pass.set_vertex_buffer(1, instances.slice(..));
    for b in batches.iter().filter(|b| is_room(b)) {
        draw_batch(&mut pass, meshes, b);
    }
}

/// One batch's instances with its mesh (the instance buffer is bound at slot 1).
fn draw_batch(pass: &mut wgpu::RenderPass<'_>, meshes: &[GpuMesh; MeshKind::ALL.len()], b: &Batch) {
    let mesh = &meshes[b.mesh as usize];
    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(0..mesh.count, 0, b.start..b.end);
}

/// A depth attachment (no stencil) of `view`.
fn depth_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<f32>,
    store: wgpu::StoreOp,
) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations { load, store }),
        stencil_ops: None,
    }
}
