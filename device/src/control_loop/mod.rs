//! One tick of the device's control loop, as a pure function of the loop's own state, a sensor
//! reading and the commands received: read sensors → references → control → safety → actuators
//! → publish, one method per stage (`stages`). The thread that runs it at a fixed rate is in [`crate::runner`]; this part has no
//! clock, no I/O and no allocation, so it is tested tick by tick.
//!
//! Control: the admittance model (from `rehab-physics`) is driven by the person's measured force,
//! the coupling force to the app's proxy (computed here from the device's own fresh position,
//! so the network delays only the proxy) with its contact planes, and the soft workspace boundary;
//! the outer PD loop renders it. The rendered environment force passes the passivity controller
//! and the force limit.
//!
//! Safety: a state machine. The device starts [`SafetyState::Idle`] and runs the coupling only
//! when [`SafetyState::Armed`]. The watchdog drops it back to idle; stop conditions bring an armed
//! device to rest with a controlled deceleration ([`SafetyState::Stopping`], at most
//! [`ControlLoop::max_stop_time`]) and latch [`SafetyState::Stopped`]; sensor faults latch
//! [`SafetyState::Fault`] with the motor off at once. Stops and faults need an explicit reset, and
//! then an explicit arm.
//!
//! The power stage is enabled only while armed and during a controlled stop (a stop category 1 of
//! IEC 60204-1: powered deceleration, then power off). **Idle means the amplifier is off**: every
//! robot here is backdrivable, so with no active force the handle moves freely under the
//! patient's or therapist's hand against only its own friction and inertia, which is the state a
//! person can always get out of; a powered hold with nobody controlling the device is not. (A
//! gravity-loaded rotary axis, the wrist module's, gets no gravity compensation while idle.)

mod stages;

use crate::profile::{DeviceProfile, MAX_DOF};
use rehab_physics::{
    AdmittanceModel, AdmittanceParams, AdmittanceState, OutOfRange, ParameterError,
    PassivityController, PassivityParams, PassivityState,
};

/// Largest number of contact planes in one proxy command.
pub const MAX_PLANES: usize = rehab_physics::haptic_world::MAX_CONTACT_PLANES;

/// A contact constraint at the proxy: free space is `normal·x ≥ offset`; behind it a spring of
/// `stiffness` pushes back along `normal` (units of the axes). Also the protocol's `PlaneMsg`
/// (its CDR layout: `docs/msg/Plane.msg`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ConstraintPlane {
    /// Unit normal pointing into free space (first `dof` entries used).
    pub normal: [f64; MAX_DOF],
    /// Plane offset, m (or rad).
    pub offset: f64,
    /// Stiffness, N/m (or N·m/rad).
    pub stiffness: f64,
}

/// The app's proxy: its state, the coupling gains and the planes it touches.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProxyCommand {
    /// Sequence number from the sender.
    pub sequence: u64,
    /// Proxy position.
    pub position: [f64; MAX_DOF],
    /// Proxy velocity.
    pub velocity: [f64; MAX_DOF],
    /// Coupling stiffness.
    pub coupling_stiffness: f64,
    /// Coupling damping.
    pub coupling_damping: f64,
    /// Contact planes (the first `plane_count`).
    pub planes: [ConstraintPlane; MAX_PLANES],
    /// Number of planes in use.
    pub plane_count: usize,
}

impl ProxyCommand {
    /// The command for one frame of the app's haptic world: the proxy's state, the coupling
    /// gains and its contact planes, on the first three axes (the world is Cartesian, x y z).
    pub fn from_haptic_frame(frame: &rehab_physics::HapticFrame, sequence: u64) -> Self {
        let mut command = Self {
            sequence,
            coupling_stiffness: frame.coupling.stiffness,
            coupling_damping: frame.coupling.damping,
            ..Self::default()
        };
        command.position[..3].copy_from_slice(&frame.proxy_position);
        command.velocity[..3].copy_from_slice(&frame.proxy_velocity);
        let planes = frame.planes();
        for (out, plane) in command.planes.iter_mut().zip(planes) {
            out.normal[..3].copy_from_slice(&plane.normal);
            out.offset = plane.offset;
            out.stiffness = plane.stiffness;
        }
        command.plane_count = planes.len().min(MAX_PLANES);
        command
    }
}

