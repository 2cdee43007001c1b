//! Headless sessions: a complete closed-loop session with no window — the device process over
//! zenoh (an embedded simulated one, or a running device), the haptic thread, the game, the
//! recorder — ending with a printed summary. This is how CI and benchmarks make realistic
//! recordings.

use crate::live::device_link::{DeviceChoice, connect};
use crate::live::haptic::{HapticCommand, HapticStats};
use crate::live::station::{Station, session_summary};
use crate::recording::{Recorder, RecordingSummary, SessionInfo, recording_path};
use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::{SessionAction, StatsMsg};
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// What a headless session runs.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Where the device is.
    pub device: DeviceChoice,
    /// The exercise.
    pub exercise: Exercise,
    /// Stop after this long, s (`None`: when the game is over, or after `max_duration`).
    pub duration: Option<f64>,
    /// Safety cap for `--until-done`, s.
    pub max_duration: f64,
    /// The recording (`None`: named by date, patient and game in `data_dir`).
    pub out: Option<PathBuf>,
    /// The data directory (recordings go to its `recordings/`).
    pub data_dir: PathBuf,
    /// Pseudonymous patient id.
    pub patient_id: String,
    /// The patient's neglected side (003 §1.3): a target there is cued from that side.
    pub neglect: Option<rehab_games::body::Side>,
    /// The patient's own limb lengths (their record), for the arm's reconstruction.
    pub limbs: Option<rehab_games::body::LimbLengths>,
    /// A Foxglove live server's channels: the session is also served there as it runs.
    pub live: Option<crate::recording::live::LiveChannels>,
    /// The haptic thread's scheduling class (`--haptic-priority`).
    pub priority: rehab_device::thread_priority::RealtimePolicy,
}

/// What a session did.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionSummary {
    /// Seconds run.
    pub seconds: f64,
    /// Whether the game finished.
    pub finished: bool,
    /// Haptic time when the session ended, s.
    pub game_seconds: f64,
    /// Every game event, in order (for the records' session log).
    pub events: Vec<GameEvent>,
    /// Targets/phases/patches reached and their total (from the game's `completed` event).
    pub completed: Option<(usize, usize)>,
    /// Reaches that timed out.
    pub timeouts: usize,
    /// The last score event.
    pub score: Option<f64>,
    /// The recording.
    pub recording: RecordingSummary,
    /// Why the recording failed, if it did (the session itself ran to its end).
    pub recording_failure: Option<String>,
    /// Its file.
    pub file: PathBuf,
    /// The haptic thread's period statistics.
    pub haptic: HapticStats,
    /// The device's control loop's, as it last published them (since the device started);
    /// `None` if none arrived.
    pub device_loop: Option<StatsMsg>,
    /// Sound cues sequenced (silent here: a headless session has no audio; they are recorded).
    pub cues: u64,
}

impl std::fmt::Display for SessionSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "session: {:.1} s, {}",
            self.seconds,
            if self.finished {
                "finished"
            } else {
                "stopped before the end"
            }
        )?;
        if let Some((done, total)) = self.completed {
            writeln!(f, "movements completed: {done} of {total}")?;
        }
        writeln!(f, "timed out: {}", self.timeouts)?;
        if let Some(s) = self.score {
            writeln!(f, "score: {:.0} %", s * 100.0)?;
        }
        writeln!(
            f,
            "sound cues: {} (silent: a headless session plays no sound; on /audio/cues)",
            self.cues
        )?;
        if let Some(failure) = &self.recording_failure {
            writeln!(f, "recording FAILED: {failure}")?;
        }
        writeln!(
            f,
            "recording: {} messages, {} bytes ({:.1} MB/min), {} lost; recorder CPU {:.2} s ({:.1} % of one core)",
            self.recording.messages,
            self.recording.bytes,
            self.recording.bytes as f64 / self.seconds.max(1e-9) * 60.0 / 1e6,
            self.recording.lost,
            self.recording.cpu_seconds,
            self.recording.cpu_seconds / self.seconds.max(1e-9) * 100.0
        )?;
        writeln!(
            f,
            "haptic thread: {} ticks, {} overruns, max late {:.0} µs, {}",
            self.haptic.ticks,
            self.haptic.overruns,
            self.haptic.lateness_max * 1e6,
            if self.haptic.realtime {
                "SCHED_FIFO"
            } else {
                "normal priority"
            }
        )?;
        match &self.device_loop {
            Some(s) => write!(
                f,
                "device loop: {} ticks, {} overruns, max late {:.0} µs (since the device started)",
                s.ticks,
                s.overruns,
                s.lateness_max * 1e6
            ),
            None => write!(f, "device loop: no statistics received"),
        }
    }
}

