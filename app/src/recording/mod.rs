//! Sessions on record: every session is written to one MCAP file (chunked, zstd) that standard
//! tools decode without this project's code.
//!
//! Channels (see `docs/recording.md`):
//!
//! | topic | encoding | schema | rate |
//! |---|---|---|---|
//! | `/device/state` | `cdr` | `ros2msg` `rehab_msgs/DeviceState` (`docs/msg/DeviceState.msg`) | every state sample the haptic thread used (1 kHz) |
//! | `/device/proxy` | `cdr` | `ros2msg` `rehab_msgs/ProxyCommand` | every proxy command sent |
//! | `/device/assistance` | `cdr` | `ros2msg` `rehab_msgs/Assistance` | every assistance command sent |
//! | `/haptic/tick` | `cdr` | `ros2msg` `rehab_msgs/HapticTick` (`docs/msg/HapticTick.msg`; JSON in older recordings) | every haptic tick: which state it used |
//! | `/game/events` | `json` | `jsonschema` | game events |
//! | `/game/scene` | `json` | `jsonschema` | the scene at the snapshot rate (60 Hz) |
//! | `/device/status`, `/device/stats` | `json` | `jsonschema` | on change / 1 Hz |
//! | `/session/exercise`, `/session/profile`, `/session/patient`, `/session/header` | `json` | `jsonschema` | once at the start |
//! | `/recorder/stats` | `json` | `jsonschema` | 1 Hz and at the end: records lost to a full queue |
//! | `/device/emg` | `cdr` | `ros2msg` `rehab_msgs/EmgBlock` (`docs/msg/EmgBlock.msg`) | each block of surface EMG, ≈ 50 Hz (a device with EMG) |
//! | `/session/emg_montage` | `json` | `jsonschema` | once at the start (a device with EMG) |
//! | `/session/arm` | `json` | `jsonschema` | once at the start: the arm reconstructed (an end-effector) |
//! | `/arm/joints` | `cdr` | `ros2msg` `rehab_msgs/ArmJoints` (`docs/msg/ArmJoints.msg`) | the arm reconstructed from every state (an end-effector) |
//! | `/sim/arm_joints_true` | `cdr` | `ros2msg` `rehab_msgs/ArmJoints` | a simulated patient's true arm, every device tick |
//! | `/foxglove/transforms`, `/foxglove/hand`, `/foxglove/reference`, `/foxglove/scene` | `protobuf` | `foxglove.FrameTransforms`, `foxglove.PosesInFrame`, `foxglove.SceneUpdate` | the session for Foxglove and rerun to draw ([`foxglove`]) |
//!
//! Log times are nanoseconds of haptic time from the session's start (one clock for every
//! channel); the device's own time is inside its messages.
//!
//! The recorder never blocks the haptic thread: records go through a bounded lock-free queue to a
//! writer thread; a full queue drops the record and counts it, and the count is written to the
//! file. A chunk is closed once a second of log time (its messages grouped by channel: they
//! compress far better so), so a session killed mid-way leaves a file readable up to its last
//! complete chunk. [`reader`] reads a file back.
//!
//! May use: `patient` (the scene's decoration and the arm, for [`foxglove`]). The haptic thread
//! (`live`), the window and headless sessions write through it; `replay`, `analysis` and `clinic`
//! read through [`reader`].

pub mod columns;
mod disk_sync;
pub mod foxglove;
pub mod live;
pub mod reader;
mod sink;
pub mod topic;

use sink::McapSink;

