//! A running session watched live: the same Foxglove channels the recording holds
//! ([`super::foxglove`]), served over Foxglove's WebSocket protocol by the server the device
//! process uses too ([`rehab_device::foxglove_live`]: loopback unless asked, refused beyond it for
//! a ward's station). The recorder's writer thread logs each message to the server's channels as
//! it writes it to the file: the haptic thread does no more work.

pub use rehab_device::foxglove_live::{
    DEFAULT_LIVE_ADDR, LiveChannelSpec, LiveChannels, LiveError, LiveServer, live_address,
};
use std::net::SocketAddr;

/// Starts the session's live server on `addr` (port 0: any free port) with the Foxglove channels.
pub fn start(addr: SocketAddr) -> Result<LiveServer, LiveError> {
    let channels: Vec<LiveChannelSpec> = super::foxglove::channels()
        .into_iter()
        .map(|c| LiveChannelSpec {
            topic: c.topic,
            schema: c.schema,
            encoding: "protobuf",
        })
        .collect();
    LiveServer::start(
        addr,
        concat!("rehab ", env!("CARGO_PKG_VERSION")),
        &channels,
    )
}
