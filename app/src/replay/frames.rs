//! A replay's frames: rendered offscreen by one or more renderers at once, each frame encoded as
//! PNG straight from its read-back buffer, and a contact sheet of 16 of them.

use super::{RenderOptions, ReplayError, ReplayedScenes};
use crate::render::{Camera, FramePixels, OffscreenRenderer, RenderQuality};
use rehab_games::scene::{CameraPreset, Scene};
use std::path::Path;

/// Renders frames to `out/frame_NNNNN.png` and `out/contact_sheet.png`; returns the frame count.
/// `progress` is called with (done, total).
///
/// The frames are drawn by [`RenderOptions::renderers`] renderers at once, each with its own
/// device on its own thread (frame k by renderer k mod n). On a CPU rasteriser two devices fill
/// the cores that one leaves idle: lavapipe runs a device's copies and its draws' setup on that
/// device's one queue thread while its rasteriser threads wait, and the other device's frame is
/// rasterised meanwhile. Each renderer's thread encodes its frames as PNG from the mapped
/// read-back buffer while its next frame renders: no copy of the pixels, no buffer a frame to
/// allocate, and as many encoders as renderers (BENCHMARKS.md, issue 22).
pub fn render_frames(
    recording: &super::Recording,
    out: &Path,
    options: &RenderOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<usize, ReplayError> {
    std::fs::create_dir_all(out).map_err(|e| ReplayError::Output {
        path: out.to_owned(),
        message: e.to_string(),
    })?;
    let first = OffscreenRenderer::with_quality(options.quality)?;
    let count = options
        .renderers
        .unwrap_or(if first.on_cpu { 2 } else { 1 })
        .clamp(1, MAX_RENDERERS);
    let mut renderers = vec![first];
    for _ in 1..count {
        renderers.push(OffscreenRenderer::with_quality(options.quality)?);
    }
    let end = options.to.unwrap_or_else(|| recording.duration());
    let total = (((end - options.from) * options.fps).floor().max(0.0) as usize) + 1;
    let mut scenes = ReplayedScenes::new(recording);
    let sheet = std::thread::scope(|s| -> Result<ContactSheet, ReplayError> {
        let mut feeds = Vec::new();
        let mut workers = Vec::new();
        for (i, renderer) in renderers.into_iter().enumerate() {
            // A hand-over of one scene: memory stays flat.
            let (feed, frames) = std::sync::mpsc::sync_channel(1);
            let mut writer = FrameWriter::new(out, total, options.size);
            let size = options.size;
            let worker = std::thread::Builder::new()
                .name(format!("replay renderer {i}"))
                .spawn_scoped(s, move || {
                    render_worker(renderer, size, &frames, &mut writer).map(|()| writer.sheet)
                })
                .map_err(|e| ReplayError::Output {
                    path: out.to_owned(),
                    message: format!("starting a renderer: {e}"),
                })?;
            feeds.push(feed);
            workers.push(worker);
        }
        for k in 0..total {
            let t = options.from + k as f64 / options.fps;
            let mut scene = scenes.at((t * 1e9) as u64);
            let preset = options.view.unwrap_or(scene.camera);
            if !scene.items.is_empty() {
                scene = scene.with_room(preset);
            }
            let camera = Camera::for_scene(preset, &scene);
            // A renderer stops only on an error, its own: said below.
            let Some(feed) = feeds.get(k % feeds.len()) else {
                break;
            };
            if feed.send((k, scene, camera)).is_err() {
                break;
            }
            progress(k + 1, total);
        }
        drop(feeds);
        let mut sheet = ContactSheet::new(total, options.size);
        let mut failure = None;
        for worker in workers {
            match worker.join() {
                Ok(Ok(part)) => sheet.merge(part),
                Ok(Err(e)) => failure = failure.or(Some(e)),
                Err(_) => {
                    failure = failure.or(Some(ReplayError::Output {
                        path: out.to_owned(),
                        message: "a renderer panicked".into(),
                    }))
                }
            }
        }
        failure.map_or(Ok(sheet), Err)
    })?;
    sheet.write(&out.join("contact_sheet.png"))?;
    Ok(total)
}

/// The most renderers a replay runs at once (`--renderers`).
pub const MAX_RENDERERS: usize = 8;

/// One renderer's frames: each submitted while the one before it is read back and written. Ends
/// when the frames do, or on the first error (rendering or writing).
fn render_worker(
    mut renderer: OffscreenRenderer,
    size: [u32; 2],
    frames: &std::sync::mpsc::Receiver<(usize, Scene, Camera)>,
    writer: &mut FrameWriter<'_>,
) -> Result<(), ReplayError> {
    let mut in_flight = None;
    for (k, scene, camera) in frames {
        let previous = in_flight.replace(k);
        let written = renderer.submit_then(&scene, &camera, size, |pixels| {
            previous.map(|p| writer.write(p, &pixels))
        })?;
        written.flatten().transpose()?;
    }
    if let Some(last) = in_flight {
        renderer
            .finish_then(|pixels| writer.write(last, &pixels))?
            .transpose()?;
    }
    Ok(())
}

/// A renderer's output: its frames' PNG files and its part of the contact sheet.
struct FrameWriter<'a> {
    out: &'a Path,
    sheet: ContactSheet,
    /// A frame's rows packed, where the read-back buffer pads them (kept from frame to frame).
    packed: Vec<u8>,
}

