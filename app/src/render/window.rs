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
    /// The opaque fill ([`FillCallback`]): no bindings, its colour in the draw's first instance.
    fill: wgpu::RenderPipeline,
}

impl WindowScene {
    /// Builds the renderer (at `quality`, resolved for the window's adapter) and the blit into
    /// egui's target format.
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        quality: RenderQuality,
    ) -> Self {
        let renderer = SceneRenderer::new(adapter, device, quality);
        // Into a non-sRGB target (egui's choice) the image's encoded bytes: copied through its
        // non-sRGB view, or, where the adapter has no such view (OpenGL), decoded on load and
        // encoded again by the blit. Into an sRGB target its decoded values.
        let encoded_copy = !target_format.is_srgb() && renderer.has_encoded_view();
        let blit_fs = if target_format.is_srgb() || encoded_copy {
            "blit_fs"
        } else {
            "blit_encode_fs"
        };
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
        let target = WindowTarget {
            device,
            shader: &shader,
            format: target_format,
        };
        let blit = target.pipeline("blit", &[Some(&blit_layout)], ("blit_vs", blit_fs));
        // A non-sRGB target (egui's choice) takes the colour's encoded values, an sRGB one its
        // linear values.
        let fill_vs = if target_format.is_srgb() {
            "fill_linear_vs"
        } else {
            "fill_vs"
        };
        let fill = target.pipeline("fill", &[], (fill_vs, "fill_fs"));
        Self {
            renderer,
            blit,
            blit_layout,
            encoded_copy,
            blit_group: None,
            fill,
        }
    }
}

/// The window's target, for the pipelines that draw a full-screen triangle into it.
struct WindowTarget<'a> {
    device: &'a wgpu::Device,
    shader: &'a wgpu::ShaderModule,
    format: wgpu::TextureFormat,
}

impl WindowTarget<'_> {
    /// A pipeline of `scene.wgsl`'s `entry_points` (vertex, fragment) over `groups`, writing the
    /// target without blending (its pixels are written, not read: what a CPU rasteriser draws
    /// fastest).
    fn pipeline(
        &self,
        label: &str,
        groups: &[Option<&wgpu::BindGroupLayout>],
        (vertex, fragment): (&str, &str),
    ) -> wgpu::RenderPipeline {
        let layout = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            });
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: self.shader,
                    entry_point: Some(vertex),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: self.shader,
                    entry_point: Some(fragment),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

/// egui paint callback filling its rectangle with an opaque colour, written without blending:
/// a panel's background. egui's own fill is blended, and llvmpipe took ~15–20 ms a
/// frame to blend the console's panel at 1280×720 (BENCHMARKS.md, issue 22). Each fill has its
/// own colour: it travels as the draw's first instance (no buffer written between fills).
pub struct FillCallback {
    /// The colour (its alpha is ignored: the fill is opaque).
    pub colour: egui::Color32,
}

impl FillCallback {
    /// The colour's sRGB-encoded bytes as `scene.wgsl`'s `fill_vs` unpacks them.
    fn packed(&self) -> u32 {
        let [r, g, b, _] = self.colour.to_srgba_unmultiplied();
        u32::from(r) | u32::from(g) << 8 | u32::from(b) << 16
    }
}

impl egui_wgpu::CallbackTrait for FillCallback {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(window) = resources.get::<WindowScene>() else {
            return;
        };
        let packed = self.packed();
        render_pass.set_pipeline(&window.fill);
        render_pass.draw(0..3, packed..packed + 1);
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