use crossbeam_queue::ArrayQueue;
use rehab_device::patient::PatientPreset;
use rehab_device::profile::DeviceProfile;
use rehab_device::protocol::{
    ArmJointsMsg, AssistanceMsg, DeviceStateMsg, EmgBlockMsg, ProxyCommandMsg, StatsMsg, StatusMsg,
    encode_cdr,
};
use rehab_games::event::GameEvent;
use rehab_games::exercise::Exercise;
use rehab_games::scene::Scene;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// The most uncompressed bytes a chunk holds before the MCAP writer closes it; the recorder
/// closes one every second of log time before that (a second of a session is about 0.5 MiB).
pub const CHUNK_SIZE: u64 = 4 * 1024 * 1024;
/// The arm's joints (reconstructed and true) are recorded for the device states whose sequence is
/// a multiple of this: 100 Hz on a 1 kHz device, the same states on both channels, so they pair
/// up by `sequence`. A reach lasts a second or more and the arm moves below 10 Hz; every state's
/// joints would be 40 % of the file (BENCHMARKS.md). The reconstruction itself runs on every state.
pub const ARM_JOINTS_EVERY: u64 = 10;
/// zstd's level for the chunks, chosen by measurement (BENCHMARKS.md).
pub const ZSTD_LEVEL: u32 = 3;
/// Records the queue holds (≈ 3 s at the full rate of every channel, ≈ 5 MB).
const QUEUE_CAPACITY: usize = 16384;

/// Errors of the recorder.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The file cannot be created or written.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// MCAP writing failed.
    #[error("{path}: writing MCAP: {message}")]
    Mcap {
        /// File.
        path: PathBuf,
        /// Cause.
        message: String,
    },
}

/// The session header.
#[derive(Debug, Clone, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct SessionHeader {
    /// Pseudonymous patient id (never a name).
    pub patient_id: String,
    /// Affected / playing side ("left" or "right").
    pub side: String,
    /// Start time, RFC 3339 UTC.
    pub start_time: String,
    /// The game.
    pub game: String,
    /// Device profile name.
    pub profile: String,
    /// Virtual patient preset (simulation), if any.
    pub virtual_patient: Option<String>,
    /// Software version.
    pub software_version: String,
    /// What the games drew ([`rehab_games::scene::SCENE_VERSION`]; 1 in recordings older than
    /// the field).
    #[serde(default = "first_version")]
    pub scene_version: u32,
    /// How the file records its streams ([`FORMAT_VERSION`]; 1 in recordings older than the
    /// field). The recorder writes its own.
    #[serde(default = "first_version")]
    pub format_version: u32,
}

fn first_version() -> u32 {
    1
}

/// How this build records: 2 = the high-rate streams in column blocks ([`columns`]) and the
/// assistance commands on the protocol's grids ([`rehab_device::protocol::grid`]); 1 = every
/// message on its own channel, the commands as computed (verified so).
pub const FORMAT_VERSION: u32 = 2;

/// A sound cue as the recording holds it (`/audio/cues`, JSON).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct RecordedCue {
    /// Which cue.
    pub cue: rehab_games::cue::SoundCue,
    /// Its level before the volume, 0–1 (the rhythm's quiet beats are lower).
    pub level: f32,
    /// −1 left, 0 centre, 1 right.
    pub pan: f32,
    /// The patient's volume then, 0–1.
    pub volume: f32,
    /// Muted then.
    pub muted: bool,
    /// What it played at: level × volume, 0 when muted (the assistant's ducking aside).
    pub gain: f32,
}

impl RecordedCue {
    /// The record of `play` at `volume`, `muted`.
    pub fn new(play: &rehab_games::cue::CuePlay, volume: f32, muted: bool) -> Self {
        Self {
            cue: play.cue,
            level: play.level,
            pan: play.pan,
            volume,
            muted,
            gain: if muted { 0.0 } else { play.level * volume },
        }
    }
}

/// A haptic tick as the recording holds it (`/haptic/tick`, CDR, `docs/msg/HapticTick.msg`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct HapticTickMsg {
    /// Tick number.
    pub tick: u64,
    /// Sequence of the state sample used (0: none yet).
    pub state_sequence: u64,
}