/// Assist-as-needed from the game, rendered here from the device's fresh position: the dead-band
/// law of 004 (see `rehab_physics::DeadBandAssistance`) about a moving minimum-jerk reference. It is
/// an intended energy source (it moves the patient), so it is not passed through the passivity
/// controller; it fades with the coupling and counts toward the force limit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AssistanceCommand {
    /// Sender's sequence number.
    pub sequence: u64,
    /// The reference x_m,j when sent (extrapolated with its velocity like the proxy).
    pub reference_position: [f64; MAX_DOF],
    /// Reference velocity.
    pub reference_velocity: [f64; MAX_DOF],
    /// Start of the movement x_i.
    pub start: [f64; MAX_DOF],
    /// Target x_f.
    pub target: [f64; MAX_DOF],
    /// k, N/m.
    pub stiffness: f64,
    /// d, N·s/m.
    pub damping: f64,
    /// Side-spring stiffness per axis for axes whose start equals the target, N/m.
    pub side_stiffness: [f64; MAX_DOF],
}

/// Who asked for an emergency stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSource {
    /// A zenoh message from a participant (the app's stop button, a therapist's console).
    Message,
    /// The device-side input.
    Button,
}

/// A command, already validated, handed to the loop.
// Queue slots are fixed-size and preallocated; boxing the proxy would allocate per command.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopCommand {
    /// New proxy state (also counts as a heartbeat).
    Proxy(ProxyCommand),
    /// The controlling app is alive.
    Heartbeat,
    /// Start rendering the coupling (needs a fresh heartbeat and no latched stop).
    Arm,
    /// Stop rendering the coupling and hold.
    Disarm,
    /// Clear a latched stop or fault (back to idle).
    Reset,
    /// Emergency stop.
    EmergencyStop(StopSource),
    /// New admittance parameters (already checked against the profile's bounds).
    SetAdmittance(AdmittanceParams),
    /// Assistance from the game (also counts as a heartbeat).
    Assistance(AssistanceCommand),
    /// No more assistance.
    ClearAssistance,
}

/// Safety state, as published (its number in the state message, its name in the status JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum SafetyState {
    /// Damped hold, no coupling: waiting to be armed.
    #[default]
    Idle = 0,
    /// Rendering the coupling.
    Armed = 1,
    /// Decelerating to rest after a stop condition.
    Stopping = 2,
    /// At rest, no active force, latched until reset.
    Stopped = 3,
    /// A sensor fault: motor off, latched until reset.
    Fault = 4,
}

impl SafetyState {
    /// The name in the status message and the logs: `idle`, `armed`, `stopping`, `stopped`,
    /// `fault`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Armed => "armed",
            Self::Stopping => "stopping",
            Self::Stopped => "stopped",
            Self::Fault => "fault",
        }
    }

    /// Stopping, stopped or in a fault: the device brought the patient to rest and waits for a
    /// reset.
    pub fn is_stopped(self) -> bool {
        matches!(self, Self::Stopping | Self::Stopped | Self::Fault)
    }
}

/// A state compares equal to its name (`state == "armed"`), as the status JSON writes it.
impl PartialEq<str> for SafetyState {
    fn eq(&self, other: &str) -> bool {
        self.name() == other
    }
}

