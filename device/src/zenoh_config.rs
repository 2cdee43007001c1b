//! The one place a zenoh `Config` is built, for the device and every client (zenoh's examples'
//! `CommonArgs` pattern): peer mode, multicast scouting off, explicit endpoints on loopback,
//! a config file or a router to join instead, and a `--cfg KEY:VALUE` escape hatch.
//!
//! Closed by default: multicast and gossip scouting off; a session with no `--listen` listens on
//! nothing (zenoh's own default would be `tcp/[::]:0`, every interface); a plain TCP endpoint
//! off loopback is refused unless `--insecure-network` is given, and then a warning is logged at
//! every start. A TLS endpoint (`tls/HOST:PORT`) off loopback is accepted only with mutual
//! authentication on (`transport/link/tls/enable_mtls`), the way a ward's router listens
//! (docs/ward.md). A Unix-domain socket (`unixsock-stream//PATH`, the embedded device's link) is
//! on this machine only. A setting this build cannot honour — a transport other than TCP, TLS and
//! Unix sockets, user/password authentication (zenoh's `auth_usrpwd` feature is not compiled
//! in) — is an error, never silently ignored.

use clap::Args;
use std::path::PathBuf;

/// The environment variable zenoh reads its runtimes' layout from, once, when it first starts
/// one (zenoh-runtime's `ZENOH_RUNTIME`, a RON struct).
pub const ZENOH_RUNTIME_ENV: &str = "ZENOH_RUNTIME";

/// This project's layout of zenoh's runtimes: the links' receive and transmit tasks handed over
/// to the network runtime, whose one worker also polls the sockets. With zenoh's own layout a
/// message read wakes the network runtime's poller, which wakes a receive worker, and a `put`
/// wakes a transmit worker: here the thread that sees the socket ready reads it and runs the
/// subscriber, and one thread transmits. Measured on one machine: the app–device round trip's
/// p50 about halved, its p99 ~35 % lower (BENCHMARKS.md, issue 22). Subscriber callbacks then
/// share that thread with transmission: they must not block (ours queue, `put` with congestion
/// control drop, or answer a query once per client).
pub const STATION_ZENOH_RUNTIME: &str = "(rx: (handover: net), tx: (handover: net))";

/// A `ZENOH_RUNTIME` that zenoh could not read (zenoh would panic at its first session).
#[derive(Debug, thiserror::Error)]
#[error(
    "{ZENOH_RUNTIME_ENV}={value:?} is not a layout of zenoh's runtimes: {reason}. It is a RON \
     struct of the runtimes app, acc, tx, rx and net, each with worker_threads (at least 1), \
     max_blocking_threads (at least 1) or handover (another runtime's name), e.g. \
     {STATION_ZENOH_RUNTIME:?} (this project's); '()' is zenoh's own layout; unset it for ours"
)]
pub struct ZenohRuntimeError {
    /// The variable's value as set.
    pub value: String,
    /// What is wrong with it.
    pub reason: String,
}

/// The layout `ZENOH_RUNTIME` holds: one optional parameter set per runtime of zenoh-runtime's
/// `ZRuntime` (its serde names; a unit test checks the list against zenoh's), each read by
/// zenoh's own `RuntimeParam`.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RuntimeLayout {
    #[serde(default)]
    app: Option<zenoh_runtime::RuntimeParam>,
    #[serde(default)]
    acc: Option<zenoh_runtime::RuntimeParam>,
    #[serde(default)]
    tx: Option<zenoh_runtime::RuntimeParam>,
    #[serde(default)]
    rx: Option<zenoh_runtime::RuntimeParam>,
    #[serde(default)]
    net: Option<zenoh_runtime::RuntimeParam>,
}

/// Reads `value` as zenoh reads `ZENOH_RUNTIME` (RON, implicit `Some`) and checks what tokio
/// would refuse (no worker or no blocking thread).
pub fn check_zenoh_runtime(value: &str) -> Result<(), ZenohRuntimeError> {
    let error = |reason: String| ZenohRuntimeError {
        value: value.to_owned(),
        reason,
    };
    let layout: RuntimeLayout = ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(value)
        .map_err(|e| error(e.to_string()))?;
    let runtimes = [
        ("app", &layout.app),
        ("acc", &layout.acc),
        ("tx", &layout.tx),
        ("rx", &layout.rx),
        ("net", &layout.net),
    ];
    for (name, param) in runtimes {
        if let Some(p) = param
            && (p.worker_threads == 0 || p.max_blocking_threads == 0)
        {
            return Err(error(format!(
                "{name} has {} worker and {} blocking threads; each needs at least one",
                p.worker_threads, p.max_blocking_threads
            )));
        }
    }
    Ok(())
}