/// One thing to record.
#[derive(Debug, Clone)]
pub enum Record {
    /// A device state sample the haptic thread used.
    State(DeviceStateMsg),
    /// A proxy command sent.
    Proxy(ProxyCommandMsg),
    /// An assistance command sent.
    Assistance(AssistanceMsg),
    /// A haptic tick: its number and the sequence of the state it used.
    Tick {
        /// Tick number.
        tick: u64,
        /// Sequence of the state sample used (0: none yet).
        state_sequence: u64,
    },
    /// A command the haptic thread applied before this tick (start, pause, resume, stop,
    /// auto_play), so a replay re-runs the same pauses.
    Control {
        /// The command.
        command: &'static str,
        /// Its argument (auto_play on/off; true otherwise).
        value: bool,
    },
    /// A game event.
    Event(GameEvent),
    /// The scene.
    Scene(Arc<Scene>),
    /// A status change.
    Status(StatusMsg),
    /// Loop statistics.
    Stats(StatsMsg),
    /// A block of surface EMG.
    Emg(EmgBlockMsg),
    /// The arm's joints reconstructed from a device state (the haptic thread).
    ArmJoints(ArmJointsMsg),
    /// A simulated patient's true arm joints (the device's `sim/arm_truth`).
    ArmTruth(ArmJointsMsg),
    /// A sound cue handed to the UI to play, with the patient's volume and mute then.
    Cue(RecordedCue),
}

/// What the recorder's ends share.
#[derive(Debug)]
struct RecorderShared {
    queue: ArrayQueue<(u64, Record)>,
    lost: AtomicU64,
    /// Handles alive; the writer waits for them to go before it closes the file.
    live: AtomicUsize,
    /// Haptic time of the session's start, ns (`u64::MAX` until the haptic thread adopts a
    /// handle); log times are measured from it.
    origin_ns: AtomicU64,
    /// Set once the file is closed: later records are counted as lost.
    closed: AtomicBool,
    /// The writer's first error (a full disk, a write error), set the moment it happens.
    failure: std::sync::OnceLock<String>,
}

/// One end of the recorder that queues records (the haptic thread's, the UI's); never blocks.
#[derive(Debug)]
pub struct RecorderHandle {
    shared: Arc<RecorderShared>,
}

impl RecorderHandle {
    /// Makes haptic time `time` (s) the session's start: log times count from it. The haptic
    /// thread calls this when it adopts the handle.
    pub fn set_origin(&self, time: f64) {
        self.shared
            .origin_ns
            .store(seconds_to_ns(time), Ordering::Release);
    }

    /// Queues a record at haptic time `time` (s); never blocks. Returns false (and counts it) if
    /// the queue was full or the file already closed.
    pub fn record(&self, time: f64, record: Record) -> bool {
        let origin = self.shared.origin_ns.load(Ordering::Acquire);
        let ns = seconds_to_ns(time).saturating_sub(origin);
        if self.shared.closed.load(Ordering::Acquire)
            || self.shared.queue.push((ns, record)).is_err()
        {
            self.shared.lost.fetch_add(1, Ordering::Relaxed);
            false
        } else {
            true
        }
    }
}

impl Drop for RecorderHandle {
    fn drop(&mut self) {
        self.shared.live.fetch_sub(1, Ordering::AcqRel);
    }
}

fn seconds_to_ns(time: f64) -> u64 {
    (time.max(0.0) * 1e9) as u64
}

/// How long the writer waits, once asked to finish, for the last handle to be dropped, s.
const HANDLE_GRACE: f64 = 2.0;

/// A running recorder: the writer thread and the handles' shared queue.
#[derive(Debug)]
pub struct Recorder {
    shared: Arc<RecorderShared>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<Result<RecordingSummary, RecordingError>>>,
    path: PathBuf,
}

/// What was written.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RecordingSummary {
    /// Messages written.
    pub messages: u64,
    /// Records lost to a full queue.
    pub lost: u64,
    /// File size, bytes.
    pub bytes: u64,
    /// CPU time the writer thread used (encoding, compressing, writing), s.
    pub cpu_seconds: f64,
}

