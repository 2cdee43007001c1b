//! The device protocol over zenoh: key expressions, messages, their encoding, and the validation
//! every command passes before it reaches the control loop. `docs/protocol.md` documents the same
//! for people writing clients in other languages; the two are kept in step by the tests here.
//!
//! High-rate messages (state, proxy, heartbeat, ping) are OMG CDR, little-endian, with the 4-byte
//! encapsulation header `00 01 00 00` (what ROS 2 and DDS use). Low-rate messages (control,
//! status, statistics, rejections, e-stop, the profile) are JSON. Every message carries
//! `version` = [`PROTOCOL_VERSION`].

use crate::control_loop::{
    AssistanceCommand, ConstraintPlane, LoopCommand, MAX_PLANES, ProxyCommand, SafetyCause,
    SafetyState, StateSample,
};
use crate::profile::{DeviceProfile, MAX_DOF};
use rehab_physics::{AdmittanceConfig, AdmittanceParams};
use serde::{Deserialize, Serialize};

/// Version of every message; a message with another version is rejected.
pub const PROTOCOL_VERSION: u32 = 1;

/// Key expressions of one device, all under `rehab/device/<id>/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeviceKeys {
    /// The device id.
    pub id: String,
    /// `rehab/device/<id>/state`: [`DeviceStateMsg`] (CDR) every control tick.
    pub state: String,
    /// `rehab/device/<id>/status`: [`StatusMsg`] (JSON) when the safety state changes, and 1 Hz.
    pub status: String,
    /// `rehab/device/<id>/stats`: [`StatsMsg`] (JSON) once a second.
    pub stats: String,
    /// `rehab/device/<id>/cmd/proxy`: [`ProxyCommandMsg`] (CDR) from the controlling app.
    pub proxy: String,
    /// `rehab/device/<id>/cmd/heartbeat`: [`HeartbeatMsg`] (CDR) from the controlling app.
    pub heartbeat: String,
    /// `rehab/device/<id>/cmd/assistance`: [`AssistanceMsg`] (CDR) from the controlling app.
    pub assistance: String,
    /// `rehab/device/<id>/cmd/control`: [`ControlMsg`] (JSON): arm, disarm, reset, gains.
    pub control: String,
    /// `rehab/device/<id>/cmd/patient`: [`PatientTargetMsg`] (JSON), simulated devices only.
    pub patient: String,
    /// `rehab/device/<id>/cmd/ping`: [`HeartbeatMsg`] (CDR) echoed at once on `pong`.
    pub ping: String,
    /// `rehab/device/<id>/pong`: the echo of `ping`.
    pub pong: String,
    /// `rehab/device/<id>/rejected`: [`RejectedMsg`] (JSON) for every command refused.
    pub rejected: String,
    /// `rehab/device/<id>/estop`: emergency stop for this device (any payload stops it).
    pub estop: String,
    /// `rehab/device/<id>/profile`: queryable, replies the profile as JSON.
    pub profile: String,
    /// `rehab/device/<id>/alive`: liveliness token.
    pub alive: String,
    /// `input`: the device's own inputs for the operator (the therapist's button), on change.
    pub input: String,
}

/// `rehab/estop`: emergency stop for every device (any payload stops them).
pub const GLOBAL_ESTOP_KEY: &str = "rehab/estop";

impl DeviceKeys {
    /// The keys of device `id`. Ids are `[A-Za-z0-9_-]+`.
    pub fn new(id: &str) -> Result<Self, String> {
        if id.is_empty()
            || !id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!(
                "device id {id:?} must be non-empty letters, digits, '_' or '-'"
            ));
        }
        let k = |suffix: &str| format!("rehab/device/{id}/{suffix}");
        Ok(Self {
            id: id.to_owned(),
            state: k("state"),
            status: k("status"),
            stats: k("stats"),
            proxy: k("cmd/proxy"),
            heartbeat: k("cmd/heartbeat"),
            assistance: k("cmd/assistance"),
            control: k("cmd/control"),
            patient: k("cmd/patient"),
            ping: k("cmd/ping"),
            pong: k("pong"),
            rejected: k("rejected"),
            estop: k("estop"),
            profile: k("profile"),
            alive: k("alive"),
            input: k("input"),
        })
    }
}

