//! The protocol's messages: CDR ones at the loop's rate, JSON ones at low rates.

use super::PROTOCOL_VERSION;
use crate::control_loop::{
    AssistanceCommand, ConstraintPlane, MAX_PLANES, ProxyCommand, SafetyCause, SafetyState,
    StateSample,
};
use crate::profile::MAX_DOF;
use serde::{Deserialize, Serialize};

/// A change of one of the device's operator inputs (JSON on `input`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Device time, s.
    pub time: f64,
    /// Which input (`user_button`).
    pub input: String,
    /// Pressed (true) or released.
    pub pressed: bool,
}

/// Device state, every tick (CDR). Arrays have [`MAX_DOF`] entries; the first `dof` are used.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DeviceStateMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Degrees of freedom in use.
    pub dof: u32,
    /// Tick counter (no gaps unless samples were dropped).
    pub sequence: u64,
    /// Device time since start, s.
    pub time: f64,
    /// Position per axis, m or rad.
    pub position: [f64; MAX_DOF],
    /// Velocity, m/s or rad/s.
    pub velocity: [f64; MAX_DOF],
    /// Person's force on the handle, N or N·m.
    pub measured_force: [f64; MAX_DOF],
    /// Environment force rendered (coupling + planes), N or N·m.
    pub rendered_force: [f64; MAX_DOF],
    /// Motor command, N or N·m.
    pub motor_force: [f64; MAX_DOF],
    /// Coupling fade factor, 0–1.
    pub coupling_gain: f64,
    /// Age of the proxy state used, s (1e9 when none).
    pub proxy_age: f64,
    /// Sequence number of the last proxy command applied.
    pub proxy_sequence: u64,
    /// [`SafetyState`] as u8.
    pub safety_state: u8,
    /// [`SafetyCause`] as u8.
    pub safety_cause: u8,
    /// 1 when an accelerometer on the upper arm is fitted and read this tick, else 0 (version 2).
    pub accelerometer: u8,
    /// Its radial acceleration (along the upper arm towards the shoulder; +g with the arm hanging
    /// still), m/s²; 0 without one (version 2).
    pub upper_arm_acceleration: f64,
}

/// [`DeviceStateMsg`] as protocol version 1 wrote it (no accelerometer): read from recordings
/// made before version 2, never accepted live.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct DeviceStateMsgV1 {
    version: u32,
    dof: u32,
    sequence: u64,
    time: f64,
    position: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    measured_force: [f64; MAX_DOF],
    rendered_force: [f64; MAX_DOF],
    motor_force: [f64; MAX_DOF],
    coupling_gain: f64,
    proxy_age: f64,
    proxy_sequence: u64,
    safety_state: u8,
    safety_cause: u8,
}

impl DeviceStateMsg {
    /// Decodes a state message of this protocol version, refusing another version by name (an
    /// older or newer device) — what a live reader uses.
    pub fn decode(bytes: &[u8]) -> Result<Self, super::MessageError> {
        // The version first: another version's layout may not even decode as this one.
        if let Some(v) = cdr_version(bytes) {
            super::check_version("state", v)?;
        }
        let m: Self = super::decode_cdr(bytes, "state")?;
        super::check_version("state", m.version)?;
        Ok(m)
    }

    /// Decodes a state message of this version or of version 1 (a recording made before the
    /// accelerometer: read with none) — what a recording's reader uses.
    pub fn decode_recorded(bytes: &[u8]) -> Result<Self, super::MessageError> {
        if cdr_version(bytes) == Some(1) {
            let v: DeviceStateMsgV1 = super::decode_cdr(bytes, "state")?;
            return Ok(Self {
                version: v.version,
                dof: v.dof,
                sequence: v.sequence,
                time: v.time,
                position: v.position,
                velocity: v.velocity,
                measured_force: v.measured_force,
                rendered_force: v.rendered_force,
                motor_force: v.motor_force,
                coupling_gain: v.coupling_gain,
                proxy_age: v.proxy_age,
                proxy_sequence: v.proxy_sequence,
                safety_state: v.safety_state,
                safety_cause: v.safety_cause,
                accelerometer: 0,
                upper_arm_acceleration: 0.0,
            });
        }
        Self::decode(bytes)
    }