/// The session's fixed description, written once at the start.
#[derive(Debug, Clone)]
pub struct SessionInfo {
    /// Header.
    pub header: SessionHeader,
    /// The exercise configuration (JSON of `Exercise`).
    pub exercise: serde_json::Value,
    /// The device profile (JSON).
    pub profile: serde_json::Value,
    /// The virtual patient's parameters, if simulated (JSON).
    pub patient: serde_json::Value,
    /// The device's EMG montage, if it acquires EMG.
    pub emg_montage: Option<rehab_device::emg::EmgMontage>,
    /// The arm the session reconstructs (the game's, with the patient's own limb lengths where
    /// their record gives them), if the device holds the hand at a point.
    pub arm: Option<rehab_games::body::ArmGeometry>,
}

impl SessionInfo {
    /// The description of a session of `exercise` (game `game`) on a device with `profile`;
    /// `virtual_patient` is the simulated patient's preset, if any.
    pub fn new(
        exercise: &Exercise,
        game: &str,
        profile: &DeviceProfile,
        virtual_patient: Option<&str>,
        patient_id: &str,
    ) -> Self {
        let exercise_json = serde_json::to_value(exercise).unwrap_or_default();
        let side = exercise_json
            .get("side")
            .or_else(|| exercise_json.get("arm").and_then(|a| a.get("side")))
            .and_then(|s| s.as_str().map(str::to_owned))
            .unwrap_or_else(|| "right".into());
        let patient = virtual_patient
            .and_then(PatientPreset::from_name)
            .and_then(|p| serde_json::to_value(p.params()).ok())
            .unwrap_or_default();
        Self {
            header: SessionHeader {
                patient_id: patient_id.to_owned(),
                side,
                start_time: rfc3339_now(),
                game: game.to_owned(),
                profile: profile.name.clone(),
                virtual_patient: virtual_patient.map(str::to_owned),
                software_version: env!("CARGO_PKG_VERSION").into(),
                scene_version: rehab_games::scene::SCENE_VERSION,
                format_version: FORMAT_VERSION,
            },
            exercise: exercise_json,
            profile: serde_json::to_value(profile).unwrap_or_default(),
            patient,
            emg_montage: None,
            arm: None,
        }
    }

    /// The same, with the arm the session reconstructs (recorded on `/session/arm`).
    pub fn with_arm(mut self, arm: Option<rehab_games::body::ArmGeometry>) -> Self {
        self.arm = arm;
        self
    }

    /// The same, recording the EMG of a device with this montage.
    pub fn with_emg(mut self, montage: Option<&rehab_device::emg::EmgMontage>) -> Self {
        self.emg_montage = montage.cloned();
        self
    }
}

/// Where a session's recording goes in the data directory:
/// `DATA/recordings/YYYY-MM-DD/HHMMSS_<patient>_<game>.mcap` (the patient id and game reduced to
/// letters, digits, `-` and `_`; `_2`, `_3`, … appended if the name is taken).
pub fn recording_path(data_dir: &Path, header: &SessionHeader) -> PathBuf {
    let clean = |s: &str| -> String {
        let c: String = s
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .take(40)
            .collect();
        if c.is_empty() { "unknown".into() } else { c }
    };
    // start_time is "YYYY-MM-DDTHH:MM:SSZ".
    let (date, time) = header
        .start_time
        .split_once('T')
        .unwrap_or(("undated", "000000"));
    let time: String = time.chars().filter(char::is_ascii_digit).collect();
    let dir = data_dir.join("recordings").join(clean(date));
    let stem = format!(
        "{time}_{}_{}",
        clean(&header.patient_id),
        clean(&header.game)
    );
    let mut path = dir.join(format!("{stem}.mcap"));
    let mut n = 2;
    while path.exists() {
        path = dir.join(format!("{stem}_{n}.mcap"));
        n += 1;
    }
    path
}

use rehab_device::timekeeping::rfc3339_now;

impl Recorder {
    /// Creates the file and starts the writer thread.
    pub fn start(path: &Path, info: SessionInfo) -> Result<Self, RecordingError> {
        Self::start_with_live(path, info, None)
    }