/// Errors decoding or validating a message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MessageError {
    /// The bytes are not a message of this type (truncated, wrong encoding).
    #[error("cannot decode {kind}: {reason}")]
    Decode {
        /// Message type.
        kind: &'static str,
        /// Decoder's message.
        reason: String,
    },
    /// Another protocol version.
    #[error("{kind} has protocol version {got}, this device speaks {PROTOCOL_VERSION}")]
    Version {
        /// Message type.
        kind: &'static str,
        /// Version received.
        got: u32,
    },
    /// A value is NaN, infinite or outside the profile's bounds.
    #[error("{kind}: {field} = {value}: {reason}")]
    Invalid {
        /// Message type.
        kind: &'static str,
        /// Field.
        field: String,
        /// Value received.
        value: f64,
        /// Why it is refused.
        reason: String,
    },
    /// An unknown action or mode.
    #[error("{kind}: {0}", kind = "control")]
    Unknown(String),
    /// A payload larger than its key allows (refused before decoding).
    #[error("payload of {bytes} bytes is larger than the {limit} bytes this key allows")]
    TooLarge {
        /// Size received.
        bytes: usize,
        /// The key's limit.
        limit: usize,
    },
}

/// Largest JSON command (`cmd/control`, `cmd/patient`, an e-stop's who-and-why), bytes.
pub const MAX_JSON_BYTES: usize = 1024;
/// Size of a CDR proxy command, bytes (header + fixed layout, docs/protocol.md).
pub const PROXY_BYTES: usize = 4 + 16 + 8 * (12 + 2 + MAX_PLANES * 8);
/// Size of a CDR assistance command, bytes.
pub const ASSISTANCE_BYTES: usize = 4 + 16 + 8 * (5 * MAX_DOF + 2);
/// Size of a CDR heartbeat or ping, bytes.
pub const HEARTBEAT_BYTES: usize = 4 + 24;

/// The largest payload a device accepts on one of its command keys, bytes: the exact size of the
/// fixed-layout CDR messages, [`MAX_JSON_BYTES`] for JSON ones.
pub fn max_payload(key: &str) -> usize {
    if key.ends_with("/cmd/proxy") {
        PROXY_BYTES
    } else if key.ends_with("/cmd/assistance") {
        ASSISTANCE_BYTES
    } else if key.ends_with("/cmd/heartbeat") || key.ends_with("/cmd/ping") {
        HEARTBEAT_BYTES
    } else {
        MAX_JSON_BYTES
    }
}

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
}

impl DeviceStateMsg {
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
        }
    }
}

/// A contact plane in a proxy command (CDR).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlaneMsg {
    /// Unit normal into free space (first `dof` entries).
    pub normal: [f64; MAX_DOF],
    /// Offset: free space is normal·x ≥ offset.
    pub offset: f64,
    /// Stiffness, N/m or N·m/rad.
    pub stiffness: f64,
}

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

/// Control actions (JSON): `{"version": 1, "action": "arm"}`.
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
    /// `idle`, `armed`, `stopping`, `stopped` or `fault`.
    pub state: String,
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
            state: state_name(state).to_owned(),
            state_code: state as u8,
            cause_code: cause as u8,
            cause: cause.describe().to_owned(),
            insecure_listen: None,
        }
    }
}

/// The name of a safety state.
pub fn state_name(state: SafetyState) -> &'static str {
    match state {
        SafetyState::Idle => "idle",
        SafetyState::Armed => "armed",
        SafetyState::Stopping => "stopping",
        SafetyState::Stopped => "stopped",
        SafetyState::Fault => "fault",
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

/// Encodes a CDR message.
pub fn encode_cdr<T: Serialize>(msg: &T) -> Vec<u8> {
    // Our message types are fixed-layout structs of numbers: serialising them cannot fail.
    cdr::serialize::<_, _, cdr::CdrLe>(msg, cdr::Infinite).unwrap_or_default()
}

/// Decodes a CDR message.
pub fn decode_cdr<T: for<'de> Deserialize<'de>>(
    bytes: &[u8],
    kind: &'static str,
) -> Result<T, MessageError> {
    cdr::deserialize::<T>(bytes).map_err(|e| MessageError::Decode {
        kind,
        reason: e.to_string(),
    })
}

/// Decodes a fixed-layout CDR command of exactly `size` bytes (trailing bytes are refused: the
/// sender speaks another layout).
fn decode_cdr_exact<T: for<'de> Deserialize<'de>>(
    bytes: &[u8],
    kind: &'static str,
    size: usize,
) -> Result<T, MessageError> {
    if bytes.len() != size {
        return Err(MessageError::Decode {
            kind,
            reason: format!("{} bytes, expected exactly {size}", bytes.len()),
        });
    }
    decode_cdr(bytes, kind)
}

/// Decodes a JSON message.
pub fn decode_json<T: for<'de> Deserialize<'de>>(
    bytes: &[u8],
    kind: &'static str,
) -> Result<T, MessageError> {
    serde_json::from_slice(bytes).map_err(|e| MessageError::Decode {
        kind,
        reason: e.to_string(),
    })
}

fn check_version(kind: &'static str, got: u32) -> Result<(), MessageError> {
    if got == PROTOCOL_VERSION {
        Ok(())
    } else {
        Err(MessageError::Version { kind, got })
    }
}

fn invalid(
    kind: &'static str,
    field: String,
    value: f64,
    reason: impl Into<String>,
) -> MessageError {
    MessageError::Invalid {
        kind,
        field,
        value,
        reason: reason.into(),
    }
}

fn finite_all(kind: &'static str, name: &str, values: &[f64]) -> Result<(), MessageError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(invalid(
            kind,
            format!("{name}[{i}]"),
            values[i],
            "not a finite number",
        )),
        None => Ok(()),
    }
}

