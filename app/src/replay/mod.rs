//! Replaying a session: frames rendered offscreen with the app's own renderer, a contact sheet,
//! and verification that the game and its haptic world reproduce the recorded scenes and proxy
//! commands bit for bit.
//!
//! May use: `live` (the same game and haptic core as the session), `recording`, `render`,
//! `patient` (the arm and the decoration the window drew).

use crate::live::game::{Game, proxy_command};
use crate::live::haptic::{AssistanceLatch, HapticCommand, HapticCore};
use crate::patient::decoration::{DecorationState, SceneDecoration};
use crate::recording::reader::{ReadError, Recording};
use crate::render::{Camera, OffscreenRenderer, RenderError, RenderQuality};
use rehab_device::protocol::{AssistanceMsg, DeviceStateMsg, ProxyCommandMsg, encode_cdr};
use rehab_games::scene::{CameraPreset, Scene};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Errors replaying.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Reading the recording failed.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Writing frames failed.
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: PathBuf,
        /// Cause.
        message: String,
    },
}

/// Options of frame rendering.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    /// Frames per second.
    pub fps: f64,
    /// Size, pixels.
    pub size: [u32; 2],
    /// From, s.
    pub from: f64,
    /// To, s (`None`: the end).
    pub to: Option<f64>,
    /// Camera (`None`: the game's).
    pub view: Option<CameraPreset>,
    /// Rendering quality (`Auto`: by the adapter).
    pub quality: RenderQuality,
    /// How many renderers draw frames at once, each with its own device (`None`: two on a CPU
    /// rasteriser, one on a GPU; at most [`MAX_RENDERERS`]).
    pub renderers: Option<usize>,
}

/// Renders frames to `out/frame_NNNNN.png` and `out/contact_sheet.png`; returns the frame count.
/// `progress` is called with (done, total).
///
/// The frames are drawn by [`RenderOptions::renderers`] renderers at once, each with its own
/// device on its own thread (frame k by renderer k mod n), and encoded as PNG on a writer thread.
/// On a CPU rasteriser two devices fill the cores that one leaves idle: lavapipe runs a device's
/// copies and its draws' setup on that device's one queue thread while its rasteriser threads
/// wait, and the other device's frame is rasterised meanwhile (BENCHMARKS.md, issue 22).
pub fn render_frames(
    recording: &Recording,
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
    let frame_path = |k: usize| out.join(format!("frame_{k:05}.png"));
    let stopped = |what: &str, e: std::io::Error| ReplayError::Output {
        path: out.to_owned(),
        message: format!("starting the {what}: {e}"),
    };
    let sheet = std::thread::scope(|s| -> Result<ContactSheet, ReplayError> {
        // PNG encoding on a writer thread while the next frames render (a bounded hand-over of
        // two frames, so memory stays flat).
        let (to_writer, from_renderers) = std::sync::mpsc::sync_channel::<Frame>(2);
        let writer = std::thread::Builder::new()
            .name("png writer".into())
            .spawn_scoped(s, move || -> Result<ContactSheet, ReplayError> {
                let mut sheet = ContactSheet::new(total, options.size);
                for (k, image) in from_renderers {
                    sheet.offer(k, &image);
                    write_png(&frame_path(k), &image)?;
                }
                Ok(sheet)
            })
            .map_err(|e| stopped("PNG writer", e))?;
        let mut feeds = Vec::new();
        let mut workers = Vec::new();
        for (i, renderer) in renderers.into_iter().enumerate() {
            let (feed, frames) = std::sync::mpsc::sync_channel(1);
            let to_writer = to_writer.clone();
            let size = options.size;
            let worker = std::thread::Builder::new()
                .name(format!("replay renderer {i}"))
                .spawn_scoped(s, move || {
                    render_worker(renderer, size, &frames, &to_writer)
                })
                .map_err(|e| stopped("renderer", e))?;
            feeds.push(feed);
            workers.push(worker);
        }
        drop(to_writer);
        for k in 0..total {
            let t = options.from + k as f64 / options.fps;
            let mut scene = scenes.at((t * 1e9) as u64);
            let preset = options.view.unwrap_or(scene.camera);
            if !scene.items.is_empty() {
                scene = scene.with_room(preset);
            }
            let camera = Camera::for_scene(preset, &scene);
            // A renderer stops only on an error (its own, or the writer's): said below.
            let Some(feed) = feeds.get(k % feeds.len()) else {
                break;
            };
            if feed.send((k, scene, camera)).is_err() {
                break;
            }
            progress(k + 1, total);
        }
        drop(feeds);
        let panicked = |what: &str| ReplayError::Output {
            path: out.to_owned(),
            message: format!("the {what} panicked"),
        };
        let rendered: Vec<Result<(), ReplayError>> = workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|_| Err(panicked("renderer"))))
            .collect();
        // The writer's error first: a renderer stops when the writer has.
        let sheet = writer
            .join()
            .unwrap_or_else(|_| Err(panicked("PNG writer")))?;
        rendered.into_iter().collect::<Result<(), ReplayError>>()?;
        Ok(sheet)
    })?;
    sheet.write(&out.join("contact_sheet.png"))?;
    Ok(total)
}

