//! The station while a device is connected: the link, the haptic thread that plays the game
//! against the device's state, the device's status, statistics, refusals and button presses, and
//! the arming that follows the device's heartbeat check. The window and headless sessions both run
//! one; neither starts, arms or stops the haptic thread itself.

use crate::live::device_link::{DeviceChoice, DeviceLink, LinkError, connect};
use crate::live::haptic::{ArmSetup, HapticCommand, HapticShared, HapticStats, run_haptic_loop};
use crate::patient::arm::ArmTracker;
use crate::recording::{Record, RecorderHandle};
use crossbeam_queue::ArrayQueue;
use rehab_device::client::DeviceStreams;
use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::{
    ArmJointsMsg, ControlAction, EmgBlockMsg, InputMsg, PROTOCOL_VERSION, RejectedMsg,
    SessionRequestMsg, SessionSummaryMsg, StatsMsg, StatusMsg,
};
use rehab_device::thread_priority::RealtimePolicy;
use rehab_games::body::ArmGeometry;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc;

/// How often an arm request is repeated while the device is not armed yet, s (it refuses until it
/// has the app's heartbeats).
const ARM_RETRY_S: f64 = 0.25;
/// How often the session's summary goes to the device for the ward, s (10 Hz).
const SUMMARY_PERIOD_S: f64 = 0.1;

/// Errors starting a station.
#[derive(Debug, thiserror::Error)]
pub enum StationError {
    /// No device.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The haptic thread could not be started.
    #[error("starting the haptic thread: {0}")]
    Thread(std::io::Error),
    /// The haptic thread panicked (found when it was stopped).
    #[error("the haptic thread panicked")]
    Panicked,
}

/// A connected device and the haptic thread playing against it. Dropping it stops and joins the
/// thread (the embedded device, if any, ends with the link).
pub struct Station {
    /// The device.
    pub link: DeviceLink,
    /// What the haptic thread and the UI share.
    pub shared: Arc<HapticShared>,
    /// The haptic thread's period statistics, newest last.
    pub stats: Arc<ArrayQueue<HapticStats>>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// The device's safety status (each change, and once a second), read by `poll_device`.
    status: mpsc::Receiver<StatusMsg>,
    /// The device loop's statistics, read by `poll_device`.
    device_stats: mpsc::Receiver<StatsMsg>,
    /// Commands the device refused.
    pub rejected: mpsc::Receiver<RejectedMsg>,
    /// The device's buttons.
    pub input: mpsc::Receiver<InputMsg>,
    /// Requests about the session from a console on the ward (through the device).
    pub session_requests: mpsc::Receiver<SessionRequestMsg>,
    /// The device's EMG blocks, read by `poll_device` into the recording.
    emg: mpsc::Receiver<EmgBlockMsg>,
    /// A simulated patient's true arm, read by `poll_device` into the recording.
    arm_truth: mpsc::Receiver<ArmJointsMsg>,
    /// EMG blocks received, and scans the device said it lost (the last block's count).
    pub emg_received: (u64, u64),
    arming: Arming,
    summary_due: f64,
}

impl Station {
    /// Connects to the device `choice` names and starts the haptic thread under `priority`; see
    /// [`Self::spawn`].
    pub fn start(choice: &DeviceChoice, priority: RealtimePolicy) -> Result<Self, StationError> {
        let (link, streams) = connect(choice)?;
        Self::spawn_configured(link, streams, Vec::new(), priority, |_| {})
    }

    /// Starts the haptic thread on `link`, with `first` queued before its first tick (a game and
    /// its recorder start at that tick), and asks the device to arm.
    pub fn spawn(
        link: DeviceLink,
        streams: DeviceStreams,
        first: Vec<HapticCommand>,
    ) -> Result<Self, StationError> {
        Self::spawn_configured(link, streams, first, RealtimePolicy::default(), |_| {})
    }

    /// [`Self::spawn`], the thread under `priority`, with the shared controls set by `configure`
    /// before the thread's first tick (a headless session's neglected side). NeReBot's rhythm is
    /// on on a wire-driven robot (001 §V) unless `configure` says otherwise.
    pub fn spawn_configured(
        link: DeviceLink,
        streams: DeviceStreams,
        first: Vec<HapticCommand>,
        priority: RealtimePolicy,
        configure: impl FnOnce(&HapticShared),
    ) -> Result<Self, StationError> {
        let shared = Arc::new(HapticShared::default());
        shared.sound.set_rhythm(link.profile.is_wire_driven());
        configure(&shared);
        for c in first {
            // The queue is empty here and longer than any start-up list.
            let _ = shared.commands.push(c);
        }
        let stats = Arc::new(ArrayQueue::new(4));
        let client = Arc::clone(&link.client);
        let (thread_shared, thread_stats) = (Arc::clone(&shared), Arc::clone(&stats));
        let state = streams.state;
        let arm = ArmSetup {
            profile: link.profile.clone(),
            tracker: ArmTracker::for_device(&link.profile, &ArmGeometry::default())
                .ok()
                .flatten(),
            limbs: None,
        };
        #[allow(clippy::disallowed_methods)] // The haptic thread is the app's one real-time thread.
        let thread = std::thread::Builder::new()
            .name("haptic".into())
            .spawn(move || {
                run_haptic_loop(
                    &thread_shared,
                    &client,
                    &state,
                    &thread_stats,
                    arm,
                    priority,
                );
            })
            .map_err(StationError::Thread)?;
        let mut station = Self {
            link,
            shared,
            stats,
            thread: Some(thread),
            status: streams.status,
            device_stats: streams.stats,
            rejected: streams.rejected,
            input: streams.input,
            session_requests: streams.session_requests,
            emg: streams.emg,
            arm_truth: streams.arm_truth,
            emg_received: (0, 0),
            arming: Arming::default(),
            summary_due: f64::NEG_INFINITY,
        };
        station.request_arm();
        Ok(station)
    }

