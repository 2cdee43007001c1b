//! Headless rendering: the scene renderer on whatever adapter the machine has (lavapipe on a
//! machine without a GPU), its frames read back to pixels.

use super::*;

/// A frame submitted, its copy into a read-back buffer on its way.
struct InFlight {
    /// Which read-back buffer.
    slot: usize,
    submission: wgpu::SubmissionIndex,
    size: [u32; 2],
    /// Bytes per row in the buffer (aligned).
    padded: u32,
    /// The buffer's mapping, once done.
    mapped: std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// A headless device with a [`SceneRenderer`]: renders scenes to pixels (replay, tests).
pub struct OffscreenRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: SceneRenderer,
    /// The two read-back buffers (a frame in flight in one while the other is read), kept while
    /// the size stays (a new one per frame costs its zeroing).
    readback: [Option<(wgpu::Buffer, [u32; 2])>; 2],
    /// The frame submitted and not yet read back.
    in_flight: Option<InFlight>,
    /// The adapter's name (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub adapter_name: String,
    /// Whether the adapter is a CPU rasteriser (lavapipe, llvmpipe, WARP).
    pub on_cpu: bool,
}

impl OffscreenRenderer {
    /// Finds an adapter (a GPU, or lavapipe/llvmpipe) and builds the renderer at the quality
    /// that suits it ([`RenderQuality::Auto`]).
    pub fn new() -> Result<Self, RenderError> {
        Self::with_quality(RenderQuality::Auto)
    }

    /// Finds an adapter and builds the renderer at `quality` (`Auto`: by the adapter's kind).
    pub fn with_quality(quality: RenderQuality) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN | wgpu::Backends::GL,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::default(),
            force_fallback_adapter: false,
            compatible_surface: None,
            ..wgpu::RequestAdapterOptions::default()
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let adapter_name = info.name;
        let on_cpu = info.device_type == wgpu::DeviceType::Cpu;
        let quality = quality.resolve(info.device_type);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("offscreen"),
            required_limits: wgpu::Limits::downlevel_defaults(),
            ..wgpu::DeviceDescriptor::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        let renderer = SceneRenderer::new(&adapter, &device, quality);
        Ok(Self {
            device,
            queue,
            renderer,
            readback: [None, None],
            in_flight: None,
            adapter_name,
            on_cpu,
        })
    }

    /// The quality it draws with (resolved: full or fast).
    pub fn quality(&self) -> RenderQuality {
        self.renderer.quality()
    }

    /// Renders `scene` at `size` and returns the image (sRGB RGBA8). A frame still in flight from
    /// [`Self::submit`] is read back and dropped first.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        size: [u32; 2],
    ) -> Result<image::RgbaImage, RenderError> {
        self.finish()?;
        self.submit(scene, camera, size)?;
        self.finish()?
            .ok_or_else(|| RenderError::Readback("no frame in flight".into()))
    }

    /// Submits `scene` at `size` for rendering and returns the frame submitted before it, read
    /// back while this one renders (two read-back buffers in turn; [`Self::finish`] gives the
    /// last). A CPU rasteriser renders on its own threads meanwhile: the replay's frames overlap.
    pub fn submit(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        size: [u32; 2],
    ) -> Result<Option<image::RgbaImage>, RenderError> {
        let [w, h] = size;
        if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
            return Err(RenderError::Size(w, h));
        }
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen"),
            });
        self.renderer
            .render(&self.device, &self.queue, &mut encoder, scene, camera, size);
        let padded = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        // The buffer the frame in flight does not use.
        let slot = self.in_flight.as_ref().map_or(0, |f| 1 - f.slot);
        if self.readback[slot].as_ref().is_none_or(|(_, s)| *s != size) {
            let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: u64::from(padded) * u64::from(h),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            self.readback[slot] = Some((buffer, size));
        }
        let Some((buffer, _)) = &self.readback[slot] else {
            return Err(RenderError::Readback("no read-back buffer".into()));
        };
        let texture = self
            .renderer
            .color_texture()
            .ok_or_else(|| RenderError::Readback("no target".into()))?;
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        let submission = self.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let previous = self.in_flight.replace(InFlight {
            slot,
            submission,
            size,
            padded,
            mapped: rx,
        });
        previous.map(|f| self.read_back(f)).transpose()
    }

    /// The frame still in flight, read back (`None` when there is none).
    pub fn finish(&mut self) -> Result<Option<image::RgbaImage>, RenderError> {
        self.in_flight.take().map(|f| self.read_back(f)).transpose()
    }

    /// Waits for `frame`'s submission (not the later ones) and copies its pixels out.
    fn read_back(&self, frame: InFlight) -> Result<image::RgbaImage, RenderError> {
        let err = |e: String| RenderError::Readback(e);
        let Some((buffer, _)) = &self.readback[frame.slot] else {
            return Err(err("no read-back buffer".into()));
        };
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.submission),
                timeout: None,
            })
            .map_err(|e| err(e.to_string()))?;
        frame
            .mapped
            .recv()
            .map_err(|e| err(e.to_string()))?
            .map_err(|e| err(e.to_string()))?;
        let [w, h] = frame.size;
        let slice = buffer.slice(..);
        let mapped = slice.get_mapped_range().map_err(|e| err(e.to_string()))?;
        let mut pixels = Vec::with_capacity((w * h * 4) as usize);
        for row in mapped.chunks(frame.padded as usize).take(h as usize) {
            pixels.extend_from_slice(row.get(..(w * 4) as usize).unwrap_or(row));
        }
        drop(mapped);
        buffer.unmap();
        image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| err("short image".into()))
    }
}