impl PartialEq<&str> for SafetyState {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

impl std::fmt::Display for SafetyState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why the safety state last changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum SafetyCause {
    /// Nothing happened.
    #[default]
    None = 0,
    /// No heartbeat or proxy command within the timeout.
    Watchdog = 1,
    /// An emergency-stop message.
    StopMessage = 2,
    /// The device-side stop input.
    StopButton = 3,
    /// Interaction force above the limit.
    ForceLimit = 4,
    /// Speed above the limit.
    VelocityLimit = 5,
    /// Past the soft boundary toward the hard stop.
    RangeOfMotion = 6,
    /// The limb is no longer attached (presence sensor, breakaway).
    PresenceLost = 7,
    /// A sensor read NaN or infinity.
    SensorNotFinite = 8,
    /// A position jumped more than physically possible in one tick.
    SensorSpike = 9,
    /// The encoder did not move while the motor pushed.
    EncoderStuck = 10,
    /// The sensors stopped answering.
    SensorDropout = 11,
    /// Armed by a command.
    Armed = 12,
    /// Disarmed or reset by a command.
    Commanded = 13,
    /// A limit switch at an end of travel.
    LimitSwitch = 14,
    /// A sensor read outside its valid range.
    SensorOutOfRange = 15,
    /// The connection to the hardware (the DAQ) was lost.
    ConnectionLost = 16,
    /// A request to the hardware timed out.
    RequestTimeout = 17,
}

impl SafetyCause {
    /// A short description for people.
    pub fn describe(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Watchdog => {
                "watchdog: no heartbeat or proxy command from the controlling app within the timeout"
            }
            Self::StopMessage => "emergency stop message",
            Self::StopButton => "device stop button",
            Self::ForceLimit => "interaction force above the limit",
            Self::VelocityLimit => "speed above the limit",
            Self::RangeOfMotion => "range-of-motion limit reached",
            Self::PresenceLost => "limb not attached (presence sensor)",
            Self::SensorNotFinite => "sensor read NaN or infinity",
            Self::SensorSpike => "sensor spike: position jumped",
            Self::EncoderStuck => "encoder stuck while the motor pushed",
            Self::SensorDropout => "sensors stopped answering",
            Self::LimitSwitch => "limit switch at the end of travel",
            Self::SensorOutOfRange => "a sensor read outside its valid range",
            Self::ConnectionLost => "the connection to the DAQ was lost",
            Self::RequestTimeout => "a request to the DAQ timed out",
            Self::Armed => "armed",
            Self::Commanded => "commanded",
        }
    }
}

/// One published state sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateSample {
    /// Tick counter.
    pub sequence: u64,
    /// Device time, s since start.
    pub time: f64,
    /// Measured position.
    pub position: [f64; MAX_DOF],
    /// Estimated velocity.
    pub velocity: [f64; MAX_DOF],
    /// Person's force (force sensor).
    pub measured_force: [f64; MAX_DOF],
    /// Environment force rendered (coupling + planes, after passivity and limits).
    pub rendered_force: [f64; MAX_DOF],
    /// Motor command.
    pub motor_force: [f64; MAX_DOF],
    /// Safety state.
    pub safety: SafetyState,
    /// Its cause.
    pub cause: SafetyCause,
    /// Coupling fade factor, 0–1.
    pub coupling_gain: f64,
    /// Age of the proxy state used, s (infinite when none).
    pub proxy_age: f64,
    /// Sequence number of the last proxy command applied.
    pub proxy_sequence: u64,
    /// The upper arm's radial acceleration this tick's reading carried, m/s² (an accelerometer
    /// fitted).
    pub upper_arm_acceleration: Option<f64>,
    /// A simulated patient's true arm at this tick (set by the runner from the device).
    pub arm_truth: Option<crate::driver::ArmTruth>,
}

/// Counters the loop keeps for statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopCounters {
    /// Rendered forces clipped by the force limit.
    pub force_limited: u64,
    /// Ticks where the passivity controller added damping.
    pub passivity_active: u64,
    /// Sensor dropouts.
    pub dropouts: u64,
    /// Commands applied.
    pub commands: u64,
}