/// The most renderers a replay runs at once (`--renderers`).
pub const MAX_RENDERERS: usize = 8;

/// A frame's number and its pixels, on their way to the PNG writer.
type Frame = (usize, image::RgbaImage);

/// One renderer's frames: each submitted while the one before it is read back and handed to the
/// writer. Ends when the frames do, or the writer stopped.
fn render_worker(
    mut renderer: OffscreenRenderer,
    size: [u32; 2],
    frames: &std::sync::mpsc::Receiver<(usize, Scene, Camera)>,
    to_writer: &std::sync::mpsc::SyncSender<Frame>,
) -> Result<(), ReplayError> {
    let mut in_flight = None;
    for (k, scene, camera) in frames {
        let previous = in_flight.replace(k);
        if let (Some(image), Some(previous)) = (renderer.submit(&scene, &camera, size)?, previous)
            && to_writer.send((previous, image)).is_err()
        {
            return Ok(());
        }
    }
    if let (Some(image), Some(last)) = (renderer.finish()?, in_flight) {
        // The writer gone: its own error says why.
        let _ = to_writer.send((last, image));
    }
    Ok(())
}

/// The scene the window showed at a time of the recording: the recorded game scene decorated
/// from the device's state then (the arm, the force arrow, a wire-driven robot's wires), read
/// forward frame by frame (what [`render_frames`] draws, before the room).
pub struct ReplayedScenes<'a> {
    recording: &'a Recording,
    /// The reconstructed arm (a recording that has one).
    arm: Option<crate::patient::arm::PlacedArm>,
    decoration: SceneDecoration,
    current: Option<Scene>,
    /// The next scene, the arm joints and the state in use.
    cursors: (usize, usize, usize),
}

impl<'a> ReplayedScenes<'a> {
    /// Reads `recording`'s scenes from its start.
    pub fn new(recording: &'a Recording) -> Self {
        let arm = (!recording.arm_joints.is_empty())
            .then(|| {
                let geometry = recording.arm_geometry();
                crate::patient::arm::PlacedArm::new(&geometry).ok()
            })
            .flatten();
        Self {
            recording,
            arm,
            decoration: SceneDecoration::for_profile(recording.profile.as_ref()),
            current: None,
            cursors: (0, 0, 0),
        }
    }

    /// The scene at log time `ns`, ns (not before the last call's: the reading goes forward).
    pub fn at(&mut self, ns: u64) -> Scene {
        let r = self.recording;
        let (scene_cursor, arm_cursor, state_cursor) = &mut self.cursors;
        while let Some((t, bytes)) = r.scenes.get(*scene_cursor)
            && *t <= ns
        {
            self.current = serde_json::from_slice(bytes).ok();
            *scene_cursor += 1;
        }
        latest(arm_cursor, &r.arm_joints, ns);
        latest(state_cursor, &r.states, ns);
        let scene = self.current.clone().unwrap_or_default();
        if scene.items.is_empty() {
            return scene;
        }
        let s = r.states.get(*state_cursor).map(|(_, s)| s);
        let state = DecorationState {
            hand: s.map_or([0.0; 3], |s| s.xyz(&s.position)),
            rendered_force: s.map_or([0.0; 3], |s| s.xyz(&s.rendered_force)),
            motor_force: s.map_or([0.0; 3], |s| s.xyz(&s.motor_force)),
            arm: self
                .arm
                .as_ref()
                .zip(r.arm_joints.get(*arm_cursor))
                .map(|(a, (_, j))| a.segments_of(&j.joints)),
        };
        self.decoration.decorate(scene, &state, true)
    }
}

