//! Headless sessions: a complete closed-loop session with no window — the device process over
//! zenoh (an embedded simulated one, or a running device), the haptic thread, the game, the
//! recorder — ending with a printed summary. This is how CI and benchmarks make realistic
//! recordings.

use crate::device_link::{DeviceChoice, connect};
use crate::game::ActiveGame;
use crate::haptic::{HapticCommand, HapticShared, HapticStats, run_haptic_loop};
use crate::recording::{Record, Recorder, RecordingSummary, SessionHeader, SessionInfo};
use crossbeam_queue::ArrayQueue;
use rehab_device::patient::PatientPreset;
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
    /// The recording.
    pub out: PathBuf,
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
    /// Targets/phases/patches reached and their total (from the game's `completed` event).
    pub completed: Option<(usize, usize)>,
    /// Reaches that timed out.
    pub timeouts: usize,
    /// The last score event.
    pub score: Option<f64>,
    /// The recording.
    pub recording: RecordingSummary,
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
        writeln!(
            f,
            "recording: {} messages, {} bytes, {} lost",
            self.recording.messages, self.recording.bytes, self.recording.lost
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
    let game =
        ActiveGame::new(&options.exercise).map_err(|e| anyhow::anyhow!("the exercise: {e}"))?;
    let (link, streams) = connect(&options.device)?;
    let (virtual_patient, patient_params) = match &options.device {
        DeviceChoice::Embedded { patient, .. } => {
            let params = patient
                .as_deref()
                .and_then(PatientPreset::from_name)
                .map(|p| format!("{:?}", p.params()));
            (patient.clone(), params)
        }
        DeviceChoice::Remote { .. } => (None, None),
    };
    let side = serde_json::to_value(&options.exercise)
        .ok()
        .and_then(|v| {
            v.get("side")
                .or_else(|| v.get("arm").and_then(|a| a.get("side")))
                .and_then(|s| s.as_str().map(str::to_owned))
        })
        .unwrap_or_else(|| "right".into());
    let info = SessionInfo {
        header: SessionHeader {
            patient_id: options.patient_id.clone(),
            side,
            start_time: rfc3339_now(),
            game: game.name().into(),
            profile: link.profile.name.clone(),
            virtual_patient,
            software_version: env!("CARGO_PKG_VERSION").into(),
        },
        exercise: serde_json::to_value(&options.exercise)?,
        profile: serde_json::to_value(&link.profile)?,
        patient: serde_json::to_value(patient_params)?,
    };
    let recorder = Recorder::start(&options.out, info)?;
    let handle = recorder.handle();
    let shared = Arc::new(HapticShared::default());
    let stats = Arc::new(ArrayQueue::new(4));
    let client = Arc::clone(&link.client);
    let (s2, st2) = (Arc::clone(&shared), Arc::clone(&stats));
    let state = streams.state;
    // Queued before the thread starts, so the game starts at its first tick (replay verification
    // re-runs from tick 1).
    let _ = shared.commands.push(HapticCommand::AutoPlay(true));
    let _ = shared.commands.push(HapticCommand::Start(Box::new(game)));
    #[allow(clippy::disallowed_methods)] // The haptic thread.
    let thread = std::thread::Builder::new()
        .name("haptic".into())
        .spawn(move || run_haptic_loop(&s2, &client, &state, &st2, Some(&handle)))?;

    let clock = rehab_device::clock::MonotonicClock::new();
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
            rec.record(clock.now(), Record::Status(s));
        }
        while let Ok(s) = streams.stats.try_recv() {
            rec.record(clock.now(), Record::Stats(s));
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
    let recording = recorder.finish()?;
    let completed = events.iter().rev().find_map(|e| match e.kind {
        EventKind::Completed { reached, total } => Some((reached, total)),
        _ => None,
    });
    Ok(SessionSummary {
        seconds: clock.now(),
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
        haptic,
    })
}

/// Now as RFC 3339 UTC (seconds), from the system clock.
fn rfc3339_now() -> String {
    #[allow(clippy::disallowed_methods)] // The session header's wall-clock start time.
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let days = secs / 86_400;
    let rem = secs % 86_400;
    let (h, m, s) = (rem / 3600, rem % 3600 / 60, rem % 60);
    // Civil date from days since 1970 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let mo = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if mo <= 2 { y + 1 } else { y };
    format!("{y:04}-{mo:02}-{d:02}T{h:02}:{m:02}:{s:02}Z")
}
