//! Headless sessions: a complete closed-loop session with no window — the device process over
//! zenoh (an embedded simulated one, or a running device), the haptic thread, the game, the
//! recorder — ending with a printed summary. This is how CI and benchmarks make realistic
//! recordings.

use crate::live::device_link::{DeviceChoice, connect};
use crate::live::haptic::{HapticCommand, HapticShared, HapticStats, run_haptic_loop};
use crate::recording::{Record, Recorder, RecordingSummary, SessionInfo, recording_path};
use crossbeam_queue::ArrayQueue;
use rehab_device::protocol::ControlAction;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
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
        write!(
            f,
            "haptic thread: {} ticks, {} overruns, max late {:.0} µs",
            self.haptic.ticks,
            self.haptic.overruns,
            self.haptic.lateness_max * 1e6
        )
    }
}

/// Runs a session to its end and returns the summary.
pub fn run_session(options: &SessionOptions) -> anyhow::Result<SessionSummary> {
    let game = options
        .exercise
        .start()
        .map_err(|e| anyhow::anyhow!("the exercise: {e}"))?;
    let (link, streams) = connect(&options.device)?;
    crate::live::exercise_limits::check_exercise(&options.exercise, &link.profile)
        .map_err(|e| anyhow::anyhow!("cannot start: {e}"))?;
    let virtual_patient = match &options.device {
        DeviceChoice::Embedded { patient, .. } => patient.as_deref(),
        DeviceChoice::Remote { .. } => None,
    };
    let info = SessionInfo::new(
        &options.exercise,
        game.kind().as_str(),
        &link.profile,
        virtual_patient,
        &options.patient_id,
    );
    let out = match &options.out {
        Some(p) => p.clone(),
        None => recording_path(&options.data_dir, &info.header),
    };
    let recorder = Recorder::start(&out, info)?;
    let shared = Arc::new(HapticShared::default());
    let stats = Arc::new(ArrayQueue::new(4));
    let client = Arc::clone(&link.client);
    let (s2, st2) = (Arc::clone(&shared), Arc::clone(&stats));
    let state = streams.state;
    // Queued before the thread starts, so the recording and the game start at its first tick.
    let _ = shared
        .commands
        .push(HapticCommand::Record(Some(recorder.handle())));
    let _ = shared.commands.push(HapticCommand::AutoPlay(true));
    let _ = shared.commands.push(HapticCommand::Start(game));
    #[allow(clippy::disallowed_methods)] // The haptic thread.
    let thread = std::thread::Builder::new()
        .name("haptic".into())
        .spawn(move || run_haptic_loop(&s2, &client, &state, &st2))?;

    let clock = rehab_device::timekeeping::MonotonicClock::new();
    let limit = options.duration.unwrap_or(options.max_duration);
    let mut events: Vec<GameEvent> = Vec::new();
    let mut last_arm = f64::NEG_INFINITY;
    let mut armed = false;
    let mut finished = false;
    let mut haptic = HapticStats::default();
    let rec = recorder.handle();
    while clock.now() < limit {
        #[allow(clippy::disallowed_methods)] // The supervisor polls at 50 Hz.
        std::thread::sleep(Duration::from_millis(20));
        while let Ok(s) = streams.status.try_recv() {
            armed = s.state == "armed";
            if matches!(s.state.as_str(), "stopped" | "fault") {
                tracing::warn!(state = %s.state, cause = %s.cause, "the device stopped");
            }
            rec.record(shared.haptic_time(), Record::Status(s));
        }
        while let Ok(s) = streams.stats.try_recv() {
            rec.record(shared.haptic_time(), Record::Stats(s));
        }
        // Arm once the device has our heartbeats (it refuses before).
        if !armed && clock.now() - last_arm > 0.25 {
            last_arm = clock.now();
            let _ = link.client.control(ControlAction::Arm);
        }
        while let Some(e) = shared.events.pop() {
            events.push(e);
        }
        while let Some(s) = stats.pop() {
            haptic = s;
        }
        while shared.snapshots.pop().is_some() {}
        while shared.plot.pop().is_some() {}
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
    shared.stop.store(true, Ordering::Relaxed);
    thread
        .join()
        .map_err(|_| anyhow::anyhow!("the haptic thread panicked"))?;
    while let Some(e) = shared.events.pop() {
        events.push(e);
    }
    let _ = link.client.control(ControlAction::Disarm);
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
        events,
    })
}