/// The loop's state.
#[derive(Debug, Clone)]
pub struct ControlLoop {
    profile: DeviceProfile,
    dof: usize,
    dt: f64,
    admittance: AdmittanceModel,
    passivity: PassivityController,
    model: [AdmittanceState; MAX_DOF],
    /// Passivity observers of the coupling (relative port) and of the planes (device port).
    passivity_state: [PassivityState; MAX_DOF],
    plane_passivity_state: [PassivityState; MAX_DOF],
    /// The proxy point the coupling used last tick (to observe the proxy's motion).
    previous_proxy_point: Option<[f64; MAX_DOF]>,
    /// The position the control works from: the encoder's reading, moved on by the velocity over
    /// the sensing delay (the reading itself without one).
    position: [f64; MAX_DOF],
    /// The encoder's last reading (the spike, stuck and velocity checks work from it).
    reading: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    /// How old the device's readings are when the loop gets them, s (0; one period for a DAQ
    /// whose reads travel with the previous tick's write).
    sensing_delay: f64,
    motor: [f64; MAX_DOF],
    initialised: bool,
    /// Time since the previous sensor read, s (the period unless the runner says otherwise).
    read_interval: f64,
    proxy: Option<(f64, ProxyCommand)>,
    assistance: Option<(f64, AssistanceCommand)>,
    assistance_previous: [Option<f64>; MAX_DOF],
    last_alive: f64,
    coupling_gain: f64,
    state: SafetyState,
    cause: SafetyCause,
    stuck_since: [Option<(f64, f64)>; MAX_DOF],
    /// When the current controlled stop began, s.
    stopping_since: f64,
    consecutive_dropouts: u32,
    sequence: u64,
    time: f64,
    /// Counters.
    pub counters: LoopCounters,
}

/// Velocity estimate low-pass cut-off, Hz.
const VELOCITY_CUTOFF: f64 = 100.0;
/// Consecutive dropouts that latch a fault.
const DROPOUT_LIMIT: u32 = 3;

impl ControlLoop {
    /// A loop for `profile` at period `dt` (s). The profile's outer PD gains are checked at this
    /// period (the rate the loop will actually run at): a period at which they are unstable is
    /// refused with the numbers ([`DeviceProfile::check_rate`]).
    pub fn new(profile: DeviceProfile, dt: f64) -> Result<Self, ParameterError> {
        profile
            .check_rate(1.0 / dt)
            .map_err(|e| ParameterError::Inconsistent(e.to_string()))?;
        let admittance = AdmittanceModel::new(profile.admittance(), dt)?;
        let passivity = PassivityController::new(PassivityParams {
            dt,
            ..PassivityParams::default()
        })?;
        let dof = profile.dof().min(MAX_DOF);
        Ok(Self {
            profile,
            dof,
            dt,
            admittance,
            passivity,
            model: [AdmittanceState::default(); MAX_DOF],
            passivity_state: [PassivityState::default(); MAX_DOF],
            plane_passivity_state: [PassivityState::default(); MAX_DOF],
            previous_proxy_point: None,
            position: [0.0; MAX_DOF],
            reading: [0.0; MAX_DOF],
            velocity: [0.0; MAX_DOF],
            sensing_delay: 0.0,
            motor: [0.0; MAX_DOF],
            initialised: false,
            read_interval: dt,
            proxy: None,
            assistance: None,
            assistance_previous: [None; MAX_DOF],
            last_alive: f64::NEG_INFINITY,
            coupling_gain: 0.0,
            state: SafetyState::Idle,
            cause: SafetyCause::None,
            stuck_since: [None; MAX_DOF],
            stopping_since: 0.0,
            consecutive_dropouts: 0,
            sequence: 0,
            time: 0.0,
            counters: LoopCounters::default(),
        })
    }

    /// Says how old the device's readings are when they arrive, s (a pipelined DAQ: one
    /// period). The loop then works from the position predicted to now, `x + v·delay` (a
    /// first-order predictor on the filtered velocity), so the coupling, the planes, the boundary
    /// and the PD see the handle where it is rather than where it was: a force computed from a
    /// position one period old lags it, which acts as a negative damping of `K·delay` on a spring
    /// of stiffness `K`. Refused outside 0 to two periods.
    pub fn set_sensing_delay(&mut self, delay: f64) -> Result<(), ParameterError> {
        OutOfRange::check("sensing delay", delay, 0.0, 2.0 * self.dt, "s")?;
        self.sensing_delay = delay;
        Ok(())
    }

    /// The sensing delay the loop compensates, s.
    pub fn sensing_delay(&self) -> f64 {
        self.sensing_delay
    }

    /// The profile.
    pub fn profile(&self) -> &DeviceProfile {
        &self.profile
    }