/// Runs a session to its end and returns the summary.
pub fn run_session(options: &SessionOptions) -> anyhow::Result<SessionSummary> {
    let game = options
        .exercise
        .start()
        .map_err(|e| anyhow::anyhow!("the exercise: {e}"))?;
    let game_kind = game.kind().as_str().to_owned();
    let (link, streams) = connect(&options.device)?;
    crate::live::exercise_limits::check_exercise(&options.exercise, &link.profile)
        .map_err(|e| anyhow::anyhow!("cannot start: {e}"))?;
    let virtual_patient = match &options.device {
        DeviceChoice::Embedded { patient, .. } => patient.as_deref(),
        DeviceChoice::Remote { .. } => None,
    };
    let info = SessionInfo::new(
        &options.exercise,
        &game_kind,
        &link.profile,
        virtual_patient,
        &options.patient_id,
    )
    .with_emg(link.emg_montage.as_ref())
    .with_arm(crate::patient::arm::recorded_arm(
        &link.profile,
        game.arm(),
        options.limbs.as_ref(),
    ));
    let out = match &options.out {
        Some(p) => p.clone(),
        None => recording_path(&options.data_dir, &info.header),
    };
    let recorder = Recorder::start_with_live(&out, info, options.live.clone())?;
    // Queued before the thread starts, so the recording and the game start at its first tick.
    let mut station = Station::spawn_configured(
        link,
        streams,
        vec![
            HapticCommand::Record(Some(recorder.handle())),
            HapticCommand::AutoPlay(true),
            HapticCommand::PatientLimbs(options.limbs),
            HapticCommand::Start(game),
        ],
        options.priority,
        |shared| shared.sound.set_neglect(options.neglect),
    )?;
    let shared = Arc::clone(&station.shared);

    let clock = rehab_device::timekeeping::MonotonicClock::new();
    let limit = options.duration.unwrap_or(options.max_duration);
    let mut events: Vec<GameEvent> = Vec::new();
    let mut finished = false;
    let mut haptic = HapticStats::default();
    let rec = recorder.handle();
    let exercise_name = &game_kind;
    let mut last_snapshot = None;
    let mut cues = 0_u64;
    let mut device_loop = None;
    while clock.now() < limit {
        #[allow(clippy::disallowed_methods)] // The supervisor polls at 50 Hz.
        std::thread::sleep(Duration::from_millis(20));
        // A device that went idle (its watchdog) is armed again; a stop waits for a reset.
        if station.safety_state() != SafetyState::Armed {
            station.request_arm();
        }
        station.poll_device(
            clock.now(),
            Some(&rec),
            |s| {
                if matches!(s.state, SafetyState::Stopped | SafetyState::Fault) {
                    tracing::warn!(state = %s.state, cause = %s.cause, "the device stopped");
                }
            },
            |s| device_loop = Some(*s),
        );
        // A headless session is run by its command line: a console on the ward may end it
        // early; what else it asks is logged and left.
        let mut ended = false;
        for m in station.session_requests.try_iter() {
            if m.action == SessionAction::Stop {
                tracing::warn!(source = %m.source, "session ended from the ward");
                ended = true;
            } else {
                tracing::info!(source = %m.source, action = ?m.action, "session request ignored: a headless session runs as its command line says");
            }
        }
        if ended {
            break;
        }
        while let Some(e) = shared.events.pop() {
            events.push(e);
        }
        while let Some(s) = station.stats.pop() {
            haptic = s;
        }
        while let Some(s) = shared.snapshots.pop() {
            last_snapshot = Some(s);
        }
        // The game starts at the haptic thread's first tick: elapsed is its own time.
        station.publish_summary(clock.now(), || {
            session_summary(
                last_snapshot.as_ref(),
                &options.patient_id,
                exercise_name,
                Some(0.0),
                false,
            )
        });
        while shared.plot.pop().is_some() {}
        while shared.cues.pop().is_some() {
            cues += 1;
        }
        if options.duration.is_none()
            && events
                .iter()
                .any(|e| matches!(e.kind, EventKind::Completed { .. }))
        {
            finished = true;
            // A second more on record after the end.
            let end = clock.now() + 1.0;
            while clock.now() < end {
                #[allow(clippy::disallowed_methods)]
                std::thread::sleep(Duration::from_millis(20));
            }
            break;
        }
    }
    station.stop()?;
    while let Some(e) = shared.events.pop() {
        events.push(e);
    }
    drop(rec);
    // A failed recording (a full disk) does not end the session: it was logged when it happened
    // and the summary says so, for the records.
    let (recording, recording_failure) = match recorder.finish() {
        Ok(summary) => (summary, None),
        Err(e) => (RecordingSummary::default(), Some(e.to_string())),
    };
    let completed = events.iter().rev().find_map(|e| match e.kind {
        EventKind::Completed { reached, total } => Some((reached, total)),
        _ => None,
    });
    Ok(SessionSummary {
        seconds: clock.now(),
        game_seconds: shared.haptic_time(),
        finished: finished || completed.is_some(),
        completed,
        timeouts: events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::ReachTimedOut { .. }))
            .count(),
        score: events.iter().rev().find_map(|e| match e.kind {
            EventKind::Score { score, .. } => Some(score),
            _ => None,
        }),
        recording,
        recording_failure,
        file: out,
        haptic,
        device_loop,
        events,
        cues,
    })
}