    /// The first three axes of `v` (one of this message's arrays), zero beyond the device's
    /// axes: a point or a vector in the device's x, y, z (m, m/s or N; a rotary axis's rad
    /// as it is).
    pub fn xyz(&self, v: &[f64; MAX_DOF]) -> [f64; 3] {
        std::array::from_fn(|i| if i < self.dof as usize { v[i] } else { 0.0 })
    }

    /// From a loop sample.
    pub fn from_sample(s: &StateSample, dof: usize) -> Self {
        Self {
            version: PROTOCOL_VERSION,
            dof: dof as u32,
            sequence: s.sequence,
            time: s.time,
            position: s.position,
            velocity: s.velocity,
            measured_force: s.measured_force,
            rendered_force: s.rendered_force,
            motor_force: s.motor_force,
            coupling_gain: s.coupling_gain,
            proxy_age: if s.proxy_age.is_finite() {
                s.proxy_age
            } else {
                1e9
            },
            proxy_sequence: s.proxy_sequence,
            safety_state: s.safety as u8,
            safety_cause: s.cause as u8,
            accelerometer: u8::from(s.upper_arm_acceleration.is_some()),
            upper_arm_acceleration: s.upper_arm_acceleration.unwrap_or(0.0),
        }
    }

    /// The accelerometer's reading, if one is fitted, m/s².
    pub fn upper_arm_acceleration(&self) -> Option<f64> {
        (self.accelerometer == 1 && self.upper_arm_acceleration.is_finite())
            .then_some(self.upper_arm_acceleration)
    }
}

/// The `version` field of a CDR message (its first, after the 4-byte header).
fn cdr_version(bytes: &[u8]) -> Option<u32> {
    bytes
        .get(4..8)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
}

/// The arm's seven joint angles at one device tick (CDR): a simulated patient's truth on
/// `sim/arm_truth`, and the app's reconstruction in a recording (`/arm/joints`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ArmJointsMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// 1 when the swivel angle was measured (an accelerometer), 0 when estimated; 1 for truth.
    pub measured_swivel: u32,
    /// The device tick's sequence number.
    pub sequence: u64,
    /// The device's time at that tick, s.
    pub time: f64,
    /// Shoulder abduction, flexion, rotation, elbow flexion, forearm pronation, wrist deviation,
    /// wrist flexion, rad (004 §4.2.1).
    pub joints: [f64; 7],
    /// The swivel angle, rad (004 eq. 4.7, V̂ down: 0 with the elbow at its lowest).
    pub swivel: f64,
}

impl ArmJointsMsg {
    /// Decodes and checks the version.
    pub fn decode(bytes: &[u8]) -> Result<Self, super::MessageError> {
        let m: Self = super::decode_cdr(bytes, "arm joints")?;
        super::check_version("arm joints", m.version)?;
        Ok(m)
    }
}

/// A contact plane in a proxy command (CDR, `rehab_msgs/Plane`): the control loop's own
/// [`ConstraintPlane`], one type on the wire and in the loop.
pub type PlaneMsg = ConstraintPlane;

/// The proxy's state and constraints (CDR), from the controlling app at its haptic rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProxyCommandMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Planes in use (0–4).
    pub plane_count: u32,
    /// Sender's sequence number.
    pub sequence: u64,
    /// Proxy position.
    pub position: [f64; MAX_DOF],
    /// Proxy velocity.
    pub velocity: [f64; MAX_DOF],
    /// Coupling stiffness.
    pub coupling_stiffness: f64,
    /// Coupling damping.
    pub coupling_damping: f64,
    /// Planes; entries past `plane_count` are ignored.
    pub planes: [PlaneMsg; MAX_PLANES],
}

impl ProxyCommandMsg {
    /// The wire message of a proxy command.
    pub fn from_command(c: &ProxyCommand) -> Self {
        let mut planes = [PlaneMsg::default(); MAX_PLANES];
        for (out, p) in planes.iter_mut().zip(c.planes.iter().take(c.plane_count)) {
            *out = PlaneMsg {
                normal: p.normal,
                offset: p.offset,
                stiffness: p.stiffness,
            };
        }
        Self {
            version: PROTOCOL_VERSION,
            plane_count: c.plane_count.min(MAX_PLANES) as u32,
            sequence: c.sequence,
            position: c.position,
            velocity: c.velocity,
            coupling_stiffness: c.coupling_stiffness,
            coupling_damping: c.coupling_damping,
            planes,
        }
    }
}