/// Moves `cursor` forward to the last of `samples` (in time order) logged at or before `ns`.
fn latest<T>(cursor: &mut usize, samples: &[(u64, T)], ns: u64) {
    while samples.get(*cursor + 1).is_some_and(|(t, _)| *t <= ns) {
        *cursor += 1;
    }
}

/// Writes a frame as PNG with fast compression and the Sub filter: replays favour speed; the
/// files come out about a fifth larger than with the defaults (BENCHMARKS.md).
fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), ReplayError> {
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
    .write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )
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

/// The contact sheet: a 4 × 4 grid of evenly spaced frames, each a quarter size, gathered by the
/// PNG writer as the frames pass it, not decoded back from their files after the last frame, and
/// written as the frames are ([`write_png`]) (BENCHMARKS.md, issue 22).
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
    fn offer(&mut self, k: usize, frame: &image::RgbaImage) {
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
        write_png(path, &sheet)
    }
}

/// Outcome of a verification.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// Ticks re-run.
    pub ticks: usize,
    /// Proxy commands compared.
    pub proxies: usize,
    /// Assistance commands compared.
    pub assistances: usize,
    /// Scenes compared.
    pub scenes: usize,
    /// Why the scenes were not compared (a recording of an older scene version: the games draw
    /// differently now, the haptics are still compared), if they were not.
    pub scenes_not_compared: Option<String>,
    /// The first divergence, if any.
    pub divergence: Option<String>,
}

/// Compares the next recorded message of a channel with the re-run's bytes.
fn compare_next<'a>(
    recorded: &mut std::iter::Peekable<impl Iterator<Item = &'a (u64, Vec<u8>)>>,
    what: &str,
    tick: u64,
    t: u64,
    expected: &[u8],
) -> Result<(), String> {
    // `what` comes with its article ("a proxy command"); the divergence names it "the …".
    let the = what.split_once(' ').map_or(what, |(_, rest)| rest);
    match recorded.next() {
        Some((rt, bytes)) if *rt == t && bytes.as_slice() == expected => Ok(()),
        Some((rt, bytes)) => Err(format!(
            "tick {tick} at {:.3} s: the {the} differs from the one recorded at {:.3} s \
             ({} recorded bytes, {} re-run bytes{})",
            t as f64 * 1e-9,
            *rt as f64 * 1e-9,
            bytes.len(),
            expected.len(),
            bytes
                .iter()
                .zip(expected)
                .position(|(a, b)| a != b)
                .map_or(String::new(), |i| format!(", first differing byte {i}"))
        )),
        None => Err(format!(
            "tick {tick} at {:.3} s: the re-run sends {what} the recording does not have",
            t as f64 * 1e-9
        )),
    }
}

