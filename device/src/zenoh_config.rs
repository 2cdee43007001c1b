//! The one place a zenoh `Config` is built, for the device and every client (zenoh's examples'
//! `CommonArgs` pattern): peer mode, multicast scouting off, explicit endpoints on loopback,
//! a config file or a router to join instead, and a `--cfg KEY:VALUE` escape hatch.

use clap::Args;
use std::path::PathBuf;

/// Default endpoint a device listens on (each device on a machine needs its own).
pub const DEFAULT_DEVICE_ENDPOINT: &str = "tcp/127.0.0.1:7450";

/// zenoh options shared by the device and its clients.
#[derive(Debug, Clone, Default, Args)]
pub struct ZenohArgs {
    /// Endpoints to listen on (e.g. tcp/127.0.0.1:7450).
    #[arg(long = "listen")]
    pub listen: Vec<String>,
    /// Endpoints to connect to (another peer, or a router with --mode client).
    #[arg(long = "connect")]
    pub connect: Vec<String>,
    /// zenoh mode: peer (default) or client (to go through a router).
    #[arg(long = "zenoh-mode", default_value = "peer")]
    pub mode: String,
    /// A zenoh JSON5 configuration file; the flags above override it.
    #[arg(long = "zenoh-config")]
    pub config_file: Option<PathBuf>,
    /// zenoh's low-latency unicast transport (QoS off): lower round trip, no priorities.
    #[arg(long = "low-latency")]
    pub low_latency: bool,
    /// Any zenoh setting, KEY:VALUE with VALUE in JSON5 (repeatable).
    #[arg(long = "cfg")]
    pub cfg: Vec<String>,
}

/// Errors building the configuration.
#[derive(Debug, thiserror::Error)]
#[error("zenoh configuration: {0}")]
pub struct ConfigError(String);

impl ZenohArgs {
    /// The configuration these options describe.
    pub fn config(&self) -> Result<zenoh::Config, ConfigError> {
        let err = |what: &str, e: zenoh::Error| ConfigError(format!("{what}: {e}"));
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| err(&format!("reading {}", path.display()), e))?,
            None => zenoh::Config::default(),
        };
        if !["peer", "client"].contains(&self.mode.as_str()) {
            return Err(ConfigError(format!(
                "--zenoh-mode {:?}: expected peer or client",
                self.mode
            )));
        }
        let json_list =
            |items: &[String]| serde_json::to_string(items).unwrap_or_else(|_| "[]".into());
        let mut set = |key: &str, value: &str| {
            config
                .insert_json5(key, value)
                .map_err(|e| err(&format!("{key} = {value}"), e))
        };
        set("mode", &format!("{:?}", self.mode))?;
        set("scouting/multicast/enabled", "false")?;
        if !self.listen.is_empty() {
            set("listen/endpoints", &json_list(&self.listen))?;
        }
        if !self.connect.is_empty() {
            set("connect/endpoints", &json_list(&self.connect))?;
            // Reconnect fast when the other side restarts.
            set(
                "connect/retry",
                "{period_init_ms: 100, period_max_ms: 1000, period_increase_factor: 2}",
            )?;
        }
        if self.low_latency {
            set("transport/unicast/lowlatency", "true")?;
            set("transport/unicast/qos/enabled", "false")?;
        }
        for kv in &self.cfg {
            let (key, value) = kv
                .split_once(':')
                .ok_or_else(|| ConfigError(format!("--cfg {kv:?}: expected KEY:VALUE")))?;
            set(key, value)?;
        }
        Ok(config)
    }

    /// Options for a client of a device listening at `endpoint`.
    pub fn client_of(endpoint: &str) -> Self {
        Self {
            connect: vec![endpoint.to_owned()],
            mode: "peer".into(),
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_and_rejects() {
        let args = ZenohArgs {
            listen: vec![DEFAULT_DEVICE_ENDPOINT.into()],
            mode: "peer".into(),
            ..Default::default()
        };
        assert!(args.config().is_ok());
        let mut client = ZenohArgs::client_of(DEFAULT_DEVICE_ENDPOINT);
        client.low_latency = true;
        client.config().unwrap();
        let bad = ZenohArgs {
            mode: "router2".into(),
            ..Default::default()
        };
        assert!(bad.config().unwrap_err().to_string().contains("router2"));
        let bad = ZenohArgs {
            mode: "peer".into(),
            cfg: vec!["nonsense".into()],
            ..Default::default()
        };
        assert!(bad.config().unwrap_err().to_string().contains("KEY:VALUE"));
    }
}
