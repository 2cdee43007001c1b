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
use crate::render::{RenderError, RenderQuality};
use rehab_device::protocol::{AssistanceMsg, DeviceStateMsg, ProxyCommandMsg, encode_cdr};
use rehab_games::scene::{CameraPreset, Scene};
use std::collections::HashMap;
use std::path::PathBuf;

mod frames;
pub use frames::{MAX_RENDERERS, clear_and_read_back, render_frames};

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