impl<'a> FrameWriter<'a> {
    fn new(out: &'a Path, total: usize, size: [u32; 2]) -> Self {
        Self {
            out,
            sheet: ContactSheet::new(total, size),
            packed: Vec::new(),
        }
    }

    /// Writes frame `k` to `out/frame_NNNNN.png` and offers it to the sheet.
    fn write(&mut self, k: usize, pixels: &FramePixels<'_>) -> Result<(), ReplayError> {
        let [w, h] = pixels.size();
        let data = match pixels.packed() {
            Some(data) => data,
            None => {
                pixels.pack_into(&mut self.packed);
                &self.packed
            }
        };
        let path = self.out.join(format!("frame_{k:05}.png"));
        let image = image::ImageBuffer::<image::Rgba<u8>, &[u8]>::from_raw(w, h, data).ok_or_else(
            || ReplayError::Output {
                path: path.clone(),
                message: format!("frame {k}: {} bytes for {w}x{h} pixels", data.len()),
            },
        )?;
        self.sheet.offer(k, &image);
        write_png(&path, data, [w, h])
    }
}

/// Writes RGBA8 `pixels` of `size` as PNG with fast compression and the Sub filter: replays
/// favour speed; the files come out about a fifth larger than with the defaults
/// (BENCHMARKS.md).
fn write_png(path: &Path, pixels: &[u8], size: [u32; 2]) -> Result<(), ReplayError> {
    use image::ImageEncoder;
    let err = |message: String| ReplayError::Output {
        path: path.to_owned(),
        message,
    };
    let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    image::codecs::png::PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(pixels, size[0], size[1], image::ExtendedColorType::Rgba8)
    .map_err(|e| err(e.to_string()))
}

/// The replay benchmark's baseline: clears and reads back `frames` frames of `size` with the same
/// renderer at the same quality (an empty scene: no drawing, no PNG); returns the seconds taken
/// and the quality it resolved to.
pub fn clear_and_read_back(
    frames: usize,
    size: [u32; 2],
    quality: RenderQuality,
) -> Result<(f64, RenderQuality), ReplayError> {
    let mut renderer = OffscreenRenderer::with_quality(quality)?;
    let scene = Scene::default();
    let camera = Camera::for_scene(CameraPreset::Top, &scene);
    let clock = rehab_device::timekeeping::MonotonicClock::new();
    for _ in 0..frames {
        let image = renderer.render(&scene, &camera, size)?;
        std::hint::black_box(image);
    }
    Ok((clock.now(), renderer.quality()))
}

