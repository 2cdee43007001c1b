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
    /// [`Self::submit_then`] is read back and dropped first.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        size: [u32; 2],
    ) -> Result<image::RgbaImage, RenderError> {
        self.finish_then(|_| ())?;
        self.submit_then(scene, camera, size, |_| ())?;
        self.finish_then(|pixels| pixels.to_image())?
            .ok_or_else(|| RenderError::Readback("no frame in flight".into()))?
            .ok_or_else(|| RenderError::Readback("short image".into()))
    }

    /// Submits `scene` at `size` for rendering, then reads back the frame submitted before it
    /// while this one renders (two read-back buffers in turn) and gives its pixels to `read`
    /// where they lie, in the mapped buffer: a replay encodes them from there, no copy
    /// ([`Self::finish_then`] gives the last frame). A CPU rasteriser renders on its own threads
    /// meanwhile: the frames overlap. `None` when no frame was in flight.
    pub fn submit_then<R>(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        size: [u32; 2],
        read: impl FnOnce(FramePixels<'_>) -> R,
    ) -> Result<Option<R>, RenderError> {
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
        previous.map(|f| self.read_back(f, read)).transpose()
    }

    /// The frame still in flight, read back and given to `read` (`None` when there is none).
    pub fn finish_then<R>(
        &mut self,
        read: impl FnOnce(FramePixels<'_>) -> R,
    ) -> Result<Option<R>, RenderError> {
        self.in_flight
            .take()
            .map(|f| self.read_back(f, read))
            .transpose()
    }

    /// Waits for `frame`'s submission (not the later ones) and gives its pixels to `read` in the
    /// mapped buffer, unmapped after.
    fn read_back<R>(
        &self,
        frame: InFlight,
        read: impl FnOnce(FramePixels<'_>) -> R,
    ) -> Result<R, RenderError> {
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
        let mapped = buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| err(e.to_string()))?;
        let stride = frame.padded as usize;
        let needed = stride * (h as usize - 1) + w as usize * 4;
        let result = match mapped.get(..needed) {
            Some(data) => Ok(read(FramePixels {
                data,
                size: frame.size,
                stride,
            })),
            None => Err(err(format!(
                "the read-back buffer holds {} bytes, the frame needs {needed}",
                mapped.len()
            ))),
        };
        drop(mapped);
        buffer.unmap();
        result
    }
}

/// A frame's pixels as read back (sRGB RGBA8), where they lie in the mapped read-back buffer:
/// each row's `4 × width` bytes `stride` bytes after the row before (a row is padded to a
/// multiple of 256 bytes there).
pub struct FramePixels<'a> {
    data: &'a [u8],
    size: [u32; 2],
    stride: usize,
}

impl<'a> FramePixels<'a> {
    /// Width and height, pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The rows packed end to end as one slice, where the buffer holds them so (no padding: a
    /// width whose row of 4 × width bytes is a multiple of 256, as 1280 and 1920 are); `None`
    /// otherwise.
    pub fn packed(&self) -> Option<&'a [u8]> {
        let [w, h] = self.size;
        (self.stride == w as usize * 4).then(|| self.data.get(..self.stride * h as usize))?
    }

    /// The rows, top first, each `4 × width` bytes.
    pub fn rows(&self) -> impl Iterator<Item = &'a [u8]> + use<'a> {
        let row = self.size[0] as usize * 4;
        let data: &'a [u8] = self.data;
        data.chunks(self.stride)
            .take(self.size[1] as usize)
            .map(move |r| r.get(..row).unwrap_or(r))
    }

    /// The rows packed into `out` (cleared first; its capacity kept from frame to frame).
    pub fn pack_into(&self, out: &mut Vec<u8>) {
        out.clear();
        for row in self.rows() {
            out.extend_from_slice(row);
        }
    }

    /// A copy as an image (`None` were the rows short of the size).
    pub fn to_image(&self) -> Option<image::RgbaImage> {
        let mut pixels = Vec::with_capacity(self.size[0] as usize * 4 * self.size[1] as usize);
        self.pack_into(&mut pixels);
        let [w, h] = self.size;
        image::RgbaImage::from_raw(w, h, pixels)
    }
}
