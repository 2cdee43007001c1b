//! The app's haptic thread: at 1 kHz it takes the newest device state, steps the game and its
//! haptic world, and sends the device the proxy with its contact planes (or the assistance) and the
//! heartbeat; the device computes the coupling force itself from its own fresher position.
//!
//! The UI never sits in this loop: it hands over commands through a bounded lock-free queue and
//! reads snapshots (the scene, at a fixed 60 Hz of *haptic* time, whatever the UI's frame rate),
//! plot points and events from other bounded queues, dropping the oldest when it falls behind. So
//! the render rate cannot change the haptics; [`HapticCore`] is the pure part, tested to give the
//! same trajectory whether snapshots are taken at 60 Hz, 10 Hz or never.
//!
//! Per tick the thread does not log or lock against the UI. It allocates only when it builds a
//! snapshot (60 Hz) and rarely inside rapier (buffers growing to their high-water mark).

use crate::live::game::{Game, GameOutput, assistance_command, proxy_command};
use crate::patient::arm::ArmTracker;
use crate::recording::{Record, RecorderHandle};
use crossbeam_queue::ArrayQueue;
use rehab_device::client::DeviceClient;
use rehab_device::protocol::{AssistanceMsg, DeviceStateMsg, ProxyCommandMsg};
use rehab_device::thread_priority::RealtimePolicy;
use rehab_games::body::ArmGeometry;
use rehab_games::clock::HandState;
use rehab_games::event::GameEvent;
use rehab_games::game::{GameKind, TeachAction};
use rehab_games::scene::Scene;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;

mod haptic_core;
mod sound;
pub use haptic_core::{HapticCore, TickOutput};
pub use sound::{SIDE_MARGIN, SoundControls, on_side};

/// Haptic rate, Hz.
pub const HAPTIC_RATE_HZ: f64 = 1000.0;
/// Snapshots per second of haptic time.
pub const SNAPSHOT_RATE_HZ: f64 = 60.0;
/// Plot points per second.
pub const PLOT_RATE_HZ: f64 = 100.0;

/// What the UI asks of the haptic thread.
#[derive(Debug)]
pub enum HapticCommand {
    /// Play this game from now.
    Start(Box<dyn Game>),
    /// Pause (the proxy is held where it is; no game time passes) or resume.
    Pause(bool),
    /// End the game.
    Stop,
    /// Let the virtual patient play (or not): the thread aims it at the game's targets.
    AutoPlay(bool),
    /// Record from the next tick on into this recorder (`None`: stop recording). The thread
    /// makes that tick the recording's time origin.
    Record(Option<RecorderHandle>),
    /// Teaching: mark a via point where the hand is (refusals come back as feedback events).
    MarkViaPoint,
    /// Teaching: the path is complete.
    FinishTeaching,
    /// The patient's own limb lengths (their record) for the arm's reconstruction from the next
    /// game on (`None`: the game's or the default arm's).
    PatientLimbs(Option<rehab_games::body::LimbLengths>),
}

impl HapticCommand {
    /// How the command is written in a recording (`None` for [`Self::Record`]).
    pub fn as_record(&self) -> Option<Record> {
        let (command, value) = match self {
            Self::Start(_) => ("start", true),
            Self::Pause(true) => ("pause", true),
            Self::Pause(false) => ("resume", true),
            Self::Stop => ("stop", true),
            Self::AutoPlay(a) => ("auto_play", *a),
            Self::MarkViaPoint => ("mark_via_point", true),
            Self::FinishTeaching => ("finish_teaching", true),
            Self::Record(_) | Self::PatientLimbs(_) => return None,
        };
        Some(Record::Control { command, value })
    }
}

/// Whether the device has assistance from us, so a game that stops asking for it sends one
/// "assistance off" message (the same logic live and in replay verification). The messages'
/// positions and velocities are on the protocol's grids ([`rehab_device::protocol::grid`]) unless
/// made with [`AssistanceLatch::unrounded`], as recordings made before the grids verify.
#[derive(Debug, Clone, Copy)]
pub struct AssistanceLatch {
    active: bool,
    on_grid: bool,
}

impl Default for AssistanceLatch {
    fn default() -> Self {
        Self {
            active: false,
            on_grid: true,
        }
    }
}

