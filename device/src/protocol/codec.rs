//! CDR (OMG, little-endian, 4-byte encapsulation header) and JSON encoding of the messages.

use super::MessageError;
use serde::{Deserialize, Serialize};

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
pub(crate) fn decode_cdr_exact<T: for<'de> Deserialize<'de>>(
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
