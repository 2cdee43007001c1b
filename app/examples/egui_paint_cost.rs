//! What egui's pixels cost the adapter the machine has (lavapipe where there is no GPU), in one
//! run (BENCHMARKS.md, issue 22; `vendor/egui-wgpu/PATCH.md`):
//!
//! 1. **The shader, a pixel**: egui-wgpu's own pipeline (its blend state, its vertex layout) with
//!    its fragment shader as published (the texture filtering chosen by a branch on a uniform,
//!    per fragment) and as patched (the choice a pipeline constant), ten layers of one quad over
//!    the console's 460 × 720 pixels: ns a pixel.
//! 2. **The console, a frame**: the therapist console laid out at the window's size (1280 × 720,
//!    the console's panel on the right, its background left to the app's opaque fill as in the
//!    window), tessellated and painted by the egui-wgpu this workspace builds (the patched one;
//!    comment out `[patch.crates-io]` in the root `Cargo.toml` for the published one): ms.
//!
//! `cargo run --release -p rehab-app --example egui_paint_cost -- [FRAMES]` (default 60 a case;
//! the median is printed).

// A benchmark measures wall-clock time; its setup failing is a failed benchmark.
#![allow(clippy::disallowed_methods, clippy::expect_used)]

use rehab_app::ui::console::ConsolePanel;
use std::time::Instant;
use wgpu::util::DeviceExt as _;

/// The shader the workspace's egui-wgpu compiles (the patched copy).
const PATCHED: &str = include_str!("../../vendor/egui-wgpu/src/egui.wgsl");
/// The window's size in pixels, and the console panel's width.
const WINDOW: [u32; 2] = [1280, 720];
const CONSOLE_WIDTH: f32 = 460.0;
/// The target format eframe picks on lavapipe (egui prefers a non-sRGB one).
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Bgra8Unorm;

/// The shader as published: the branch on the uniform, per fragment.
fn published_shader() -> String {
    PATCHED.replace(
        "if !PREDICTABLE_TEXTURE_FILTERING {",
        "if r_locals.predictable_texture_filtering == 0 {",
    )
}

fn main() {
    let frames: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(60)
        .max(3);
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::GL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .expect("an adapter (install mesa-vulkan-drivers for lavapipe)");
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))
        .expect("a device on the adapter");
    println!(
        "egui's pixels on {} ({:?}), median of {frames}",
        adapter.get_info().name,
        adapter.get_info().device_type
    );
    let target = Target::new(&device);
    let layer = QuadLayer::new(&device, &queue);
    let pixels = 10.0 * f64::from(CONSOLE_WIDTH) * f64::from(WINDOW[1]);
    for (name, source) in [
        ("as published", published_shader()),
        ("patched", PATCHED.to_owned()),
    ] {
        let pipeline = layer.pipeline(&device, &source);
        let ms = median_ms(frames, || {
            target.pass(&device, &queue, |pass| layer.draw(pass, &pipeline));
        });
        println!(
            "the shader {name:12}: 10 layers of {CONSOLE_WIDTH} × {} px in {ms:.2} ms, {:.1} ns a pixel",
            WINDOW[1],
            ms * 1e6 / pixels
        );
    }
    let (primitives, textures) = console_frame();
    let mut renderer = egui_wgpu::Renderer::new(&device, FORMAT, Default::default());
    for (id, deltas) in &textures.set {
        for delta in deltas {
            renderer.update_texture(&device, &queue, *id, delta);
        }
    }
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: WINDOW,
        pixels_per_point: 1.0,
    };
    let triangles: usize = primitives
        .iter()
        .map(|p| match &p.primitive {
            egui::epaint::Primitive::Mesh(m) => m.indices.len() / 3,
            egui::epaint::Primitive::Callback(_) => 0,
        })
        .sum();
    let ms = median_ms(frames, || {
        target.egui_pass(&device, &queue, &mut renderer, &primitives, &screen);
    });
    println!(
        "the console painted by this build's egui-wgpu: {} primitives, {triangles} triangles, {ms:.2} ms a frame",
        primitives.len()
    );
}

/// The median of `frames` runs of `work` (each submitted and waited for), ms.
fn median_ms(frames: usize, mut work: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..frames)
        .map(|_| {
            let started = Instant::now();
            work();
            started.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times.get(times.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The console's shapes for one frame at the window's size, tessellated, and the textures
/// (the font atlas) they need. The panel's own background is left out, as the window leaves it
/// to the app's opaque fill (`render::FillCallback`).
fn console_frame() -> (Vec<egui::ClippedPrimitive>, egui::TexturesDelta) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
    let mut console = ConsolePanel::new(&dir, "planar", "healthy");
    console.select("maze_large");
    console.device.embedded = true;
    let ctx = egui::Context::default();
    let mut textures = egui::TexturesDelta::default();
    let mut output = None;
    // A few passes: egui settles its layout (sizes measured in the first pass) before the one kept.
    for _ in 0..4 {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(WINDOW[0] as f32, WINDOW[1] as f32),
            )),
            ..Default::default()
        };
        let mut out = ctx.run_ui(input, |ui| {
            egui::Panel::right("console")
                .exact_size(CONSOLE_WIDTH)
                .frame(egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT))
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let _actions = console.ui(ui);
                        console.apply_requests();
                    });
                });
        });
        textures.append(std::mem::take(&mut out.textures_delta));
        output = Some(out);
    }
    let output = output.expect("four passes ran");
    (
        ctx.tessellate(output.shapes, output.pixels_per_point),
        textures,
    )
}