    /// The same, also serving the Foxglove channels on a live server's `channels`.
    pub fn start_with_live(
        path: &Path,
        info: SessionInfo,
        live: Option<live::LiveChannels>,
    ) -> Result<Self, RecordingError> {
        let io = |source| RecordingError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        // Never over an existing recording (a session's data is not lost to a repeated --out).
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|source| {
                if source.kind() == std::io::ErrorKind::AlreadyExists {
                    io(std::io::Error::new(
                        source.kind(),
                        "a recording is already there: refusing to overwrite it (choose another --out or remove it)",
                    ))
                } else {
                    io(source)
                }
            })?;
        let sync = file.try_clone().map_err(io)?;
        let mut writer = McapSink::new(BufWriter::new(file), path)?;
        writer.sync = Some(disk_sync::DiskSync::start(sync).map_err(io)?);
        writer.write_session(&info)?;
        writer.set_live(live);
        let shared = Arc::new(RecorderShared {
            queue: ArrayQueue::new(QUEUE_CAPACITY),
            lost: AtomicU64::new(0),
            live: AtomicUsize::new(0),
            origin_ns: AtomicU64::new(u64::MAX),
            closed: AtomicBool::new(false),
            failure: std::sync::OnceLock::new(),
        });
        let stop = Arc::new(AtomicBool::new(false));
        let (sh, s) = (Arc::clone(&shared), Arc::clone(&stop));
        let owned_path = path.to_owned();
        #[allow(clippy::disallowed_methods)] // The recorder's writer thread.
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || writer.run(&sh, &s, &owned_path))
            .map_err(io)?;
        Ok(Self {
            shared,
            stop,
            thread: Some(thread),
            path: path.to_owned(),
        })
    }

    /// The haptic thread's handle.
    pub fn handle(&self) -> RecorderHandle {
        self.shared.live.fetch_add(1, Ordering::AcqRel);
        RecorderHandle {
            shared: Arc::clone(&self.shared),
        }
    }

    /// The writer's first error, as soon as it happened (the file stops growing there; the
    /// session goes on and its records say it failed).
    pub fn failure(&self) -> Option<&str> {
        self.shared.failure.get().map(String::as_str)
    }

    /// Where the file is.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Waits for the handles to be dropped (at most [`HANDLE_GRACE`]), drains the queue, writes
    /// the summary and closes the file.
    pub fn finish(mut self) -> Result<RecordingSummary, RecordingError> {
        self.stop.store(true, Ordering::Release);
        match self.thread.take().map(std::thread::JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(RecordingError::Mcap {
                path: self.path.clone(),
                message: "the recorder thread panicked".into(),
            }),
            None => Ok(RecordingSummary::default()),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_of_known_instants() {
        use rehab_device::timekeeping::rfc3339;
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339(1_797_381_715), "2026-12-16T00:41:55Z");
    }

    #[test]
    fn recordings_are_named_by_date_patient_and_game() {
        let dir = std::env::temp_dir().join(format!("rehab-naming-{}", std::process::id()));
        let header = SessionHeader {
            patient_id: "P 007/x".into(),
            side: "left".into(),
            start_time: "2026-12-16T00:41:55Z".into(),
            game: "clock".into(),
            profile: "planar".into(),
            virtual_patient: None,
            software_version: "0".into(),
            scene_version: rehab_games::scene::SCENE_VERSION,
            format_version: FORMAT_VERSION,
        };
        let first = recording_path(&dir, &header);
        assert_eq!(
            first,
            dir.join("recordings/2026-12-16/004155_P_007_x_clock.mcap")
        );
        std::fs::create_dir_all(first.parent().unwrap()).unwrap();
        std::fs::write(&first, b"").unwrap();
        assert_eq!(
            recording_path(&dir, &header),
            dir.join("recordings/2026-12-16/004155_P_007_x_clock_2.mcap")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