impl AssistanceLatch {
    /// A latch whose messages are not rounded to the grids (a recording's commands from before
    /// them, [`crate::recording::FORMAT_VERSION`] 1).
    pub fn unrounded() -> Self {
        Self {
            active: false,
            on_grid: false,
        }
    }

    /// The assistance message this tick sends, if any.
    pub fn message(
        &mut self,
        spec: Option<&rehab_games::game::AssistanceSpec>,
        sequence: u64,
    ) -> Option<AssistanceMsg> {
        let message = match spec {
            Some(a) => {
                self.active = true;
                AssistanceMsg::from_command(Some(&assistance_command(a)), sequence)
            }
            None if self.active => {
                self.active = false;
                AssistanceMsg::from_command(None, sequence)
            }
            None => return None,
        };
        Some(if self.on_grid {
            message.on_grid()
        } else {
            message
        })
    }
}

/// What the patient view shows, built at [`SNAPSHOT_RATE_HZ`].
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Haptic time, s.
    pub time: f64,
    /// The game's scene (empty without a game).
    pub scene: Arc<Scene>,
    /// The hand (device state).
    pub hand: HandState,
    /// The force the robot renders on the hand, N (for the force arrow).
    pub rendered_force: [f64; 3],
    /// The actuators' force on the hand, N (a wire-driven robot's: what its wires pull, the
    /// limb's weight included).
    pub motor_force: [f64; 3],
    /// Which game, if any.
    pub game: Option<GameKind>,
    /// (done, total).
    pub progress: (usize, usize),
    /// Whether the game is over.
    pub done: bool,
    /// Whether the game is paused.
    pub paused: bool,
    /// Whether the patient is meant to rest or be moved now ([`Game::resting`]).
    pub resting: bool,
    /// The reconstructed arm (an end-effector robot).
    pub arm: Option<ArmSnapshot>,
}

/// The reconstructed arm at a snapshot, for drawing it and for the console.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSnapshot {
    /// Shoulder, elbow and hand in device coordinates, m.
    pub segments: ([f64; 3], [f64; 3], [f64; 3]),
    /// Whether the swivel angle is measured (an accelerometer) or estimated.
    pub measured_swivel: bool,
}

/// One point of the live plots.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlotPoint {
    /// Device time, s.
    pub time: f64,
    /// Position, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Measured (interaction) force, N.
    pub measured_force: [f64; 3],
    /// Rendered coupling/environment force, N.
    pub rendered_force: [f64; 3],
    /// The assistance's reference position (its minimum-jerk path) while assistance is on, m:
    /// drawn on the position plot beside the hand.
    pub reference: Option<[f64; 3]>,
}

/// Queues between the haptic thread and the UI.
#[derive(Debug)]
pub struct HapticShared {
    /// UI → haptic.
    pub commands: ArrayQueue<HapticCommand>,
    /// Haptic → UI: the newest snapshots.
    pub snapshots: ArrayQueue<Snapshot>,
    /// Haptic → UI: plot points.
    pub plot: ArrayQueue<PlotPoint>,
    /// Haptic → UI: game events.
    pub events: ArrayQueue<GameEvent>,
    /// Haptic → UI: sound cues to play.
    pub cues: ArrayQueue<rehab_games::cue::CuePlay>,
    /// UI → haptic: the console's sound settings.
    pub sound: SoundControls,
    /// Snapshots the UI did not take in time (overwritten), and events/plot points lost.
    pub dropped: AtomicU64,
    /// Set to stop the thread.
    pub stop: AtomicBool,
    /// Haptic time of the latest tick, ns (the UI stamps what it records with it).
    pub time_ns: AtomicU64,
}

impl HapticShared {
    /// Haptic time of the latest tick, s.
    pub fn haptic_time(&self) -> f64 {
        self.time_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }
}

impl Default for HapticShared {
    fn default() -> Self {
        Self {
            commands: ArrayQueue::new(16),
            snapshots: ArrayQueue::new(2),
            plot: ArrayQueue::new(4096),
            events: ArrayQueue::new(1024),
            cues: ArrayQueue::new(64),
            sound: SoundControls::default(),
            dropped: AtomicU64::new(0),
            stop: AtomicBool::new(false),
            time_ns: AtomicU64::new(0),
        }
    }
}

/// Statistics of the haptic thread's period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HapticStats {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that started more than one period late.
    pub overruns: u64,
    /// Largest lateness, s.
    pub lateness_max: f64,
    /// Mean work per tick, s.
    pub work_mean: f64,
    /// Whether the thread runs under `SCHED_FIFO` (the system granted it).
    pub realtime: bool,
}

