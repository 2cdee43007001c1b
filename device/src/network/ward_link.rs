//! A station's link to its ward: a thread that opens the station's session with the ward's router
//! (client mode, TLS with the station's certificate), retrying until the router answers, then
//! declares on it what the ward may see and do of this device — its control commands, the
//! e-stops, its profile, its liveliness token, its status, statistics and refusals — and holds
//! them until the device stops. The state stream and the haptic commands never go on it.
//!
//! zenoh's client mode reconnects to the router by itself when a link drops; this thread only
//! covers a router that is not there yet when the station starts.

use super::{
    CommandDecoder, NetworkError, Rejections, WardPublishers, control_decoder, declare_command,
    declare_estops, declare_presence,
};
use crate::profile::DeviceProfile;
use crate::protocol::DeviceKeys;
use crate::runner::LoopChannels;
use std::sync::atomic::Ordering;
use std::sync::{Arc, OnceLock};
use std::thread::JoinHandle;
use std::time::Duration;
use zenoh::Wait as _;

/// How long between two tries to reach the router.
const RETRY: Duration = Duration::from_secs(1);
/// A failure to reach the router is logged at most this often.
const LOG_EVERY: Duration = Duration::from_secs(30);

/// What the device shows and hears on its ward.
pub(crate) struct StationSurface {
    pub keys: DeviceKeys,
    pub profile: Arc<DeviceProfile>,
    pub profile_json: String,
    pub channels: LoopChannels,
    pub rejections: Arc<Rejections>,
    pub publishers: Arc<OnceLock<WardPublishers>>,
}

/// Starts the station's ward thread; it ends when the device's stop flag is set.
pub(crate) fn spawn(
    config: zenoh::Config,
    surface: StationSurface,
) -> Result<JoinHandle<()>, NetworkError> {
    std::thread::Builder::new()
        .name("device-ward".into())
        .spawn(move || run(config, &surface))
        .map_err(|e| NetworkError(format!("starting the ward thread: {e}")))
}

fn stopped(surface: &StationSurface) -> bool {
    surface.channels.stop.load(Ordering::Relaxed)
}

fn run(config: zenoh::Config, surface: &StationSurface) {
    let clock = crate::timekeeping::MonotonicClock::new();
    let mut last_log: Option<f64> = None;
    let session = loop {
        if stopped(surface) {
            return;
        }
        match zenoh::open(config.clone()).wait() {
            Ok(session) => break session,
            Err(e) => {
                let now = clock.now();
                if last_log.is_none_or(|t| now - t >= LOG_EVERY.as_secs_f64()) {
                    tracing::warn!(
                        "ward: the router does not answer yet ({e}); the station runs on its own \
                         and tries again every second"
                    );
                    last_log = Some(now);
                }
                std::thread::park_timeout(RETRY);
            }
        }
    };
    match declare(&session, surface) {
        Ok(held) => {
            tracing::info!(station = %surface.keys.id, "ward: joined through the router");
            while !stopped(surface) {
                std::thread::park_timeout(Duration::from_millis(100));
            }
            drop(held);
        }
        Err(e) => tracing::error!("ward: declaring the station on the ward failed: {e}"),
    }
    let _ = session.close().wait();
}

/// What the ward's session holds for the device; dropping it undeclares them.
struct Declared {
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

fn declare(session: &zenoh::Session, s: &StationSurface) -> Result<Declared, NetworkError> {
    let control: CommandDecoder = control_decoder(&s.profile);
    let mut subscribers = vec![declare_command(
        session,
        &s.keys.control,
        control,
        &s.channels,
        &s.rejections,
    )?];
    subscribers.extend(declare_estops(session, &s.keys, &s.channels)?);
    let (queryable, token) = declare_presence(session, &s.keys, s.profile_json.clone())?;
    let _ = s.publishers.set(WardPublishers::declare(session, &s.keys)?);
    Ok(Declared {
        _subscribers: subscribers,
        _queryable: queryable,
        _token: token,
    })
}
