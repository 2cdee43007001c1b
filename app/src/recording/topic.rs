//! The recording's topics (docs/recording.md lists them with their schemas).

/// Device state.
pub const STATE: &str = "/device/state";
/// Proxy commands.
pub const PROXY: &str = "/device/proxy";
/// Assistance commands.
pub const ASSISTANCE: &str = "/device/assistance";
/// Haptic ticks.
pub const TICK: &str = "/haptic/tick";
/// Commands the haptic thread applied.
pub const CONTROL: &str = "/haptic/command";
/// Game events.
pub const EVENTS: &str = "/game/events";
/// Scenes.
pub const SCENE: &str = "/game/scene";
/// Safety status.
pub const STATUS: &str = "/device/status";
/// Loop statistics.
pub const STATS: &str = "/device/stats";
/// Exercise configuration.
pub const EXERCISE: &str = "/session/exercise";
/// Device profile.
pub const PROFILE: &str = "/session/profile";
/// Virtual patient.
pub const PATIENT: &str = "/session/patient";
/// Session header.
pub const HEADER: &str = "/session/header";
/// Recorder statistics.
pub const RECORDER: &str = "/recorder/stats";
/// Surface EMG blocks.
pub const EMG: &str = "/device/emg";
/// The arm's joints reconstructed by the app.
pub const ARM_JOINTS: &str = "/arm/joints";
/// A simulated patient's true arm joints.
pub const ARM_TRUTH: &str = "/sim/arm_joints_true";
/// The EMG montage (once at the start, when the device has EMG).
pub const EMG_MONTAGE: &str = "/session/emg_montage";
/// The arm the session reconstructs (limb lengths, shoulder, side).
pub const ARM: &str = "/session/arm";
/// Sound cues played.
pub const CUES: &str = "/audio/cues";
/// Every device state, in column blocks ([`super::columns`]).
pub const STATE_BLOCKS: &str = "/blocks/device/state";
/// Every assistance command, in column blocks.
pub const ASSISTANCE_BLOCKS: &str = "/blocks/device/assistance";
/// Every haptic tick, in column blocks.
pub const TICK_BLOCKS: &str = "/blocks/haptic/tick";
/// The arm's reconstructed joints, in column blocks.
pub const ARM_JOINTS_BLOCKS: &str = "/blocks/arm/joints";
/// A simulated patient's true arm joints, in column blocks.
pub const ARM_TRUTH_BLOCKS: &str = "/blocks/sim/arm_joints_true";
pub use super::foxglove::foxglove_topic::*;
