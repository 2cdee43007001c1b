//! A running station watched live over Foxglove's WebSocket protocol, by Foxglove's own server
//! (the `foxglove` crate), so Foxglove (or any client of the protocol) can open
//! `ws://127.0.0.1:8765` without stopping anything: the device process serves its device's
//! channels (`rehab-device --foxglove-live`: [`DeviceLiveView`]), the app the session's
//! (`rehab … --foxglove-live`, the same Foxglove channels its recording holds). Each server runs
//! on one tokio worker of its own; the thread that feeds it (the device's publisher, the app's
//! recorder) only hands over bytes it has already encoded, and nothing at all while no client
//! is subscribed. The control loop and the haptic thread never touch it.
//!
//! The server listens on loopback unless an address is given; a station in a ward (`--ward`,
//! `--zenoh-config`) refuses any other address, because the ward's access rules (its TLS
//! certificates, the router's access control) do not cover a WebSocket.

pub mod messages;
mod view;

pub use view::{DeviceLiveView, device_channels};

use foxglove::{PartialMetadata, RawChannel};
use std::net::SocketAddr;
use std::sync::Arc;

/// Where the live server listens unless told: loopback, Foxglove's usual port.
pub const DEFAULT_LIVE_ADDR: &str = "127.0.0.1:8765";

/// Errors starting the live server.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The address cannot be used.
    #[error("--foxglove-live {addr}: {message}")]
    Address {
        /// The address asked for.
        addr: String,
        /// Why not.
        message: String,
    },
    /// The server did not start.
    #[error("--foxglove-live {addr}: the Foxglove WebSocket server did not start: {message}")]
    Start {
        /// The address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
}

/// Parses `--foxglove-live`'s address (`HOST:PORT`, or a port alone on loopback); a station in
/// a ward (`in_ward`) is refused any address beyond loopback (see the module).
pub fn live_address(text: &str, in_ward: bool) -> Result<SocketAddr, LiveError> {
    let bad = |message: String| LiveError::Address {
        addr: text.to_owned(),
        message,
    };
    let addr: SocketAddr = match text.parse::<u16>() {
        Ok(port) => SocketAddr::from(([127, 0, 0, 1], port)),
        Err(_) => text
            .parse()
            .map_err(|e| bad(format!("not HOST:PORT or a port ({e})")))?,
    };
    if in_ward && !addr.ip().is_loopback() {
        return Err(bad(
            "a station in a ward serves Foxglove on loopback only: the ward's access rules \
             (TLS certificates, the router's access control) do not cover a WebSocket"
                .into(),
        ));
    }
    if !addr.ip().is_loopback() {
        tracing::warn!(%addr, "the Foxglove live view listens beyond loopback, without access control");
    }
    Ok(addr)
}

/// A channel the live server offers: its topic, its schema and its messages' encoding
/// (`protobuf` for Foxglove's well-known schemas, `cdr` for the ROS 2 message definitions).
#[derive(Debug, Clone)]
pub struct LiveChannelSpec {
    /// Topic.
    pub topic: &'static str,
    /// Schema.
    pub schema: foxglove::Schema,
    /// Message encoding.
    pub encoding: &'static str,
}

/// The live server's channels, one per topic; cheap to clone (the recorder of each session gets
/// one).
#[derive(Debug, Clone, Default)]
pub struct LiveChannels {
    channels: Vec<(&'static str, Arc<RawChannel>)>,
}

impl LiveChannels {
    /// Whether a client is subscribed to `topic` (what to encode at all).
    pub fn wanted(&self, topic: &str) -> bool {
        self.channels
            .iter()
            .any(|(name, channel)| *name == topic && channel.has_sinks())
    }

    /// Sends a message logged at `t` (ns of the session) on `topic` to the clients subscribed to
    /// it; nothing when none are.
    pub fn log(&self, topic: &str, t: u64, data: &[u8]) {
        if let Some((_, channel)) = self.channels.iter().find(|(name, _)| *name == topic)
            && channel.has_sinks()
        {
            channel.log_with_meta(data, PartialMetadata { log_time: Some(t) });
        }
    }
}

/// A running live server; stopped when dropped.
pub struct LiveServer {
    handle: Option<foxglove::WebSocketServerHandle>,
    channels: LiveChannels,
    addr: SocketAddr,
    /// The server's own runtime (one worker thread), kept alive with it.
    runtime: Option<tokio::runtime::Runtime>,
    /// The channels' context: the server holds it weakly, each client joins it as a sink.
    _context: Arc<foxglove::Context>,
}

impl std::fmt::Debug for LiveServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveServer")
            .field("addr", &self.addr)
            .finish_non_exhaustive()
    }
}

impl LiveServer {
    /// Starts the server on `addr` (port 0: any free port) with `channels`, named `name` to
    /// its clients.
    pub fn start(
        addr: SocketAddr,
        name: &str,
        channels: &[LiveChannelSpec],
    ) -> Result<Self, LiveError> {
        let fail = |message: String| LiveError::Start { addr, message };
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("foxglove-live")
            .enable_all()
            .build()
            .map_err(|e| fail(e.to_string()))?;
        let context = foxglove::Context::new();
        let mut built = Vec::new();
        for c in channels {
            let channel = foxglove::ChannelBuilder::new(c.topic)
                .schema(c.schema.clone())
                .message_encoding(c.encoding)
                .context(&context)
                .build_raw()
                .map_err(|e| fail(e.to_string()))?;
            built.push((c.topic, channel));
        }
        let handle = foxglove::WebSocketServer::new()
            .name(name)
            .bind(addr.ip().to_string(), addr.port())
            .context(&context)
            .tokio_runtime(runtime.handle())
            .start_blocking()
            .map_err(|e| fail(e.to_string()))?;
        let addr = SocketAddr::new(addr.ip(), handle.port());
        tracing::info!(%addr, "Foxglove live view: ws://{addr}");
        Ok(Self {
            handle: Some(handle),
            channels: LiveChannels { channels: built },
            addr,
            runtime: Some(runtime),
            _context: context,
        })
    }

    /// The channels, for a session's recorder.
    pub fn channels(&self) -> LiveChannels {
        self.channels.clone()
    }

    /// Where it listens (the port it got, when asked for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        if let (Some(handle), Some(runtime)) = (self.handle.take(), self.runtime.take()) {
            let shutdown = handle.stop();
            runtime.block_on(shutdown.wait());
            runtime.shutdown_background();
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_port_alone_is_on_loopback_and_a_ward_refuses_any_other_address() {
        assert_eq!(
            live_address("8765", false).unwrap(),
            SocketAddr::from(([127, 0, 0, 1], 8765))
        );
        assert_eq!(live_address(DEFAULT_LIVE_ADDR, true).unwrap().port(), 8765);
        assert!(live_address("0.0.0.0:9000", false).is_ok());
        let refused = live_address("0.0.0.0:9000", true).unwrap_err().to_string();
        assert!(refused.contains("loopback only"), "{refused}");
        let bad = live_address("bedside", false).unwrap_err().to_string();
        assert!(bad.contains("--foxglove-live bedside"), "{bad}");
    }
}
