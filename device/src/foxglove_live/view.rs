//! The device process's live view (`rehab-device --foxglove-live`): what a station's device
//! offers a Foxglove client while it runs, whether or not an app is connected:
//!
//! | topic | encoding | schema | what |
//! |---|---|---|---|
//! | `/device/state` | `cdr` | `ros2msg` `rehab_msgs/msg/DeviceState` | every state sample the loop published (1 kHz), the bytes of the zenoh `state` key |
//! | `/foxglove/hand` | `protobuf` | `foxglove.PosesInFrame` | the handle's position, at most every 10 ms of device time |
//! | `/foxglove/transforms` | `protobuf` | `foxglove.FrameTransforms` | world → device_base → handle, with each pose |
//! | `/foxglove/log` | `protobuf` | `foxglove.Log` | each safety state the loop reported, with its cause |
//!
//! Log times are the device's time (ns since the loop started). The publisher thread feeds it
//! after it has encoded the state for zenoh: no work for the loop, and none at all for a topic no
//! client is subscribed to.

use super::messages::{self, HAND_TOPIC, LOG_TOPIC, POSE_PERIOD_NS, TRANSFORMS_TOPIC};
use super::{LiveChannelSpec, LiveChannels};
use crate::control_loop::SafetyState;
use crate::protocol::DeviceStateMsg;
use foxglove::Encode;
use foxglove::schemas::{FrameTransforms, Log, PosesInFrame};

/// The device's state stream as the live view names it (the recording's topic).
pub const STATE_TOPIC: &str = "/device/state";

/// The channels of a device's live view (see the module).
pub fn device_channels() -> Vec<LiveChannelSpec> {
    let mut specs = Vec::new();
    if let Some(definition) = crate::protocol::ros2_message_definition("DeviceState") {
        specs.push(LiveChannelSpec {
            topic: STATE_TOPIC,
            schema: foxglove::Schema::new(
                "rehab_msgs/msg/DeviceState",
                "ros2msg",
                definition.into_bytes(),
            ),
            encoding: "cdr",
        });
    }
    for (topic, schema) in [
        (HAND_TOPIC, PosesInFrame::get_schema()),
        (TRANSFORMS_TOPIC, FrameTransforms::get_schema()),
        (LOG_TOPIC, Log::get_schema()),
    ] {
        if let Some(schema) = schema {
            specs.push(LiveChannelSpec {
                topic,
                schema,
                encoding: "protobuf",
            });
        }
    }
    specs
}

/// The device's messages for a live server's clients, fed by the publisher thread.
#[derive(Debug)]
pub struct DeviceLiveView {
    channels: LiveChannels,
    next_pose: u64,
    next_base: u64,
    buffer: Vec<u8>,
}

/// How often the fixed world → device_base transform goes with the handle's, ns (a client that
/// joins late finds it within a second).
const BASE_PERIOD_NS: u64 = 1_000_000_000;

impl DeviceLiveView {
    /// The view that logs to `channels` (those of [`device_channels`]).
    pub fn new(channels: LiveChannels) -> Self {
        Self {
            channels,
            next_pose: 0,
            next_base: 0,
            buffer: Vec::with_capacity(256),
        }
    }

    /// One state sample, `cdr` being its encoding on the zenoh `state` key.
    pub fn on_state(&mut self, state: &DeviceStateMsg, cdr: &[u8]) {
        let t = nanoseconds(state.time);
        self.channels.log(STATE_TOPIC, t, cdr);
        if t < self.next_pose {
            return;
        }
        self.next_pose = t.saturating_add(POSE_PERIOD_NS);
        let hand = state.xyz(&state.position);
        let with_base = t >= self.next_base;
        if with_base {
            self.next_base = t.saturating_add(BASE_PERIOD_NS);
        }
        self.send(
            TRANSFORMS_TOPIC,
            t,
            &messages::hand_transforms(t, hand, with_base),
        );
        self.send(HAND_TOPIC, t, &messages::poses(t, hand));
    }

    /// A safety state the loop reported at `time` (s), with its cause.
    pub fn on_status(&mut self, time: f64, state: SafetyState, cause: &str) {
        let t = nanoseconds(time);
        self.send(LOG_TOPIC, t, &messages::safety_log(t, state, cause));
    }

    fn send<M: Encode>(&mut self, topic: &str, t: u64, message: &M) {
        if !self.channels.wanted(topic) {
            return;
        }
        self.buffer.clear();
        // Encoding into a growing Vec cannot run out of room.
        if message.encode(&mut self.buffer).is_ok() {
            self.channels.log(topic, t, &self.buffer);
        }
    }
}

/// Device time (s) as ns; a time before the loop's start (or not a number) is 0.
fn nanoseconds(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * 1e9) as u64
    } else {
        0
    }
}