    /// Says what the session is doing, for the station's summary on the ward (`cmd/summary`), at
    /// most every [`SUMMARY_PERIOD_S`] (`now`: the caller's clock, s); `summary` is only built
    /// when it is sent.
    pub fn publish_summary(&mut self, now: f64, summary: impl FnOnce() -> SessionSummaryMsg) {
        if now < self.summary_due {
            return;
        }
        self.summary_due = now + SUMMARY_PERIOD_S;
        if let Err(e) = self.link.client.send_session_summary(&summary()) {
            tracing::debug!("session summary not sent: {e}");
        }
    }

    /// Asks the device to arm (at the next [`Self::poll_device`]), and again every quarter
    /// second while it stays idle, until it is armed. A request while one is pending changes
    /// nothing.
    pub fn request_arm(&mut self) {
        if !self.arming.pending {
            self.arming.pending = true;
            self.arming.last_at = f64::NEG_INFINITY;
        }
    }

    /// The device's status, statistics and EMG blocks since the last call: the first two to
    /// `on_status` and `on_stats`, all three to the recording when there is one; then the arm request repeated if the
    /// device is still idle (`now`: the caller's clock, s). Returns the last state seen.
    pub fn poll_device(
        &mut self,
        now: f64,
        rec: Option<&RecorderHandle>,
        mut on_status: impl FnMut(&StatusMsg),
        mut on_stats: impl FnMut(&StatsMsg),
    ) -> Option<SafetyState> {
        let mut last = None;
        while let Ok(s) = self.status.try_recv() {
            on_status(&s);
            last = Some(s.state);
            if let Some(h) = rec {
                h.record(self.shared.haptic_time(), Record::Status(s));
            }
        }
        while let Ok(s) = self.device_stats.try_recv() {
            on_stats(&s);
            if let Some(h) = rec {
                h.record(self.shared.haptic_time(), Record::Stats(s));
            }
        }
        while let Ok(b) = self.emg.try_recv() {
            self.emg_received = (self.emg_received.0 + 1, b.lost_scans);
            if let Some(h) = rec {
                h.record(self.shared.haptic_time(), Record::Emg(b));
            }
        }
        while let Ok(j) = self.arm_truth.try_recv() {
            if let Some(h) = rec {
                h.record(self.shared.haptic_time(), Record::ArmTruth(j));
            }
        }
        if let Some(state) = last {
            self.arming.state = state;
        }
        if self.arming.pending {
            if self.arming.state == SafetyState::Armed {
                self.arming.pending = false;
            } else if self.arming.state == SafetyState::Idle
                && now - self.arming.last_at > ARM_RETRY_S
            {
                self.arming.last_at = now;
                let _ = self.link.client.control(ControlAction::Arm);
            }
        }
        last
    }

    /// The device's safety state as last seen (idle before its first status).
    pub fn safety_state(&self) -> SafetyState {
        self.arming.state
    }

    /// Stops and joins the haptic thread, then disarms the device; an error if the thread
    /// panicked.
    pub fn stop(&mut self) -> Result<(), StationError> {
        self.shared.stop.store(true, Ordering::Relaxed);
        let joined = self.thread.take().map_or(Ok(()), |t| t.join());
        let _ = self.link.client.control(ControlAction::Disarm);
        joined.map_err(|_| StationError::Panicked)
    }
}

impl Drop for Station {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Arming follows the device's heartbeat check: a request is repeated while the device is idle,
/// and ends once it is armed (a stop or fault waits for the therapist's reset).
#[derive(Debug, Clone, Copy)]
struct Arming {
    pending: bool,
    last_at: f64,
    state: SafetyState,
}

impl Default for Arming {
    fn default() -> Self {
        Self {
            pending: false,
            last_at: f64::NEG_INFINITY,
            state: SafetyState::Idle,
        }
    }
}

/// The session's summary for the ward from the latest snapshot: `patient` (pseudonymous id),
/// `exercise` (the preset's name), `started_at` (the haptic time the game started, s), whether
/// the assistant's idle alert is up.
pub fn session_summary(
    snapshot: Option<&crate::live::haptic::Snapshot>,
    patient: &str,
    exercise: &str,
    started_at: Option<f64>,
    idle_alert: bool,
) -> SessionSummaryMsg {
    let limit = |s: &str| {
        s.chars()
            .filter(|c| !c.is_control())
            .take(rehab_device::protocol::MAX_SUMMARY_TEXT)
            .collect::<String>()
    };
    let playing = snapshot.filter(|s| s.game.is_some());
    let activity = match playing {
        None => "idle",
        Some(s) if s.done => "done",
        Some(s) if s.paused => "paused",
        Some(s) if s.resting => "resting",
        Some(_) => "playing",
    };
    let (done, total) = playing.map_or((0, 0), |s| s.progress);
    let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX).min(100_000);
    let (done, total) = (count(done), count(total));
    let done = if total > 0 { done.min(total) } else { done };
    let elapsed = match (playing, started_at) {
        (Some(s), Some(t0)) => (s.time - t0).clamp(0.0, 86_400.0),
        _ => 0.0,
    };
    SessionSummaryMsg {
        version: PROTOCOL_VERSION,
        patient: limit(patient),
        exercise: limit(if playing.is_some() { exercise } else { "" }),
        activity: activity.into(),
        done,
        total,
        elapsed,
        idle_alert,
    }
}