/// The farthest a point of the workspace (each axis's travel, widened by the travel on each side)
/// lies from the origin, m (or rad).
fn workspace_reach(profile: &DeviceProfile) -> f64 {
    profile
        .axes
        .iter()
        .map(|a| {
            let travel = a.max_position - a.min_position;
            let r = (a.min_position - travel)
                .abs()
                .max((a.max_position + travel).abs());
            r * r
        })
        .sum::<f64>()
        .sqrt()
}

/// A commanded velocity (a proxy's, an assistance reference's) is at most ten times the
/// profile's speed limit: faster is no movement a patient makes.
fn check_command_speed(
    kind: &'static str,
    name: &str,
    i: usize,
    value: f64,
    profile: &DeviceProfile,
) -> Result<(), MessageError> {
    let vmax = 10.0 * profile.safety.max_velocity;
    if value.abs() > vmax {
        return Err(invalid(
            kind,
            format!("{name}[{i}]"),
            value,
            format!("faster than {vmax}"),
        ));
    }
    Ok(())
}

/// Validates a proxy command against the profile and turns it into a loop command.
pub fn validate_proxy(bytes: &[u8], profile: &DeviceProfile) -> Result<LoopCommand, MessageError> {
    const KIND: &str = "proxy command";
    let m: ProxyCommandMsg = decode_cdr_exact(bytes, KIND, PROXY_BYTES)?;
    check_version(KIND, m.version)?;
    finite_all(KIND, "position", &m.position)?;
    finite_all(KIND, "velocity", &m.velocity)?;
    let g = &profile.gain_limits;
    for (name, value, max) in [
        (
            "coupling_stiffness",
            m.coupling_stiffness,
            g.max_coupling_stiffness,
        ),
        (
            "coupling_damping",
            m.coupling_damping,
            g.max_coupling_damping,
        ),
    ] {
        if !(value.is_finite() && (0.0..=max).contains(&value)) {
            return Err(invalid(
                KIND,
                name.into(),
                value,
                format!("outside [0, {max}] of profile {}", profile.name),
            ));
        }
    }
    for (i, a) in profile.axes.iter().enumerate() {
        let travel = a.max_position - a.min_position;
        let (lo, hi) = (a.min_position - travel, a.max_position + travel);
        if !(lo..=hi).contains(&m.position[i]) {
            return Err(invalid(
                KIND,
                format!("position[{i}]"),
                m.position[i],
                format!("outside [{lo}, {hi}] (axis {})", a.name),
            ));
        }
        check_command_speed(KIND, "velocity", i, m.velocity[i], profile)?;
    }
    let count = m.plane_count as usize;
    if count > MAX_PLANES {
        return Err(invalid(
            KIND,
            "plane_count".into(),
            f64::from(m.plane_count),
            format!("at most {MAX_PLANES}"),
        ));
    }
    let mut planes = [ConstraintPlane::default(); MAX_PLANES];
    let dof = profile.dof();
    let reach = workspace_reach(profile);
    for (i, p) in m.planes.iter().take(count).enumerate() {
        finite_all(KIND, &format!("planes[{i}].normal"), &p.normal)?;
        let norm = p.normal.iter().take(dof).map(|x| x * x).sum::<f64>().sqrt();
        if !(0.99..=1.01).contains(&norm) {
            return Err(invalid(
                KIND,
                format!("planes[{i}].normal"),
                norm,
                "must be a unit vector over the device's axes",
            ));
        }
        // A plane's offset is its distance from the origin along its unit normal: within the
        // workspace (each axis's travel, plus that travel again as a margin, as the proxy).
        if !(p.offset.is_finite() && p.offset.abs() <= reach) {
            return Err(invalid(
                KIND,
                format!("planes[{i}].offset"),
                p.offset,
                format!("outside [-{reach:.3}, {reach:.3}], the workspace plus a margin"),
            ));
        }
        if !(p.stiffness.is_finite() && (0.0..=g.max_coupling_stiffness).contains(&p.stiffness)) {
            return Err(invalid(
                KIND,
                format!("planes[{i}].stiffness"),
                p.stiffness,
                format!("outside [0, {}]", g.max_coupling_stiffness),
            ));
        }
        planes[i] = ConstraintPlane {
            normal: p.normal,
            offset: p.offset,
            stiffness: p.stiffness,
        };
    }
    Ok(LoopCommand::Proxy(ProxyCommand {
        sequence: m.sequence,
        position: m.position,
        velocity: m.velocity,
        coupling_stiffness: m.coupling_stiffness,
        coupling_damping: m.coupling_damping,
        planes,
        plane_count: count,
    }))
}

