//! The scene in the window: egui-wgpu's paint callback renders it offscreen in `prepare` with the
//! window's device and blits it in `paint`; and an opaque fill for the UI's large backgrounds
//! ([`FillCallback`]).

use super::*;

/// What egui's paint callback needs, kept in egui-wgpu's callback resources.
pub struct WindowScene {
    renderer: SceneRenderer,
    blit: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    /// The target is not sRGB: blit the image's encoded bytes (its non-sRGB view).
    encoded_copy: bool,
    blit_group: Option<wgpu::BindGroup>,
    fill: wgpu::RenderPipeline,
    /// The fill's colour (a `vec4<f32>` uniform), as the target takes it.
    fill_colour: wgpu::Buffer,
    fill_group: wgpu::BindGroup,
}

impl WindowScene {
    /// Builds the renderer (at `quality`, resolved for the window's adapter) and the blit into
    /// egui's target format.
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        quality: RenderQuality,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit pipeline layout"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("blit_vs"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("blit_fs"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let (fill, fill_colour, fill_group) = fill_pipeline(device, &shader, target_format);
        Self {
            renderer: SceneRenderer::new(device, quality),
            blit,
            blit_layout,
            encoded_copy: !target_format.is_srgb(),
            blit_group: None,
            fill,
            fill_colour,
            fill_group,
        }
    }
}

/// The opaque fill's pipeline (no blending: the target's pixels are written, not read), its
/// colour's uniform buffer and their bind group.
fn fill_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    target_format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::Buffer, wgpu::BindGroup) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("fill layout"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let colour = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("fill colour"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("fill group"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: colour.as_entire_binding(),
        }],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("fill pipeline layout"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("fill"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("blit_vs"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fill_fs"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, colour, group)
}

/// egui paint callback filling its rectangle with an opaque colour, written without blending:
/// a panel's background. egui's own fill is blended, and llvmpipe took ~15–20 ms a frame to
/// blend the console's panel at 1280×720 (BENCHMARKS.md, issue 22). One colour a frame (the
/// last callback's), which is what the console's panel needs.
pub struct FillCallback {
    /// The colour (opaque).
    pub colour: egui::Color32,
}

impl egui_wgpu::CallbackTrait for FillCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(window) = resources.get::<WindowScene>() else {
            return Vec::new();
        };
        // A non-sRGB target (egui's choice) takes the colour's gamma-encoded values, an sRGB one
        // its linear values.
        let colour = if window.encoded_copy {
            self.colour.to_normalized_gamma_f32()
        } else {
            egui::Rgba::from(self.colour).to_array()
        };
        queue.write_buffer(&window.fill_colour, 0, bytemuck::cast_slice(&colour));
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(window) = resources.get::<WindowScene>() else {
            return;
        };
        render_pass.set_pipeline(&window.fill);
        render_pass.set_bind_group(0, &window.fill_group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}

/// egui paint callback drawing a scene in a rectangle of the UI.
pub struct SceneCallback {
    /// The scene to draw.
    pub scene: Arc<Scene>,
    /// The camera.
    pub camera: Camera,
    /// Size of the rectangle in physical pixels.
    pub size: [u32; 2],
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let _span =
            tracing::trace_span!(target: "rehab_app::frame", "frame.scene_render").entered();
        let Some(window) = resources.get_mut::<WindowScene>() else {
            return Vec::new();
        };
        window
            .renderer
            .render(device, queue, encoder, &self.scene, &self.camera, self.size);
        let view = if window.encoded_copy {
            window.renderer.encoded_color_view()
        } else {
            window.renderer.color_view()
        };
        if let Some(view) = view {
            window.blit_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit group"),
                layout: &window.blit_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                }],
            }));
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(window) = resources.get::<WindowScene>() else {
            return;
        };
        let Some(group) = &window.blit_group else {
            return;
        };
        render_pass.set_pipeline(&window.blit);
        render_pass.set_bind_group(0, group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}