/// Sets [`ZENOH_RUNTIME_ENV`] to [`STATION_ZENOH_RUNTIME`] unless the user has set it (zenoh's own
/// layout: `ZENOH_RUNTIME='()'`), in which case it checks the user's value
/// ([`check_zenoh_runtime`]): a malformed one is an error here, at start, not zenoh's panic at
/// its first session. Returns the layout in use. Call it first in `main`, before the process
/// starts a thread; the children it starts (the embedded device) inherit it.
#[allow(unsafe_code)]
pub fn use_station_zenoh_runtime() -> Result<String, ZenohRuntimeError> {
    if let Some(set) = std::env::var_os(ZENOH_RUNTIME_ENV) {
        let value = set.to_string_lossy().into_owned();
        check_zenoh_runtime(&value)?;
        return Ok(value);
    }
    // SAFETY: called first thing in `main`, before any other thread exists, so nothing reads or
    // writes the environment concurrently.
    unsafe { std::env::set_var(ZENOH_RUNTIME_ENV, STATION_ZENOH_RUNTIME) };
    Ok(STATION_ZENOH_RUNTIME.to_owned())
}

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
    /// zenoh's low-latency unicast transport (QoS off): lower round trip, no priorities. Each put
    /// then writes the socket on the caller's thread and waits while the other end does not read
    /// (docs/protocol.md): not for a station whose haptic thread must never block.
    #[arg(long = "low-latency")]
    pub low_latency: bool,
    /// Any zenoh setting, KEY:VALUE with VALUE in JSON5 (repeatable).
    #[arg(long = "cfg")]
    pub cfg: Vec<String>,
    /// Allow listening on a non-loopback address without TLS: anyone on that network can then
    /// command the robot and read its movements. Warned about at every start and shown in the
    /// console.
    #[arg(long = "insecure-network")]
    pub insecure_network: bool,
}

/// Transports this build of zenoh has (`transport_tcp`, `transport_tls`,
/// `transport_unixsock-stream`).
const SUPPORTED_TRANSPORTS: &[&str] = &["tcp", "tls", UNIXSOCK];

/// The protocol of a Unix-domain socket endpoint, `unixsock-stream//PATH/TO/SOCKET`: on this
/// machine only, reachable by whoever may write the socket file (the embedded device's lies in a
/// directory only its user can enter).
pub const UNIXSOCK: &str = "unixsock-stream";

/// The host of an endpoint `PROTO/HOST:PORT` (zenoh's `?metadata` and `#config` parts and the
/// port dropped, the brackets of an IPv6 address removed).
pub fn endpoint_host(endpoint: &str) -> &str {
    let address = endpoint.split_once('/').map_or(endpoint, |(_, a)| a);
    let address = address.split(['?', '#']).next().unwrap_or(address);
    let host = address.rsplit_once(':').map_or(address, |(h, _port)| h);
    host.trim_start_matches('[').trim_end_matches(']')
}

/// Whether an endpoint is on this machine only: a loopback address (`127.0.0.0/8`, `::1`,
/// `localhost`) or a Unix-domain socket.
fn is_loopback_endpoint(endpoint: &str) -> bool {
    if endpoint.split_once('/').is_some_and(|(p, _)| p == UNIXSOCK) {
        return true;
    }
    let host = endpoint_host(endpoint);
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// The endpoints a configuration lists under `key` (`listen/endpoints`, `connect/endpoints`).
fn endpoints(config: &zenoh::Config, key: &str) -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(json) = config.get_json(key)
        && let Ok(value) = serde_json::from_str::<serde_json::Value>(&json)
    {
        strings_in(&value, &mut out);
    }
    out
}