/// The contact sheet: a 4 × 4 grid of evenly spaced frames, each a quarter size, gathered as the
/// frames are written, not decoded back from their files after the last frame, and written as
/// the frames are ([`write_png`]) (BENCHMARKS.md, issue 22). Each renderer gathers the frames it
/// draws; the parts are merged.
struct ContactSheet {
    /// The frames shown, in order (evenly spaced over `total`, the first and the last included).
    shown: Vec<usize>,
    /// Their thumbnails, as they come.
    thumbnails: Vec<Option<image::RgbaImage>>,
    /// A thumbnail's size, pixels.
    tile: [u32; 2],
}

impl ContactSheet {
    /// The sheet of `total` frames of `size` pixels.
    fn new(total: usize, size: [u32; 2]) -> Self {
        let n = total.min(16);
        let shown: Vec<usize> = (0..n)
            .map(|i| if n > 1 { i * (total - 1) / (n - 1) } else { 0 })
            .collect();
        Self {
            thumbnails: vec![None; shown.len()],
            shown,
            tile: [size[0] / 4, size[1] / 4],
        }
    }

    /// Keeps frame `k`'s thumbnail where the sheet shows it.
    fn offer<I>(&mut self, k: usize, frame: &I)
    where
        I: image::GenericImageView<Pixel = image::Rgba<u8>>,
    {
        let [tw, th] = self.tile;
        for (_, slot) in self
            .shown
            .iter()
            .zip(&mut self.thumbnails)
            .filter(|(s, _)| **s == k)
        {
            *slot = Some(image::imageops::thumbnail(frame, tw, th));
        }
    }

    /// Takes the thumbnails `part` has and this one has not (the same frames shown).
    fn merge(&mut self, part: ContactSheet) {
        for (mine, theirs) in self.thumbnails.iter_mut().zip(part.thumbnails) {
            if mine.is_none() {
                *mine = theirs;
            }
        }
    }

    /// Writes the sheet to `path` (nothing where there were no frames).
    fn write(&self, path: &Path) -> Result<(), ReplayError> {
        if self.shown.is_empty() {
            return Ok(());
        }
        let [tw, th] = self.tile;
        let mut sheet = image::RgbaImage::new(tw * 4, th * 4);
        let tiles = self.shown.iter().zip(&self.thumbnails).enumerate();
        for (i, (k, thumbnail)) in tiles {
            let Some(thumbnail) = thumbnail else {
                return Err(ReplayError::Output {
                    path: path.to_owned(),
                    message: format!("frame {k} never reached the contact sheet"),
                });
            };
            let (x, y) = ((i % 4) as u32 * tw, (i / 4) as u32 * th);
            image::imageops::overlay(&mut sheet, thumbnail, i64::from(x), i64::from(y));
        }
        write_png(path, sheet.as_raw(), [sheet.width(), sheet.height()])
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rehab_games::clock::{ClockConfig, ClockGame, HandState};

    /// A width whose rows the read-back buffer pads (202 px: 808 bytes in rows of 1024) and one
    /// it does not (320 px): the PNG the replay writes from the mapped buffer decodes to the
    /// image the renderer draws, and the sheet's part gets the frame it shows.
    #[test]
    fn a_frame_is_written_from_its_read_back_buffer_as_drawn_padded_or_not() {
        let mut game = ClockGame::new(ClockConfig::default()).unwrap();
        let hand = HandState::default();
        game.step(&hand, &mut Vec::new());
        let scene = game.scene(&hand);
        let camera = Camera::for_scene(CameraPreset::Top, &scene);
        let mut renderer = OffscreenRenderer::new().unwrap();
        let dir = std::env::temp_dir().join(format!("rehab-frame-writer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for size in [[202, 120], [320, 180]] {
            let drawn = renderer.render(&scene, &camera, size).unwrap();
            let mut writer = FrameWriter::new(&dir, 1, size);
            renderer.submit_then(&scene, &camera, size, |_| ()).unwrap();
            renderer
                .finish_then(|pixels| writer.write(0, &pixels))
                .unwrap()
                .unwrap()
                .unwrap();
            let written = image::open(dir.join("frame_00000.png")).unwrap();
            assert_eq!(written.to_rgba8(), drawn, "{size:?}");
            assert!(writer.sheet.thumbnails.iter().all(Option::is_some));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