/// The arm's reconstruction on the haptic thread: the device it runs on and the tracker for the
/// arm of the game being played (none on a device that does not hold the hand at a point).
#[derive(Debug)]
pub struct ArmSetup {
    /// The device's profile.
    pub profile: rehab_device::profile::DeviceProfile,
    /// The reconstruction, if the device allows one.
    pub tracker: Option<ArmTracker>,
    /// The patient's limb lengths, when their record gives them.
    pub limbs: Option<rehab_games::body::LimbLengths>,
}

impl ArmSetup {
    /// Follows a newly started game's arm (its limb lengths and shoulder; the default arm when
    /// it has none). An arm that cannot be reconstructed keeps the last tracker (the games check
    /// their arms' ranges first, so this is not expected).
    fn follow(&mut self, game_arm: Option<&ArmGeometry>) {
        let geometry = crate::patient::arm::session_arm(game_arm, self.limbs.as_ref());
        match ArmTracker::for_device(&self.profile, &geometry) {
            Ok(t) => self.tracker = t,
            Err(e) => tracing::warn!("the arm cannot be reconstructed for this game: {e}"),
        }
    }
}

/// The longest reach whose scoring the haptic thread prepares before its loop, s: a longer one
/// plans its SPARC transform in the tick it ends (once per transform length).
const PREPARED_REACH_S: f64 = 8.0;

