//! The Foxglove well-known messages a station sends of its device, built the same way by the
//! device process's live view ([`super::DeviceLiveView`]) and by the app's recorder
//! (`rehab_app::recording::foxglove`): the frames, the topics, and the hand's pose and
//! transforms.
//!
//! Frames: `world` → `device_base` (the device's coordinates: x right, y forward, z up, m; the
//! identity: a station has one device) → `handle` (the hand on the handle, from each state).

use crate::control_loop::SafetyState;
use foxglove::schemas::{
    FrameTransform, FrameTransforms, Log, Pose, PosesInFrame, Quaternion, Timestamp, Vector3,
};

/// The frame the device's coordinates are in.
pub const DEVICE_FRAME: &str = "device_base";
/// The root frame.
pub const WORLD_FRAME: &str = "world";
/// The hand on the handle.
pub const HANDLE_FRAME: &str = "handle";

/// `foxglove.FrameTransforms`: world → device_base → handle (and, from the app, the arm).
pub const TRANSFORMS_TOPIC: &str = "/foxglove/transforms";
/// `foxglove.PosesInFrame`: the hand (the device's handle position).
pub const HAND_TOPIC: &str = "/foxglove/hand";
/// `foxglove.Log`: the device's safety changes (and, from the app, the game's events).
pub const LOG_TOPIC: &str = "/foxglove/log";

/// The longest gap between two poses (and handle transforms) of the hand, ns of the sender's
/// time: 100 Hz, a tenth of the device's rate.
pub const POSE_PERIOD_NS: u64 = 10_000_000;

/// `foxglove.Log`'s levels.
pub const LOG_INFO: i32 = 2;
/// A warning.
pub const LOG_WARNING: i32 = 3;
/// An error.
pub const LOG_ERROR: i32 = 4;

/// A time stamp of `ns` nanoseconds.
pub fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

/// No rotation.
pub fn identity() -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    }
}

/// A vector, m.
pub fn vector(p: [f64; 3]) -> Vector3 {
    Vector3 {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// `child` in `parent` at `t` (ns): at `translation` (m), turned by `rotation`.
pub fn transform(
    t: u64,
    parent: &str,
    child: &str,
    translation: [f64; 3],
    rotation: Quaternion,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(t)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(vector(translation)),
        rotation: Some(rotation),
    }
}

/// The fixed `world` → `device_base` transform at `t` (ns).
pub fn device_base(t: u64) -> FrameTransform {
    transform(t, WORLD_FRAME, DEVICE_FRAME, [0.0; 3], identity())
}

/// The handle at `hand` (m, in `device_base`) at `t` (ns).
pub fn handle(t: u64, hand: [f64; 3]) -> FrameTransform {
    transform(t, DEVICE_FRAME, HANDLE_FRAME, hand, identity())
}

/// One pose at `p` (m, in `device_base`) at `t` (ns).
pub fn poses(t: u64, p: [f64; 3]) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(timestamp(t)),
        frame_id: DEVICE_FRAME.into(),
        poses: vec![pose_at(p, identity())],
    }
}

/// A pose at `p` (m).
pub fn pose_at(p: [f64; 3], orientation: Quaternion) -> Pose {
    Pose {
        position: Some(vector(p)),
        orientation: Some(orientation),
    }
}

/// A log line of `name` at `t` (ns).
pub fn log(t: u64, level: i32, name: &str, message: String) -> Log {
    Log {
        timestamp: Some(timestamp(t)),
        level,
        message,
        name: name.into(),
        file: String::new(),
        line: 0,
    }
}

/// The device's safety state (and its cause) as a log line at `t` (ns): info while idle or
/// armed, a warning while stopping or stopped, an error on a fault.
pub fn safety_log(t: u64, state: SafetyState, cause: &str) -> Log {
    let level = match state {
        SafetyState::Idle | SafetyState::Armed => LOG_INFO,
        SafetyState::Stopping | SafetyState::Stopped => LOG_WARNING,
        SafetyState::Fault => LOG_ERROR,
    };
    let name = serde_json::to_value(state).unwrap_or_default();
    let name = name.as_str().unwrap_or("unknown");
    let message = if cause.is_empty() || cause == "none" {
        format!("safety: {name}")
    } else {
        format!("safety: {name} ({cause})")
    };
    log(t, level, "device", message)
}

/// The transforms of the hand at `hand` (m) at `t` (ns), with the fixed one when `with_base`.
pub fn hand_transforms(t: u64, hand: [f64; 3], with_base: bool) -> FrameTransforms {
    let mut transforms = Vec::with_capacity(2);
    if with_base {
        transforms.push(device_base(t));
    }
    transforms.push(handle(t, hand));
    FrameTransforms { transforms }
}