/// Validates an assistance command against the profile.
pub fn validate_assistance(
    bytes: &[u8],
    profile: &DeviceProfile,
) -> Result<LoopCommand, MessageError> {
    const KIND: &str = "assistance";
    let m: AssistanceMsg = decode_cdr_exact(bytes, KIND, ASSISTANCE_BYTES)?;
    check_version(KIND, m.version)?;
    if m.enabled == 0 {
        return Ok(LoopCommand::ClearAssistance);
    }
    for (name, values) in [
        ("reference_position", &m.reference_position),
        ("reference_velocity", &m.reference_velocity),
        ("start", &m.start),
        ("target", &m.target),
        ("side_stiffness", &m.side_stiffness),
    ] {
        finite_all(KIND, name, values)?;
    }
    let max_k = profile.gain_limits.max_coupling_stiffness;
    let max_d = profile.gain_limits.max_coupling_damping;
    if !(m.stiffness.is_finite() && (0.0..=max_k).contains(&m.stiffness)) {
        return Err(invalid(
            KIND,
            "stiffness".into(),
            m.stiffness,
            format!("outside [0, {max_k}]"),
        ));
    }
    if !(m.damping.is_finite() && (0.0..=max_d).contains(&m.damping)) {
        return Err(invalid(
            KIND,
            "damping".into(),
            m.damping,
            format!("outside [0, {max_d}]"),
        ));
    }
    for (i, a) in profile.axes.iter().enumerate() {
        check_command_speed(
            KIND,
            "reference_velocity",
            i,
            m.reference_velocity[i],
            profile,
        )?;
        if !(0.0..=max_k).contains(&m.side_stiffness[i]) {
            return Err(invalid(
                KIND,
                format!("side_stiffness[{i}]"),
                m.side_stiffness[i],
                format!("outside [0, {max_k}]"),
            ));
        }
        for (name, v) in [
            ("reference_position", m.reference_position[i]),
            ("start", m.start[i]),
            ("target", m.target[i]),
        ] {
            if !(a.min_position..=a.max_position).contains(&v) {
                return Err(invalid(
                    KIND,
                    format!("{name}[{i}]"),
                    v,
                    format!(
                        "outside the travel [{}, {}] (axis {})",
                        a.min_position, a.max_position, a.name
                    ),
                ));
            }
        }
    }
    Ok(LoopCommand::Assistance(AssistanceCommand {
        sequence: m.sequence,
        reference_position: m.reference_position,
        reference_velocity: m.reference_velocity,
        start: m.start,
        target: m.target,
        stiffness: m.stiffness,
        damping: m.damping,
        side_stiffness: m.side_stiffness,
    }))
}

/// Validates a heartbeat.
pub fn validate_heartbeat(bytes: &[u8]) -> Result<HeartbeatMsg, MessageError> {
    let m: HeartbeatMsg = decode_cdr_exact(bytes, "heartbeat", HEARTBEAT_BYTES)?;
    check_version("heartbeat", m.version)?;
    Ok(m)
}