/// Runs the haptic loop until `shared.stop` is set. `client` sends to the device; `state` is the
/// client's state stream. While a recorder is given ([`HapticCommand::Record`]) it receives every
/// state, tick, command, event and snapshot (never blocking). The thread first asks for the
/// scheduling class `priority`.
pub fn run_haptic_loop(
    shared: &HapticShared,
    client: &DeviceClient,
    state: &mpsc::Receiver<DeviceStateMsg>,
    stats: &ArrayQueue<HapticStats>,
    mut arm: ArmSetup,
    priority: RealtimePolicy,
) {
    let mut recorder: Option<RecorderHandle> = None;
    let clock = rehab_device::timekeeping::MonotonicClock::new();
    rehab_device::timekeeping::set_timer_slack(1_000);
    let realtime =
        rehab_device::thread_priority::apply_realtime_policy(priority, "the haptic thread");
    // Sleep, then spin to the deadline only where a core is spare (`default_spin`).
    let spin = rehab_device::timekeeping::default_spin();
    let dt = 1.0 / HAPTIC_RATE_HZ;
    // A reach is scored in the tick it ends: its SPARC's transforms planned and buffers sized here.
    rehab_games::metrics::smoothness::prepare_sparc(
        (PREPARED_REACH_S * HAPTIC_RATE_HZ) as usize,
        rehab_games::metrics::hand::HandOptions::default().sparc,
    );
    let mut core = HapticCore::default();
    let mut sequence = 0_u64;
    let mut next = clock.now();
    let mut latest: Option<DeviceStateMsg> = None;
    let mut since_snapshot = f64::INFINITY;
    let mut since_plot = f64::INFINITY;
    let mut period = HapticStats {
        realtime,
        ..HapticStats::default()
    };
    let mut work_sum = 0.0;
    let mut assistance_latch = AssistanceLatch::default();
    let mut cues = sound::CueStage::default();
    // The tick's events, in a buffer kept across ticks (no allocation once it has grown).
    let mut tick_events: Vec<GameEvent> = Vec::with_capacity(64);
    while !shared.stop.load(Ordering::Relaxed) {
        next += dt;
        let woke = clock.wait_until(next, spin);
        let lateness = woke - next;
        period.ticks += 1;
        period.lateness_max = period.lateness_max.max(lateness);
        if lateness > dt {
            period.overruns += 1;
            // Do not try to catch up a burst of missed ticks: start again from now.
            next = woke;
        }
        let haptic_time = core.time();
        shared
            .time_ns
            .store((haptic_time * 1e9) as u64, Ordering::Relaxed);
        while let Some(c) = shared.commands.pop() {
            if let HapticCommand::Record(handle) = c {
                // Dropping the previous handle releases the recorder to close its file.
                recorder = handle;
                if let Some(r) = &recorder {
                    r.set_origin(haptic_time);
                    // The state the next tick may use if no newer one arrives.
                    if let Some(s) = latest {
                        r.record(haptic_time, Record::State(s));
                    }
                    // The modes in force, so a replay starts from the same ones.
                    for c in [
                        HapticCommand::AutoPlay(core.auto_play),
                        HapticCommand::Pause(core.paused),
                    ] {
                        if let Some(record) = c.as_record() {
                            r.record(haptic_time, record);
                        }
                    }
                }
                continue;
            }
            if let (Some(r), Some(record)) = (&recorder, c.as_record()) {
                r.record(haptic_time, record);
            }
            if let HapticCommand::PatientLimbs(limbs) = c {
                arm.limbs = limbs;
                continue;
            }
            if let HapticCommand::Start(game) = &c {
                arm.follow(game.arm());
                cues.restart();
            }
            core.apply(c);
        }
        let recorder = recorder.as_ref();
        let mut fresh = false;
        while let Ok(s) = state.try_recv() {
            let joints = arm.tracker.as_mut().map(|t| t.step(&s));
            if let Some(r) = recorder {
                r.record(haptic_time, Record::State(s));
                if let Some(j) = joints {
                    r.record(haptic_time, Record::ArmJoints(j));
                }
            }
            latest = Some(s);
            fresh = true;
        }
        let tick = core.tick(latest.as_ref(), dt);
        sequence += 1;
        if let Some(r) = recorder {
            r.record(
                haptic_time,
                Record::Tick {
                    tick: sequence,
                    state_sequence: latest.as_ref().map_or(0, |s| s.sequence),
                },
            );
        }
        let sent = match proxy_command(&tick.output, sequence) {
            Some(p) => {
                let msg = ProxyCommandMsg::from_command(&p);
                if let Some(r) = recorder {
                    r.record(haptic_time, Record::Proxy(msg));
                }
                client.send_proxy(&msg)
            }
            None => client.heartbeat(sequence),
        };
        if let Some(msg) = assistance_latch.message(tick.output.assistance.as_ref(), sequence) {
            if let Some(r) = recorder {
                r.record(haptic_time, Record::Assistance(msg));
            }
            let _ = client.send_assistance(&msg);
        }
        if let Some(aim) = tick.patient_aim {
            // The device takes one entry per axis it has (a 2-DOF planar robot has no z).
            let dof = latest.as_ref().map_or(3, |s| (s.dof as usize).clamp(1, 3));
            let _ = client.patient_target(&aim[..dof], Some(1.5));
        }
        if sent.is_err() {
            shared.dropped.fetch_add(1, Ordering::Relaxed);
        }
        tick_events.extend(core.take_events());
        cues.step(haptic_time, &tick_events, &core, shared, recorder);
        for e in tick_events.drain(..) {
            if let Some(r) = recorder {
                r.record(haptic_time, Record::Event(e.clone()));
            }
            if shared.events.force_push(e).is_some() {
                shared.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
        since_plot += dt;
        if fresh
            && since_plot >= 1.0 / PLOT_RATE_HZ
            && let Some(s) = &latest
        {
            since_plot = 0.0;
            let three = |v: &[f64; 6]| [v[0], v[1], v[2]];
            let point = PlotPoint {
                time: s.time,
                position: three(&s.position),
                velocity: three(&s.velocity),
                measured_force: three(&s.measured_force),
                rendered_force: three(&s.rendered_force),
                reference: tick
                    .output
                    .assistance
                    .as_ref()
                    .map(|a| a.reference_position),
            };
            if shared.plot.force_push(point).is_some() {
                shared.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
        since_snapshot += dt;
        if since_snapshot >= 1.0 / SNAPSHOT_RATE_HZ {
            since_snapshot = 0.0;
            let mut snapshot = core.snapshot();
            snapshot.arm = arm.tracker.as_ref().map(|t| ArmSnapshot {
                segments: t.segments(),
                measured_swivel: t.measured_swivel(),
            });
            if let Some(r) = recorder {
                r.record(haptic_time, Record::Scene(Arc::clone(&snapshot.scene)));
            }
            if shared.snapshots.force_push(snapshot).is_some() {
                shared.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
        work_sum += clock.now() - woke;
        if period.ticks.is_multiple_of(1000) {
            period.work_mean = work_sum / period.ticks as f64;
            let _ = stats.force_push(period);
        }
    }
}
