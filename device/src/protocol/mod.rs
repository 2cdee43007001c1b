//! The device protocol over zenoh: key expressions, messages, their encoding, and the validation
//! every command passes before it reaches the control loop. `docs/protocol.md` documents the same
//! for people writing clients in other languages; the two are kept in step by the tests here.
//!
//! High-rate messages (state, proxy, heartbeat, ping) are OMG CDR, little-endian, with the 4-byte
//! encapsulation header `00 01 00 00` (what ROS 2 and DDS use). Low-rate messages (control,
//! status, statistics, rejections, e-stop, the profile) are JSON. Every message carries
//! `version` = [`PROTOCOL_VERSION`].
//!
//! The folder's parts: [`keys`] (key expressions and each key's payload limit), [`messages`] (the
//! message types), [`codec`] (CDR and JSON encoding), [`validation`] (every command checked against
//! the profile before it reaches the loop). Their items are re-exported here, so a client names one
//! path: `rehab_device::protocol::DeviceStateMsg`.

mod codec;
pub mod grid;
mod keys;
mod messages;
mod ros2;
mod validation;

pub use codec::*;
pub use keys::*;
pub use messages::*;
pub use ros2::ros2_message_definition;
pub use validation::*;

/// Version of every message; a message with another version is rejected.
pub const PROTOCOL_VERSION: u32 = 2;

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
    /// A value NaN, infinite or outside the profile's bounds (by [`rehab_physics::OutOfRange`]'s
    /// check, in its words), or refused for another reason (a normal that is not a unit vector).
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

#[cfg(test)]
mod tests;