/// Assist-as-needed (CDR): the dead-band law the device renders from its fresh position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AssistanceMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// 1 = assist, 0 = stop assisting.
    pub enabled: u32,
    /// Sender's sequence number.
    pub sequence: u64,
    /// Minimum-jerk reference x_m,j now.
    pub reference_position: [f64; MAX_DOF],
    /// Its velocity.
    pub reference_velocity: [f64; MAX_DOF],
    /// Start x_i.
    pub start: [f64; MAX_DOF],
    /// Target x_f.
    pub target: [f64; MAX_DOF],
    /// k, N/m or N·m/rad.
    pub stiffness: f64,
    /// d, N·s/m or N·m·s/rad.
    pub damping: f64,
    /// Side-spring stiffness per axis (axes whose start equals the target).
    pub side_stiffness: [f64; MAX_DOF],
}

impl AssistanceMsg {
    /// The wire message of an assistance command (`None`: stop assisting).
    pub fn from_command(c: Option<&AssistanceCommand>, sequence: u64) -> Self {
        match c {
            Some(c) => Self {
                version: PROTOCOL_VERSION,
                enabled: 1,
                sequence,
                reference_position: c.reference_position,
                reference_velocity: c.reference_velocity,
                start: c.start,
                target: c.target,
                stiffness: c.stiffness,
                damping: c.damping,
                side_stiffness: c.side_stiffness,
            },
            None => Self {
                version: PROTOCOL_VERSION,
                enabled: 0,
                sequence,
                reference_position: [0.0; MAX_DOF],
                reference_velocity: [0.0; MAX_DOF],
                start: [0.0; MAX_DOF],
                target: [0.0; MAX_DOF],
                stiffness: 0.0,
                damping: 0.0,
                side_stiffness: [0.0; MAX_DOF],
            },
        }
    }
}

/// Heartbeat (and ping) (CDR).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeartbeatMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Sender's sequence number.
    pub sequence: u64,
    /// Sender's clock, s (echoed back in a pong).
    pub sender_time: f64,
}

/// Control actions (JSON): `{"version": 2, "action": "arm"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum ControlAction {
    /// Start rendering the coupling (needs a heartbeat within the watchdog timeout).
    Arm,
    /// Stop rendering and hold.
    Disarm,
    /// Clear a latched stop or fault.
    Reset,
    /// New admittance gains, checked against the profile's bounds.
    SetAdmittance {
        /// kg or kg·m².
        mass: f64,
        /// N·s/m or N·m·s/rad.
        damping: f64,
        /// N/m or N·m/rad.
        stiffness: f64,
    },
}

/// A control message (JSON).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// What to do.
    #[serde(flatten)]
    pub action: ControlAction,
}

/// A target for the simulated device's virtual patient (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatientTargetMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Target per axis (`dof` entries), m or rad.
    pub target: Vec<f64>,
    /// Planned movement time, s (the preset's when absent).
    #[serde(default)]
    pub movement_time: Option<f64>,
}

/// An emergency stop (JSON). Any payload on an e-stop key stops the device, even one that does not
/// parse: this shape only adds who and why to the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmergencyStopMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Who pressed it.
    pub source: String,
    /// Why.
    #[serde(default)]
    pub reason: String,
}

/// Safety status (JSON), on change and once a second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Device time, s.
    pub time: f64,
    /// `idle`, `armed`, `stopping`, `stopped` or `fault` in the JSON.
    pub state: SafetyState,
    /// Numeric state (as in the state message).
    pub state_code: u8,
    /// Numeric cause.
    pub cause_code: u8,
    /// The cause, for people.
    pub cause: String,
    /// The endpoint off loopback the device listens on without TLS (`--insecure-network`):
    /// anyone on that network can command it. Absent when it listens on loopback only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub insecure_listen: Option<String>,
}

impl StatusMsg {
    /// From the loop's state.
    pub fn new(time: f64, state: SafetyState, cause: SafetyCause) -> Self {
        Self {
            version: PROTOCOL_VERSION,
            time,
            state,
            state_code: state as u8,
            cause_code: cause as u8,
            cause: cause.describe().to_owned(),
            insecure_listen: None,
        }
    }
}

