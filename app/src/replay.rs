//! Reading a session back: every channel of a recording (a truncated one up to its last complete
//! chunk, with the cut reported), frames rendered offscreen with the app's own renderer, a contact
//! sheet, and verification that the game and its haptic world reproduce the recorded scenes and
//! proxy commands bit for bit.

use crate::game::ActiveGame;
use crate::haptic::{HapticCommand, HapticCore};
use crate::recording::{SessionHeader, topic};
use crate::render::{Camera, OffscreenRenderer, RenderError};
use rehab_device::protocol::{DeviceStateMsg, ProxyCommandMsg, decode_cdr, encode_cdr};
use rehab_games::event::GameEvent;
use rehab_games::exercise::Exercise;
use rehab_games::scene::{CameraPreset, Scene};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Errors reading or replaying.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not an MCAP file, or not one of ours.
    #[error("{path}: {message}")]
    Foreign {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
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

/// A recording in memory.
#[derive(Debug, Default)]
pub struct Recording {
    /// The header.
    pub header: Option<SessionHeader>,
    /// The exercise.
    pub exercise: Option<Exercise>,
    /// State samples in order, with their log time (ns).
    pub states: Vec<(u64, DeviceStateMsg)>,
    /// Haptic ticks: (log time, tick, state sequence used).
    pub ticks: Vec<(u64, u64, u64)>,
    /// Proxy commands: (log time, CDR bytes).
    pub proxies: Vec<(u64, Vec<u8>)>,
    /// Scenes: (log time, JSON bytes).
    pub scenes: Vec<(u64, Vec<u8>)>,
    /// Game events.
    pub events: Vec<(u64, GameEvent)>,
    /// Messages read.
    pub messages: u64,
    /// Records the recorder reported lost.
    pub lost: u64,
    /// Where the file was cut, if it was: (messages read before, why).
    pub truncated: Option<String>,
}

impl Recording {
    /// Reads a recording; a truncated file yields everything before the cut.
    pub fn read(path: &Path) -> Result<Self, ReplayError> {
        let bytes = std::fs::read(path).map_err(|source| ReplayError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses bytes (`path` names them in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, ReplayError> {
        let foreign = |message: String| ReplayError::Foreign {
            path: path.to_owned(),
            message,
        };
        if bytes.len() < 8 || &bytes[..8] != b"\x89MCAP0\r\n" {
            return Err(foreign(
                "not an MCAP file (no MCAP magic at the start)".into(),
            ));
        }
        let stream = mcap::MessageStream::new_with_options(
            bytes,
            mcap::read::Options::IgnoreEndMagic.into(),
        )
        .map_err(|e| foreign(format!("unreadable MCAP: {e}")))?;
        let mut r = Recording::default();
        for message in stream {
            let m = match message {
                Ok(m) => m,
                Err(e) => {
                    r.truncated = Some(format!(
                        "the file ends early (cut after {} messages): {e}",
                        r.messages
                    ));
                    break;
                }
            };
            r.messages += 1;
            let t = m.log_time;
            let data = m.data.as_ref();
            match m.channel.topic.as_str() {
                topic::STATE => {
                    if let Ok(s) = decode_cdr::<DeviceStateMsg>(data, "state") {
                        r.states.push((t, s));
                    }
                }
                topic::PROXY => r.proxies.push((t, data.to_vec())),
                topic::SCENE => r.scenes.push((t, data.to_vec())),
                topic::TICK => {
                    if let Ok(v) = serde_json::from_slice::<serde_json::Value>(data) {
                        let tick = v.get("tick").and_then(serde_json::Value::as_u64);
                        let seq = v.get("state_sequence").and_then(serde_json::Value::as_u64);
                        if let (Some(tick), Some(seq)) = (tick, seq) {
                            r.ticks.push((t, tick, seq));
                        }
                    }
                }
                topic::EVENTS => {
                    if let Ok(e) = serde_json::from_slice(data) {
                        r.events.push((t, e));
                    }
                }
                topic::HEADER => r.header = serde_json::from_slice(data).ok(),
                topic::EXERCISE => r.exercise = serde_json::from_slice(data).ok(),
                topic::RECORDER => {
                    if let Some(lost) = serde_json::from_slice::<serde_json::Value>(data)
                        .ok()
                        .and_then(|v| v.get("lost").and_then(serde_json::Value::as_u64))
                    {
                        r.lost = lost;
                    }
                }
                _ => {}
            }
        }
        if r.header.is_none() {
            return Err(foreign(
                "not a rehab session recording (no /session/header channel)".into(),
            ));
        }
        Ok(r)
    }

    /// Duration covered by scenes, s.
    pub fn duration(&self) -> f64 {
        self.scenes.last().map_or(0.0, |s| s.0 as f64 * 1e-9)
    }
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
}

/// Renders frames to `out/frame_NNNNN.png` and `out/contact_sheet.png`; returns the frame count.
/// `progress` is called with (done, total).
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
    let mut renderer = OffscreenRenderer::new()?;
    let end = options.to.unwrap_or_else(|| recording.duration());
    let total = (((end - options.from) * options.fps).floor().max(0.0) as usize) + 1;
    let mut frames = Vec::new();
    let mut cursor = 0;
    let mut current: Option<Scene> = None;
    for k in 0..total {
        let t = options.from + k as f64 / options.fps;
        let ns = (t * 1e9) as u64;
        while cursor < recording.scenes.len() && recording.scenes[cursor].0 <= ns {
            current = serde_json::from_slice(&recording.scenes[cursor].1).ok();
            cursor += 1;
        }
        let scene = current.clone().unwrap_or_default();
        let camera = Camera::for_scene(options.view.unwrap_or(scene.camera), &scene);
        let image = renderer.render(&scene, &camera, options.size)?;
        let path = out.join(format!("frame_{k:05}.png"));
        image.save(&path).map_err(|e| ReplayError::Output {
            path: path.clone(),
            message: e.to_string(),
        })?;
        frames.push(path);
        progress(k + 1, total);
    }
    contact_sheet(&frames, &out.join("contact_sheet.png"))?;
    Ok(frames.len())
}

/// A 4 × 4 grid of evenly spaced frames, each a quarter size.
fn contact_sheet(frames: &[PathBuf], path: &Path) -> Result<(), ReplayError> {
    let Some(first) = frames.first() else {
        return Ok(());
    };
    let out = |e: String| ReplayError::Output {
        path: path.to_owned(),
        message: e,
    };
    let (w, h) = image::image_dimensions(first).map_err(|e| out(e.to_string()))?;
    let (tw, th) = (w / 4, h / 4);
    let mut sheet = image::RgbaImage::new(tw * 4, th * 4);
    let n = frames.len().min(16);
    for i in 0..n {
        let k = if n > 1 {
            i * (frames.len() - 1) / (n - 1)
        } else {
            0
        };
        let img = image::open(&frames[k]).map_err(|e| out(e.to_string()))?;
        let thumb = img.thumbnail_exact(tw, th).to_rgba8();
        image::imageops::overlay(
            &mut sheet,
            &thumb,
            i64::from((i % 4) as u32 * tw),
            i64::from((i / 4) as u32 * th),
        );
    }
    sheet.save(path).map_err(|e| out(e.to_string()))
}

/// Outcome of a verification.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// Ticks re-run.
    pub ticks: usize,
    /// Proxy commands compared.
    pub proxies: usize,
    /// Scenes compared.
    pub scenes: usize,
    /// The first divergence, if any.
    pub divergence: Option<String>,
}

/// Re-runs the game and its haptic world from the recorded device states, tick by tick, and
/// compares the proxy commands and scenes with the recorded ones, bit for bit.
pub fn verify(recording: &Recording) -> Result<Verification, String> {
    let exercise = recording
        .exercise
        .as_ref()
        .ok_or("the recording has no exercise configuration")?;
    let game = ActiveGame::new(exercise).map_err(|e| e.to_string())?;
    let mut core = HapticCore::default();
    core.apply(HapticCommand::AutoPlay(true));
    core.apply(HapticCommand::Start(Box::new(game)));
    let states: HashMap<u64, DeviceStateMsg> = recording
        .states
        .iter()
        .map(|(_, s)| (s.sequence, *s))
        .collect();
    let mut proxies = recording.proxies.iter().peekable();
    let mut scenes = recording.scenes.iter().peekable();
    let mut result = Verification {
        ticks: 0,
        proxies: 0,
        scenes: 0,
        divergence: None,
    };
    let mut since_snapshot = f64::INFINITY;
    let dt = 1e-3;
    for &(t, tick, seq) in &recording.ticks {
        let state = if seq == 0 { None } else { states.get(&seq) };
        if seq != 0 && state.is_none() {
            result.divergence = Some(format!("tick {tick}: state {seq} is not in the recording"));
            break;
        }
        let out = core.tick(state, dt);
        result.ticks += 1;
        core.take_events().for_each(drop);
        if let Some(p) = out.output.proxy_command(tick) {
            let expected = encode_cdr(&ProxyCommandMsg::from_command(&p));
            match proxies.next() {
                Some((pt, bytes)) if *pt == t && *bytes == expected => result.proxies += 1,
                Some((pt, bytes)) => {
                    let got = decode_cdr::<ProxyCommandMsg>(bytes, "proxy").ok();
                    result.divergence = Some(format!(
                        "tick {tick} at {:.3} s: the proxy differs (recorded at {:.3} s: {:?}; re-run: {:?})",
                        t as f64 * 1e-9,
                        *pt as f64 * 1e-9,
                        got.map(|g| g.position),
                        p.position
                    ));
                    break;
                }
                None => {
                    result.divergence = Some(format!("tick {tick}: no recorded proxy command"));
                    break;
                }
            }
        }
        since_snapshot += dt;
        if since_snapshot >= 1.0 / crate::haptic::SNAPSHOT_RATE_HZ {
            since_snapshot = 0.0;
            let expected = serde_json::to_vec(core.snapshot().scene.as_ref()).unwrap_or_default();
            match scenes.peek() {
                Some((st, bytes)) if *st == t => {
                    if **bytes != expected {
                        result.divergence = Some(format!(
                            "tick {tick} at {:.3} s: the scene differs",
                            t as f64 * 1e-9
                        ));
                        break;
                    }
                    result.scenes += 1;
                    scenes.next();
                }
                _ => {}
            }
        }
    }
    Ok(result)
}