/// Re-runs the game and its haptic world from the recorded device states, tick by tick, applying
/// the recorded commands (pause, resume, …) at their ticks, and compares the proxy commands, the
/// assistance commands and the scenes with the recorded ones, bit for bit.
pub fn verify(recording: &Recording) -> Result<Verification, String> {
    if let Some(corrupt) = &recording.corrupt {
        return Err(format!("cannot verify a corrupt recording: {corrupt}"));
    }
    if recording.ticks.is_empty() {
        return Err("the recording has no haptic ticks: nothing to verify".into());
    }
    let exercise = recording
        .exercise
        .as_ref()
        .ok_or("the recording has no exercise configuration")?;
    let new_game =
        || -> Result<Box<dyn Game>, String> { exercise.start().map_err(|e| e.to_string()) };
    let mut core = HapticCore::default();
    if recording.controls.is_empty() {
        // Recordings from before commands were recorded: auto-play from the first tick.
        core.apply(HapticCommand::AutoPlay(true));
        core.apply(HapticCommand::Start(new_game()?));
    }
    let states: HashMap<u64, DeviceStateMsg> = recording
        .states
        .iter()
        .map(|(_, s)| (s.sequence, *s))
        .collect();
    let mut controls = recording.controls.iter().peekable();
    let mut proxies = recording.proxies.iter().peekable();
    let mut assistances = recording.assistances.iter().peekable();
    let mut scenes = recording.scenes.iter().peekable();
    // Files of format 2 on sent the commands on the protocol's grids; older ones as computed.
    let format = recording.header.as_ref().map_or(1, |h| h.format_version);
    let mut latch = if format >= 2 {
        AssistanceLatch::default()
    } else {
        AssistanceLatch::unrounded()
    };
    // The commands are compared as the recording's protocol version wrote them (a file of an
    // older version verifies under a newer app: only the version field differs).
    let version = recording
        .states
        .first()
        .map_or(rehab_device::protocol::PROTOCOL_VERSION, |(_, s)| s.version);
    let recorded_scenes = recording.header.as_ref().map_or(1, |h| h.scene_version);
    let scenes_not_compared = (recorded_scenes != rehab_games::scene::SCENE_VERSION).then(|| {
        format!(
            "recorded with scene version {recorded_scenes}, this build draws version {}",
            rehab_games::scene::SCENE_VERSION
        )
    });
    let compare_scenes = scenes_not_compared.is_none();
    let mut result = Verification {
        ticks: 0,
        proxies: 0,
        assistances: 0,
        scenes: 0,
        scenes_not_compared,
        divergence: None,
    };
    let dt = 1.0 / crate::live::haptic::HAPTIC_RATE_HZ;
    // A cut file can end between a tick and the messages it sent: the last tick is not checked.
    let ticks = match recording.truncated {
        Some(_) => &recording.ticks[..recording.ticks.len().saturating_sub(1)],
        None => &recording.ticks[..],
    };
    for &(t, tick, seq) in ticks {
        while let Some((_, command, value)) = controls.next_if(|c| c.0 <= t) {
            core.apply(match command.as_str() {
                "start" => HapticCommand::Start(new_game()?),
                "pause" => HapticCommand::Pause(true),
                "resume" => HapticCommand::Pause(false),
                "stop" => HapticCommand::Stop,
                "auto_play" => HapticCommand::AutoPlay(*value),
                "mark_via_point" => HapticCommand::MarkViaPoint,
                "finish_teaching" => HapticCommand::FinishTeaching,
                other => return Err(format!("unknown recorded command {other:?}")),
            });
        }
        let state = if seq == 0 { None } else { states.get(&seq) };
        if seq != 0 && state.is_none() {
            result.divergence = Some(format!("tick {tick}: state {seq} is not in the recording"));
            break;
        }
        let out = core.tick(state, dt);
        result.ticks += 1;
        core.take_events().for_each(drop);
        if let Some(p) = proxy_command(&out.output, tick) {
            let expected = encode_cdr(&ProxyCommandMsg {
                version,
                ..ProxyCommandMsg::from_command(&p)
            });
            if let Err(d) = compare_next(&mut proxies, "a proxy command", tick, t, &expected) {
                result.divergence = Some(d);
                break;
            }
            result.proxies += 1;
        }
        if let Some(a) = latch.message(out.output.assistance.as_ref(), tick) {
            let expected = encode_cdr(&AssistanceMsg { version, ..a });
            if let Err(d) = compare_next(
                &mut assistances,
                "an assistance command",
                tick,
                t,
                &expected,
            ) {
                result.divergence = Some(d);
                break;
            }
            result.assistances += 1;
        }
        if compare_scenes && scenes.peek().is_some_and(|s| s.0 == t) {
            let expected = serde_json::to_vec(core.snapshot().scene.as_ref()).unwrap_or_default();
            if let Err(d) = compare_next(&mut scenes, "a scene", tick, t, &expected) {
                result.divergence = Some(d);
                break;
            }
            result.scenes += 1;
        }
    }
    if result.divergence.is_none() {
        let left = |n: usize, all: usize, what: &str| {
            (n < all).then(|| format!("{} recorded {what} were never re-run", all - n))
        };
        // A truncated file can cut between a tick and its messages; an intact one cannot.
        if recording.truncated.is_none() {
            result.divergence = left(result.proxies, recording.proxies.len(), "proxy commands")
                .or_else(|| {
                    left(
                        result.assistances,
                        recording.assistances.len(),
                        "assistance commands",
                    )
                });
        }
    }
    Ok(result)
}