/// Validates a ping (a heartbeat message): only a well-formed one is echoed.
pub fn validate_ping(bytes: &[u8]) -> Result<(), MessageError> {
    let m: HeartbeatMsg = decode_cdr_exact(bytes, "ping", HEARTBEAT_BYTES)?;
    check_version("ping", m.version)
}

/// Validates a control message against the profile.
pub fn validate_control(
    bytes: &[u8],
    profile: &DeviceProfile,
) -> Result<LoopCommand, MessageError> {
    const KIND: &str = "control";
    let value: serde_json::Value = decode_json(bytes, KIND)?;
    let version = value
        .get("version")
        .and_then(serde_json::Value::as_u64)
        .unwrap_or(0);
    check_version(KIND, u32::try_from(version).unwrap_or(0))?;
    let action = value.get("action").and_then(serde_json::Value::as_str);
    if let Some(action) = action
        && !["arm", "disarm", "reset", "set_admittance"].contains(&action)
    {
        return Err(MessageError::Unknown(format!(
            "unknown action {action:?} (expected arm, disarm, reset or set_admittance)"
        )));
    }
    // No fields beyond the action's own (serde's deny_unknown_fields does not work through the
    // flattened action): a misspelt gain must not be silently ignored.
    let allowed: &[&str] = if action == Some("set_admittance") {
        &["version", "action", "mass", "damping", "stiffness"]
    } else {
        &["version", "action"]
    };
    if let Some(object) = value.as_object()
        && let Some(extra) = object.keys().find(|k| !allowed.contains(&k.as_str()))
    {
        return Err(MessageError::Decode {
            kind: KIND,
            reason: format!("unknown field {extra:?} (expected {})", allowed.join(", ")),
        });
    }
    let m: ControlMsg = serde_json::from_value(value).map_err(|e| MessageError::Decode {
        kind: KIND,
        reason: e.to_string(),
    })?;
    Ok(match m.action {
        ControlAction::Arm => LoopCommand::Arm,
        ControlAction::Disarm => LoopCommand::Disarm,
        ControlAction::Reset => LoopCommand::Reset,
        ControlAction::SetAdmittance {
            mass,
            damping,
            stiffness,
        } => {
            let g = &profile.gain_limits;
            let bounds = profile.admittance_bounds();
            for (name, v, max) in [
                ("mass", mass, bounds.max_mass),
                ("damping", damping, bounds.max_damping),
                ("stiffness", stiffness, bounds.max_stiffness),
            ] {
                if !(v.is_finite() && v <= max) {
                    return Err(invalid(
                        KIND,
                        format!("set_admittance.{name}"),
                        v,
                        format!("above the profile's largest, {max}"),
                    ));
                }
            }
            profile
                .device_limits()
                .check(&AdmittanceConfig {
                    mass,
                    damping,
                    stiffness,
                    max_velocity: g.max_velocity,
                    max_force: g.max_force,
                })
                .map_err(|e| invalid(KIND, "set_admittance".into(), stiffness, e.to_string()))?;
            LoopCommand::SetAdmittance(AdmittanceParams {
                mass,
                damping,
                stiffness,
                ..AdmittanceParams::default()
            })
        }
    })
}