/// Every string inside a JSON value (an endpoint list is a list, or one list per mode).
fn strings_in(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| strings_in(v, out)),
        serde_json::Value::Object(map) => map.values().for_each(|v| strings_in(v, out)),
        _ => {}
    }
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
        set("scouting/gossip/enabled", "false")?;
        // Listen on nothing unless asked (a config file's own endpoints stay).
        if !self.listen.is_empty() || self.config_file.is_none() {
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
        self.check(&config)?;
        Ok(config)
    }

    /// Refuses what this build cannot honour or what would open the robot to the network.
    fn check(&self, config: &zenoh::Config) -> Result<(), ConfigError> {
        let listen = endpoints(config, "listen/endpoints");
        for endpoint in listen
            .iter()
            .chain(endpoints(config, "connect/endpoints").iter())
        {
            let protocol = endpoint.split_once('/').map_or("", |(p, _)| p);
            if !SUPPORTED_TRANSPORTS.contains(&protocol) {
                return Err(ConfigError(format!(
                    "endpoint {endpoint:?}: this build of zenoh has only the TCP, TLS and \
                     Unix-socket transports (tcp/HOST:PORT, tls/HOST:PORT, \
                     unixsock-stream//PATH); {protocol:?} cannot be honoured"
                )));
            }
        }
        let mtls = config
            .get_json("transport/link/tls/enable_mtls")
            .is_ok_and(|v| v.trim() == "true");
        let unauthenticated = |e: &&String| e.starts_with("tcp/") || !mtls;
        if let Some(open) = listen
            .iter()
            .filter(|e| !is_loopback_endpoint(e))
            .find(|e| e.starts_with("tls/") && !mtls)
        {
            return Err(ConfigError(format!(
                "refusing to listen on {open:?}: TLS without mutual authentication lets anyone \
                 who reaches it join. Set transport/link/tls/enable_mtls to true with the ward's \
                 certificates (rehab ward config)"
            )));
        }
        if !self.insecure_network
            && let Some(open) = listen
                .iter()
                .filter(unauthenticated)
                .find(|e| !is_loopback_endpoint(e))
        {
            return Err(ConfigError(format!(
                "refusing to listen on {open:?}: off loopback without TLS anyone on that network \
                 could arm the robot, move it and read the patient's movements. Listen on \
                 tcp/127.0.0.1:PORT, or pass --insecure-network to accept the risk"
            )));
        }
        if let Ok(json) = config.get_json("transport/auth/usrpwd")
            && let Ok(serde_json::Value::Object(usrpwd)) =
                serde_json::from_str::<serde_json::Value>(&json)
            && usrpwd.values().any(|v| !v.is_null())
        {
            return Err(ConfigError(
                "transport/auth/usrpwd is set, but this build of zenoh has no user/password \
                 authentication (feature auth_usrpwd): it would be silently ignored"
                    .into(),
            ));
        }
        if let Some(open) = self.insecure_listen(config) {
            tracing::warn!(
                endpoint = %open,
                "--insecure-network: listening off loopback WITHOUT TLS; anyone on this network \
                 can command the robot"
            );
        }
        Ok(())
    }

    /// The first listen endpoint off loopback of `config`, when `--insecure-network` allowed one.
    pub fn insecure_listen(&self, config: &zenoh::Config) -> Option<String> {
        if !self.insecure_network {
            return None;
        }
        endpoints(config, "listen/endpoints")
            .into_iter()
            .find(|e| e.starts_with("tcp/") && !is_loopback_endpoint(e))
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

/// A TCP port on 127.0.0.1 that is free now (the operating system picks it): the listen port of
/// an embedded device, a benchmark's or a test's. Another process may take it before it is bound,
/// so whoever binds it reports a failure to bind.
pub fn free_loopback_port() -> std::io::Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port())
}

mod local_socket;
pub use local_socket::LocalSocket;

#[cfg(test)]
mod tests {
    use super::*;

    fn listen(endpoints: &[&str], insecure: bool) -> Result<zenoh::Config, ConfigError> {
        ZenohArgs {
            listen: endpoints.iter().map(|e| (*e).to_owned()).collect(),
            mode: "peer".into(),
            insecure_network: insecure,
            ..Default::default()
        }
        .config()
    }

    #[test]
    fn nothing_listens_beyond_loopback_unless_asked() {
        for ok in [
            "tcp/127.0.0.1:7450",
            "tcp/[::1]:7450",
            "tcp/localhost:7450",
            "unixsock-stream//run/user/1000/rehab/device.sock",
        ] {
            listen(&[ok], false).unwrap();
        }
        for open in ["tcp/0.0.0.0:7450", "tcp/[::]:7450", "tcp/192.168.1.20:7450"] {
            let e = listen(&[open], false).unwrap_err().to_string();
            assert!(e.contains("--insecure-network") && e.contains(open), "{e}");
            let config = listen(&[open], true).unwrap();
            let args = ZenohArgs {
                listen: vec![open.into()],
                insecure_network: true,
                ..Default::default()
            };
            assert_eq!(args.insecure_listen(&config).as_deref(), Some(open));
        }
        // A client listens on nothing (zenoh's default would be tcp/[::]:0) and gossip is off.
        let client = ZenohArgs::client_of(DEFAULT_DEVICE_ENDPOINT)
            .config()
            .unwrap();
        assert_eq!(
            client
                .get_json("listen/endpoints")
                .unwrap()
                .replace(' ', ""),
            "[]"
        );
        assert_eq!(client.get_json("scouting/gossip/enabled").unwrap(), "false");
    }