/// Loop statistics (JSON), once a second; durations in s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StatsMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Configured rate, Hz.
    pub rate_hz: f64,
    /// Ticks since start.
    pub ticks: u64,
    /// Ticks that started a period or more late.
    pub overruns: u64,
    /// Lateness p50.
    pub lateness_p50: f64,
    /// Lateness p99.
    pub lateness_p99: f64,
    /// Lateness p99.9.
    pub lateness_p999: f64,
    /// Lateness max.
    pub lateness_max: f64,
    /// Mean work per tick.
    pub work_mean: f64,
    /// Max work per tick.
    pub work_max: f64,
    /// State samples the publisher dropped (queue full).
    pub samples_dropped: u64,
    /// Commands refused because the loop's queue was full.
    pub commands_dropped: u64,
    /// Rendered forces clipped by the force limit.
    pub force_limited: u64,
    /// Ticks the passivity controller acted.
    pub passivity_active: u64,
    /// Sensor dropouts.
    pub dropouts: u64,
}

/// A refused command (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RejectedMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// The key it came on.
    pub key: String,
    /// Why.
    pub reason: String,
}

/// What the station's app says of its session for the ward (JSON, on `cmd/summary`, at most
/// 10 Hz): the device adds its own safety state and publishes the station's [`StationSummaryMsg`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionSummaryMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// The patient's pseudonymous id (never a name).
    pub patient: String,
    /// The exercise or plan being played (empty when none is chosen).
    pub exercise: String,
    /// `idle` (no session), `playing`, `paused`, `resting` or `done`.
    pub activity: String,
    /// Items (targets, repetitions) done so far.
    pub done: u32,
    /// Items in the exercise (0 when it has no count).
    pub total: u32,
    /// Seconds since the session started.
    pub elapsed: f64,
    /// The virtual assistant alerts that the patient has not moved or pushed for a while.
    pub idle_alert: bool,
}

/// A station's summary for the ward (JSON, `summary`, 10 Hz): the device's safety state and the
/// app's [`SessionSummaryMsg`], so one small message makes a card of the therapist's ward view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StationSummaryMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Device time of its latest status (on a change of state and once a second), s.
    pub time: f64,
    /// The device's safety state.
    pub state: SafetyState,
    /// Its cause, for people.
    pub cause: String,
    /// The app's part; absent when no app has said anything for 2 s (none is connected).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub session: Option<SessionSummaryMsg>,
}

/// What a session request asks of the station's app.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionAction {
    /// Start the session the station's console has ready (the patient's prescribed exercise).
    Start,
    /// Pause the game.
    Pause,
    /// Resume it.
    Resume,
    /// End the session (recorded and kept, as the console's Stop).
    Stop,
}

/// A request to the station's app about its session (JSON), from a console on the ward
/// (`cmd/session`); the device hands it to its app on `session`. The station's own STOP wins: a
/// start is refused while the robot is stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionRequestMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// What to do.
    pub action: SessionAction,
    /// Who asks (a console's certificate name), for the station's log.
    pub source: String,
}

/// One block of surface EMG (CDR on `emg`, about 50 a second): `channels` samples per scan,
/// interleaved, electrode volts; scan `k` of the block was taken at `time + k / rate_hz`. The
/// montage (channel names, muscles, gains) is the `emg/montage` queryable's reply.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EmgBlockMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Channels per scan.
    pub channels: u32,
    /// Index of the block's first scan since the acquisition began (a gap is scans lost).
    pub first_scan: u64,
    /// Device time of the first scan, s.
    pub time: f64,
    /// Scans per second, Hz.
    pub rate_hz: f64,
    /// Scans lost since the acquisition began, up to this block.
    pub lost_scans: u64,
    /// Electrode volts, `channels` per scan.
    pub samples: Vec<f32>,
}

impl EmgBlockMsg {
    /// From a block of the acquisition.
    pub fn from_block(b: &crate::emg::EmgBlock, rate_hz: f64) -> Self {
        Self {
            version: PROTOCOL_VERSION,
            channels: u32::from(b.channels),
            first_scan: b.first_scan,
            time: b.time,
            rate_hz,
            lost_scans: b.lost_scans,
            samples: b.samples().to_vec(),
        }
    }

    /// Scans in the block.
    pub fn scans(&self) -> usize {
        self.samples.len() / (self.channels.max(1) as usize)
    }
}

/// The reply of the `emg/montage` queryable (JSON): the device's EMG montage, or none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmgMontageMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// The montage; `null` when the device has no EMG.
    pub montage: Option<crate::emg::EmgMontage>,
}