/// Validates a patient target; returns the target per axis and the movement time.
pub fn validate_patient_target(
    bytes: &[u8],
    profile: &DeviceProfile,
) -> Result<([f64; MAX_DOF], Option<f64>), MessageError> {
    const KIND: &str = "patient target";
    let m: PatientTargetMsg = decode_json(bytes, KIND)?;
    check_version(KIND, m.version)?;
    if m.target.len() != profile.dof() {
        return Err(invalid(
            KIND,
            "target".into(),
            m.target.len() as f64,
            format!("need {} entries", profile.dof()),
        ));
    }
    let mut target = [0.0; MAX_DOF];
    for (i, (t, a)) in m.target.iter().zip(profile.axes.iter()).enumerate() {
        if !(t.is_finite() && (a.min_position..=a.max_position).contains(t)) {
            return Err(invalid(
                KIND,
                format!("target[{i}]"),
                *t,
                format!(
                    "outside the travel [{}, {}]",
                    a.min_position, a.max_position
                ),
            ));
        }
        target[i] = *t;
    }
    if let Some(t) = m.movement_time
        && !(t.is_finite() && (0.1..=60.0).contains(&t))
    {
        return Err(invalid(
            KIND,
            "movement_time".into(),
            t,
            "outside [0.1, 60] s",
        ));
    }
    Ok((target, m.movement_time))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::default_profile_dir;

    fn planar() -> DeviceProfile {
        DeviceProfile::find("planar", &default_profile_dir()).unwrap()
    }

    fn proxy_msg() -> ProxyCommandMsg {
        ProxyCommandMsg {
            version: PROTOCOL_VERSION,
            plane_count: 0,
            sequence: 7,
            position: [0.01, 0.02, 0.0, 0.0, 0.0, 0.0],
            velocity: [0.0; MAX_DOF],
            coupling_stiffness: 1000.0,
            coupling_damping: 10.0,
            planes: [PlaneMsg::default(); MAX_PLANES],
        }
    }

    /// The byte layout docs/protocol.md gives for the state message.
    #[test]
    fn state_layout_matches_the_documentation() {
        let mut s = StateSample {
            sequence: 42,
            time: 1.5,
            ..Default::default()
        };
        s.position[0] = 0.25;
        s.safety = SafetyState::Armed;
        s.cause = SafetyCause::Armed;
        let bytes = encode_cdr(&DeviceStateMsg::from_sample(&s, 2));
        assert_eq!(&bytes[..4], &[0, 1, 0, 0], "CDR little-endian header");
        let body = &bytes[4..];
        assert_eq!(body.len(), 290);
        let u32_at = |o: usize| u32::from_le_bytes(body[o..o + 4].try_into().unwrap());
        let u64_at = |o: usize| u64::from_le_bytes(body[o..o + 8].try_into().unwrap());
        let f64_at = |o: usize| f64::from_le_bytes(body[o..o + 8].try_into().unwrap());
        assert_eq!(u32_at(0), PROTOCOL_VERSION);
        assert_eq!(u32_at(4), 2);
        assert_eq!(u64_at(8), 42);
        assert_eq!(f64_at(16), 1.5);
        assert_eq!(f64_at(24), 0.25);
        assert_eq!(body[288], SafetyState::Armed as u8);
        assert_eq!(body[289], SafetyCause::Armed as u8);
        let back: DeviceStateMsg = decode_cdr(&bytes, "state").unwrap();
        assert_eq!(back.sequence, 42);
    }

    #[test]
    fn proxy_layout_is_fixed() {
        let bytes = encode_cdr(&proxy_msg());
        // header 4 + u32 + u32 + u64 + 12 f64 + 2 f64 + 4 planes × 8 f64
        assert_eq!(bytes.len(), 4 + 16 + 8 * (12 + 2 + 4 * 8));
    }

    #[test]
    fn malformed_commands_are_rejected_with_the_reason() {
        let p = planar();
        assert!(validate_proxy(&encode_cdr(&proxy_msg()), &p).is_ok());
        let cases: Vec<(ProxyCommandMsg, &str)> = vec![
            (
                ProxyCommandMsg {
                    version: 2,
                    ..proxy_msg()
                },
                "protocol version 2",
            ),
            (
                {
                    let mut m = proxy_msg();
                    m.position[1] = f64::NAN;
                    m
                },
                "position[1] = NaN",
            ),
            (
                {
                    let mut m = proxy_msg();
                    m.velocity[0] = f64::INFINITY;
                    m
                },
                "velocity[0] = inf",
            ),
            (
                ProxyCommandMsg {
                    coupling_stiffness: 1e6,
                    ..proxy_msg()
                },
                "coupling_stiffness = 1000000",
            ),
            (
                {
                    let mut m = proxy_msg();
                    m.position[0] = 5.0;
                    m
                },
                "position[0] = 5",
            ),
            (
                ProxyCommandMsg {
                    plane_count: 9,
                    ..proxy_msg()
                },
                "plane_count = 9",
            ),
            (
                {
                    let mut m = proxy_msg();
                    m.plane_count = 1;
                    m.planes[0].normal = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                    m
                },
                "unit vector",
            ),
            (
                {
                    let mut m = proxy_msg();
                    m.plane_count = 1;
                    m.planes[0].normal = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                    m.planes[0].offset = 1e308;
                    m
                },
                "planes[0].offset = 100000000",
            ),
        ];
        for (msg, expect) in cases {
            let e = validate_proxy(&encode_cdr(&msg), &p)
                .unwrap_err()
                .to_string();
            assert!(e.contains(expect), "{e} (expected {expect})");
        }
        let bytes = encode_cdr(&proxy_msg());
        assert_eq!(bytes.len(), PROXY_BYTES);
        let e = validate_proxy(&bytes[..50], &p).unwrap_err().to_string();
        assert!(e.contains("cannot decode proxy command"), "{e}");
        // Trailing bytes: another layout, refused.
        let mut long = bytes.clone();
        long.extend_from_slice(&[0; 8]);
        let e = validate_proxy(&long, &p).unwrap_err().to_string();
        assert!(e.contains("expected exactly"), "{e}");
        // Size limits per key, and a ping of any other size is not echoed.
        assert_eq!(max_payload("rehab/device/x/cmd/proxy"), PROXY_BYTES);
        assert_eq!(max_payload("rehab/device/x/cmd/control"), MAX_JSON_BYTES);
        assert!(validate_ping(&vec![0; 10_000_000]).is_err());
        let ping = encode_cdr(&HeartbeatMsg {
            version: PROTOCOL_VERSION,
            reserved: 0,
            sequence: 1,
            sender_time: 0.0,
        });
        assert_eq!(ping.len(), HEARTBEAT_BYTES);
        assert!(validate_ping(&ping).is_ok());
    }

    #[test]
    fn control_messages() {
        let p = planar();
        assert_eq!(
            validate_control(br#"{"version":1,"action":"arm"}"#, &p),
            Ok(LoopCommand::Arm)
        );
        let e = validate_control(br#"{"version":1,"action":"dance"}"#, &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown action \"dance\""), "{e}");
        let e = validate_control(br#"{"version":3,"action":"arm"}"#, &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("version 3"), "{e}");
        let e = validate_control(
            br#"{"version":1,"action":"set_admittance","mass":2,"damping":1,"stiffness":0}"#,
            &p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("B_min"), "{e}");
        assert!(
            validate_control(
                br#"{"version":1,"action":"set_admittance","mass":2,"damping":10,"stiffness":50}"#,
                &p
            )
            .is_ok()
        );
        assert!(validate_control(b"not json", &p).is_err());
        // An immovable handle (mass 1e300) or a gain with a typo is refused, never ignored.
        let e = validate_control(
            br#"{"version":1,"action":"set_admittance","mass":1e300,"damping":10,"stiffness":0}"#,
            &p,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("set_admittance.mass") && e.contains("largest"),
            "{e}"
        );
        let e = validate_control(br#"{"version":1,"action":"arm","force":true}"#, &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field \"force\""), "{e}");
        let e = validate_patient_target(br#"{"version":1,"target":[0,0,0],"speed":9}"#, &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed"), "{e}");
    }

    #[test]
    fn assistance_validation() {
        let p = planar();
        let ok = AssistanceMsg {
            version: 1,
            enabled: 1,
            sequence: 1,
            reference_position: [0.0; MAX_DOF],
            reference_velocity: [0.0; MAX_DOF],
            start: [0.0; MAX_DOF],
            target: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
            stiffness: 1000.0,
            damping: 5.0,
            side_stiffness: [1000.0, 1000.0, 5000.0, 0.0, 0.0, 0.0],
        };
        assert_eq!(
            encode_cdr(&ok).len(),
            ASSISTANCE_BYTES,
            "docs/protocol.md: 276 bytes"
        );
        assert!(matches!(
            validate_assistance(&encode_cdr(&ok), &p),
            Ok(LoopCommand::Assistance(_))
        ));
        assert_eq!(
            validate_assistance(&encode_cdr(&AssistanceMsg { enabled: 0, ..ok }), &p),
            Ok(LoopCommand::ClearAssistance)
        );
        let e = validate_assistance(
            &encode_cdr(&AssistanceMsg {
                stiffness: 1e5,
                ..ok
            }),
            &p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("stiffness = 100000"), "{e}");
        let mut far = ok;
        far.target[0] = 3.0;
        assert!(
            validate_assistance(&encode_cdr(&far), &p)
                .unwrap_err()
                .to_string()
                .contains("target[0] = 3")
        );
    }

    #[test]
    fn keys_and_ids() {
        let k = DeviceKeys::new("planar-1").unwrap();
        assert_eq!(k.state, "rehab/device/planar-1/state");
        assert_eq!(k.proxy, "rehab/device/planar-1/cmd/proxy");
        assert!(DeviceKeys::new("a/b").is_err());
        assert!(DeviceKeys::new("").is_err());
    }
}