    /// Current safety state and cause.
    pub fn safety(&self) -> (SafetyState, SafetyCause) {
        (self.state, self.cause)
    }

    /// Device time of the next tick, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    fn enter(&mut self, state: SafetyState, cause: SafetyCause) {
        self.state = state;
        self.cause = cause;
    }

    /// Longest a controlled stop stays powered before the amplifier goes off, s: the time to
    /// decelerate from the speed limit at the profile's deceleration, plus half a second to settle.
    pub fn max_stop_time(&self) -> f64 {
        let s = &self.profile.safety;
        s.max_velocity / s.stop_deceleration + 0.5
    }

    /// Begins a controlled stop of an armed device; an idle one (amplifier already off) latches
    /// stopped at once. Nothing changes when already stopping, stopped or faulted.
    fn stop(&mut self, cause: SafetyCause) {
        match self.state {
            SafetyState::Armed => {
                self.stopping_since = self.time;
                self.enter(SafetyState::Stopping, cause);
            }
            SafetyState::Idle => self.enter(SafetyState::Stopped, cause),
            SafetyState::Stopping | SafetyState::Stopped | SafetyState::Fault => {}
        }
    }

    /// Latches a sensor fault: motor off at once.
    fn fault(&mut self, cause: SafetyCause) {
        if self.state != SafetyState::Fault {
            self.enter(SafetyState::Fault, cause);
        }
    }

    /// Applies one command (received at the current time).
    pub fn apply(&mut self, command: &LoopCommand) {
        self.counters.commands += 1;
        let now = self.time;
        match command {
            LoopCommand::Proxy(p) => {
                self.proxy = Some((now, *p));
                self.last_alive = now;
            }
            LoopCommand::Heartbeat => self.last_alive = now,
            LoopCommand::Assistance(a) => {
                self.assistance = Some((now, *a));
                self.last_alive = now;
            }
            LoopCommand::ClearAssistance => self.assistance = None,
            LoopCommand::Arm => {
                let alive = now - self.last_alive <= self.profile.safety.watchdog_timeout;
                if self.state == SafetyState::Idle && alive {
                    self.passivity_state = [PassivityState::default(); MAX_DOF];
                    self.plane_passivity_state = [PassivityState::default(); MAX_DOF];
                    // The amplifier comes on with the model where the handle is, at rest.
                    self.sync_model_to_measurement();
                    self.enter(SafetyState::Armed, SafetyCause::Armed);
                }
            }
            LoopCommand::Disarm => {
                if self.state == SafetyState::Armed {
                    self.enter(SafetyState::Idle, SafetyCause::Commanded);
                }
            }
            LoopCommand::Reset => {
                if matches!(self.state, SafetyState::Stopped | SafetyState::Fault) {
                    self.stuck_since = [None; MAX_DOF];
                    self.consecutive_dropouts = 0;
                    // The sensor history starts afresh: the next read is taken as it is (a spike
                    // fault compares against the position before the spike otherwise, and trips
                    // again on the first read after the reset).
                    self.initialised = false;
                    self.velocity = [0.0; MAX_DOF];
                    self.sync_model_to_measurement();
                    self.enter(SafetyState::Idle, SafetyCause::Commanded);
                }
            }
            LoopCommand::EmergencyStop(source) => self.stop(match source {
                StopSource::Message => SafetyCause::StopMessage,
                StopSource::Button => SafetyCause::StopButton,
            }),
            LoopCommand::SetAdmittance(params) => {
                if let Ok(model) = AdmittanceModel::new(*params, self.dt) {
                    self.admittance = model;
                }
            }
        }
    }

    fn sync_model_to_measurement(&mut self) {
        for i in 0..self.dof {
            self.model[i] = AdmittanceState {
                position: self.position[i],
                velocity: 0.0,
            };
        }
    }

    /// Tells the loop how long it has been since the previous sensor read, s (the runner measures
    /// it; a real driver's reads can come late). Widens the spike check by the largest speed over
    /// the extra time; without a call the period is assumed.
    pub fn set_read_interval(&mut self, seconds: f64) {
        if seconds.is_finite() && seconds > 0.0 {
            self.read_interval = seconds;
        }
    }
}