/// The window-sized target the cases draw into.
struct Target {
    view: wgpu::TextureView,
}

impl Target {
    fn new(device: &wgpu::Device) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: WINDOW[0],
                height: WINDOW[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        Self {
            view: texture.create_view(&Default::default()),
        }
    }

    /// One render pass (cleared) drawn by `draw`, submitted and waited for.
    fn pass(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draw: impl FnOnce(&mut wgpu::RenderPass<'static>),
    ) {
        let mut encoder = device.create_command_encoder(&Default::default());
        self.record(&mut encoder, draw);
        queue.submit([encoder.finish()]);
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// egui-wgpu's paint of `primitives`, as eframe does it, submitted and waited for.
    fn egui_pass(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &mut egui_wgpu::Renderer,
        primitives: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let mut encoder = device.create_command_encoder(&Default::default());
        let buffers = renderer.update_buffers(device, queue, &mut encoder, primitives, screen);
        self.record(&mut encoder, |pass| {
            renderer.render(pass, primitives, screen);
        });
        queue.submit(buffers.into_iter().chain([encoder.finish()]));
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
    }

    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: impl FnOnce(&mut wgpu::RenderPass<'static>),
    ) {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui paint cost"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.view,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        draw(&mut pass.forget_lifetime());
    }
}

/// One quad over the console's area in egui-wgpu's vertex layout, its uniforms and a white
/// texture the size of egui's font atlas: egui's pipeline rebuilt around a given shader.
struct QuadLayer {
    layout: wgpu::PipelineLayout,
    groups: [wgpu::BindGroup; 2],
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
}

impl QuadLayer {
    fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let locals_layout = bind_group_layout(device, &[uniform_entry(0)]);
        let texture_layout = bind_group_layout(
            device,
            &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                uniform_entry(2),
            ],
        );
        let buffer = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let [right, bottom] = WINDOW.map(|side| side as f32);
        // Locals: the screen's size in points, dithering on, predictable filtering off (eframe's).
        let locals = buffer(
            "locals",
            bytemuck::cast_slice(&[right.to_bits(), bottom.to_bits(), 1, 0]),
            wgpu::BufferUsages::UNIFORM,
        );
        let flags = buffer(
            "texture flags",
            bytemuck::cast_slice(&[0u32; 4]),
            wgpu::BufferUsages::UNIFORM,
        );
        let (width, height) = (2048, 256);
        let texture = device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("atlas"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &vec![255; (width * height * 4) as usize],
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let view = texture.create_view(&Default::default());
        let groups = [
            bind_group(device, &locals_layout, &[locals.as_entire_binding()]),
            bind_group(
                device,
                &texture_layout,
                &[
                    wgpu::BindingResource::TextureView(&view),
                    wgpu::BindingResource::Sampler(&sampler),
                    flags.as_entire_binding(),
                ],
            ),
        ];
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("egui layout"),
            bind_group_layouts: &[Some(&locals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        // The console's area, at epaint's white texel, in the console's panel colour.
        let (u, v) = (0.5 / width as f32, 0.5 / height as f32);
        let left = right - CONSOLE_WIDTH;
        let corners = [(left, 0.0), (right, 0.0), (right, bottom), (left, bottom)];
        let vertices: Vec<u32> = corners
            .iter()
            .flat_map(|&(x, y): &(f32, f32)| {
                [
                    x.to_bits(),
                    y.to_bits(),
                    u.to_bits(),
                    v.to_bits(),
                    0xFF1B_1B1B,
                ]
            })
            .collect();
        Self {
            layout,
            groups,
            vertices: buffer(
                "quad",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffer(
                "quad indices",
                bytemuck::cast_slice(&[0u32, 1, 2, 0, 2, 3]),
                wgpu::BufferUsages::INDEX,
            ),
        }
    }

    /// egui-wgpu's pipeline (`Renderer::new`'s, for a non-sRGB target) over `source`.
    fn pipeline(&self, device: &wgpu::Device, source: &str) -> wgpu::RenderPipeline {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("egui shader"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let premultiplied = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("egui pipeline"),
            layout: Some(&self.layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 5 * 4,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Uint32],
                })],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main_gamma_framebuffer"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: FORMAT,
                    blend: Some(premultiplied),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    /// Ten layers of the quad.
    fn draw(&self, pass: &mut wgpu::RenderPass<'static>, pipeline: &wgpu::RenderPipeline) {
        pass.set_pipeline(pipeline);
        for (index, group) in (0u32..).zip(&self.groups) {
            pass.set_bind_group(index, group, &[]);
        }
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for _ in 0..10 {
            pass.draw_indexed(0..6, 0, 0..1);
        }
    }
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn bind_group_layout(
    device: &wgpu::Device,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries,
    })
}

fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource<'_>],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = (0u32..)
        .zip(resources)
        .map(|(binding, resource)| wgpu::BindGroupEntry {
            binding,
            resource: resource.clone(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &entries,
    })
}