    #[cfg(unix)]
    #[test]
    fn a_local_socket_lies_in_a_private_directory_that_goes_with_it() {
        use std::os::unix::fs::PermissionsExt as _;
        let socket = LocalSocket::new("test").unwrap();
        let path = socket.endpoint.strip_prefix("unixsock-stream/").unwrap();
        let dir = std::path::Path::new(path).parent().unwrap().to_owned();
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700, "{}", dir.display());
        listen(&[&socket.endpoint], false).unwrap();
        drop(socket);
        assert!(!dir.exists());
    }

    #[test]
    fn endpoint_hosts() {
        assert_eq!(endpoint_host("tls/127.0.0.1:7447"), "127.0.0.1");
        assert_eq!(endpoint_host("tls/[::1]:7447"), "::1");
        assert_eq!(endpoint_host("tls/ward:7447#iface=eth0"), "ward");
    }

    #[test]
    fn tls_off_loopback_needs_mutual_authentication() {
        let e = listen(&["tls/0.0.0.0:7447"], true).unwrap_err().to_string();
        assert!(e.contains("enable_mtls"), "{e}");
        let args = ZenohArgs {
            listen: vec!["tls/0.0.0.0:7447".into()],
            mode: "peer".into(),
            cfg: vec!["transport/link/tls/enable_mtls:true".into()],
            ..Default::default()
        };
        let config = args.config().unwrap();
        assert_eq!(args.insecure_listen(&config), None);
    }

    #[test]
    fn settings_this_build_cannot_honour_are_errors() {
        let e = listen(&["quic/127.0.0.1:7450"], false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("only the TCP, TLS and Unix-socket transports"),
            "{e}"
        );
        let e = ZenohArgs {
            cfg: vec![r#"transport/auth/usrpwd/user:"nurse""#.into()],
            mode: "peer".into(),
            ..Default::default()
        }
        .config()
        .unwrap_err()
        .to_string();
        assert!(e.contains("auth_usrpwd"), "{e}");
    }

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

    #[test]
    fn zenoh_runtime_layouts_zenoh_reads_pass_and_malformed_ones_say_what_is_wrong() {
        for good in [
            STATION_ZENOH_RUNTIME,
            "()",
            // zenoh-runtime's own example.
            "(rx: (handover: app), acc: (handover: app), app: (worker_threads: 2), \
             tx: (max_blocking_threads: 1))",
        ] {
            assert!(check_zenoh_runtime(good).is_ok(), "{good}");
        }
        for (bad, what) in [
            ("(rx: handover)", "rx: handover"),
            ("fast please", "fast please"),
            ("(bogus: ())", "bogus"),
            ("(rx: (handover: nowhere))", "nowhere"),
            ("(rx: (workers: 2))", "workers"),
            ("(app: (worker_threads: 0))", "app has 0 worker"),
            (
                "(net: (max_blocking_threads: 0))",
                "net has 1 worker and 0 blocking",
            ),
        ] {
            let e = check_zenoh_runtime(bad).expect_err(bad).to_string();
            assert!(
                e.starts_with(&format!("ZENOH_RUNTIME={bad:?} is not a layout")),
                "{e}"
            );
            assert!(e.contains(what), "{bad}: {e}");
            assert!(e.contains(STATION_ZENOH_RUNTIME), "the way out: {e}");
        }
    }

    #[test]
    fn the_layout_names_every_runtime_zenoh_has() {
        // A runtime added to zenoh (or renamed) must be added here, or its layouts are refused.
        for runtime in zenoh_runtime::ZRuntime::iter() {
            let layout = format!("({runtime}: (worker_threads: 1))");
            assert!(check_zenoh_runtime(&layout).is_ok(), "{layout}");
        }
        assert_eq!(zenoh_runtime::ZRuntime::iter().count(), 5);
    }
}
