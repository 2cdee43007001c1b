//! The device's side of zenoh: subscribers that validate commands and queue them for the loop,
//! the e-stop keys, the profile queryable, the liveliness token, the ping echo, and the publisher
//! thread that sends what the loop hands over. Nothing here runs on the control-loop thread.
//!
//! Floods: every key has a size limit ([`protocol::max_payload`]) checked before decoding;
//! heartbeats are coalesced (a flag, latest wins) and never take a queue slot; refusals go into a
//! bounded queue (the rest are only counted), are published after the state, and are logged as one
//! summary line per second, never one line per refusal.

mod emg_link;
mod ward_link;

pub use emg_link::EmgNode;

use ward_link::{SessionSummarySlot, WardPublishers};

use crate::control_loop::{LoopCommand, StopSource};
use crate::foxglove_live::{DeviceLiveView, LiveChannels};
use crate::profile::DeviceProfile;
use crate::protocol::{
    self, ArmJointsMsg, DeviceKeys, DeviceStateMsg, EmergencyStopMsg, GLOBAL_ESTOP_KEY,
    MessageError, PROTOCOL_VERSION, RejectedMsg, StationSummaryMsg, StatusMsg,
};
use crate::runner::{DeviceCommand, LoopChannels, Outbound};
use crossbeam_queue::ArrayQueue;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::thread::JoinHandle;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};

/// Decodes and validates one command payload; `None`: handled without the queue (a heartbeat).
pub(crate) type CommandDecoder =
    Box<dyn Fn(&[u8]) -> Result<Option<DeviceCommand>, MessageError> + Send + Sync>;

/// How often the station's summary is published, s (10 Hz: a ward view's card).
const STATION_SUMMARY_PERIOD: f64 = 0.1;
/// An app's session summary older than this is left out of the station's, s (no app there).
const SESSION_SUMMARY_STALE: f64 = 2.0;

/// What the publisher thread needs beyond the station's own session: the ward's publishers (set
/// once the ward session is up), the app's latest session summary, and the Foxglove live view
/// (`--foxglove-live`) it feeds, if any.
struct PublisherSources {
    ward: Arc<OnceLock<WardPublishers>>,
    session_summary: Arc<SessionSummarySlot>,
    live: Option<DeviceLiveView>,
}

/// Refused commands waiting to be published: at most this many; more are only counted.
const REJECTION_QUEUE: usize = 64;
/// Refusals published per pass of the publisher (after every pending state sample).
const REJECTIONS_PER_PASS: usize = 8;

/// Refused commands on their way to the `rejected` key and the log.
#[derive(Debug)]
pub(crate) struct Rejections {
    queue: ArrayQueue<RejectedMsg>,
    total: AtomicU64,
}

impl Rejections {
    fn push(&self, key: &str, reason: String) {
        self.total.fetch_add(1, Ordering::Relaxed);
        let _ = self.queue.push(RejectedMsg {
            version: PROTOCOL_VERSION,
            key: key.to_owned(),
            reason,
        });
    }
}

/// Errors starting the node.
#[derive(Debug, thiserror::Error)]
#[error("zenoh: {0}")]
pub struct NetworkError(pub(crate) String);

pub(crate) fn zerr(what: &str) -> impl Fn(zenoh::Error) -> NetworkError + '_ {
    move |e| NetworkError(format!("{what}: {e}"))
}

/// Everything declared on the session for one device; dropping it undeclares them.
pub struct DeviceNode {
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
    publisher_thread: Option<JoinHandle<()>>,
    ward_thread: Option<JoinHandle<()>>,
}

impl DeviceNode {
    /// The publisher thread, to be woken by the loop after each tick.
    pub fn publisher(&self) -> Option<std::thread::Thread> {
        self.publisher_thread.as_ref().map(|h| h.thread().clone())
    }

    /// Declares everything for device `keys` on `session`. `insecure_listen`: the endpoint off
    /// loopback it listens on without TLS, if any (said in every status message). `ward`: the
    /// session linking the station to its ward's router, if any: on it the device hears its
    /// control commands, the session requests for its app and the e-stops, answers its profile,
    /// holds its liveliness token and publishes its summary, status, statistics and refusals;
    /// never its state stream or the haptic commands, which stay on the station's own `session`
    /// (docs/ward.md). The ward's session is
    /// opened on a thread of its own, retried until the router answers: the station runs without.
    /// `live`: the channels of a Foxglove live server ([`crate::foxglove_live::device_channels`])
    /// the publisher thread feeds with each state and status it publishes.
    pub fn start(
        session: &zenoh::Session,
        keys: &DeviceKeys,
        profile: &DeviceProfile,
        channels: &LoopChannels,
        insecure_listen: Option<String>,
        ward: Option<zenoh::Config>,
        live: Option<LiveChannels>,
    ) -> Result<Self, NetworkError> {
        let rejections = Arc::new(Rejections {
            queue: ArrayQueue::new(REJECTION_QUEUE),
            total: AtomicU64::new(0),
        });
        let profile = Arc::new(profile.clone());
        let mut subscribers = Vec::new();

        let mut subscribe = |key: &str, handle: CommandDecoder| {
            subscribers.push(declare_command(
                session,
                key,
                handle,
                channels,
                &rejections,
            )?);
            Ok::<(), NetworkError>(())
        };
        let p = profile.clone();
        subscribe(
            &keys.proxy,
            Box::new(move |b| {
                protocol::validate_proxy(b, &p).map(|c| Some(DeviceCommand::Loop(c)))
            }),
        )?;
        let hb = channels.clone();
        subscribe(
            &keys.heartbeat,
            Box::new(move |b| {
                protocol::validate_heartbeat(b).map(|_| {
                    hb.heartbeat();
                    None
                })
            }),
        )?;
        let p = profile.clone();
        subscribe(
            &keys.assistance,
            Box::new(move |b| {
                protocol::validate_assistance(b, &p).map(|c| Some(DeviceCommand::Loop(c)))
            }),
        )?;
        subscribe(&keys.control, control_decoder(&profile))?;
        let p = profile.clone();
        subscribe(
            &keys.patient,
            Box::new(move |b| {
                protocol::validate_patient_target(b, &p)
                    .map(|(t, m)| Some(DeviceCommand::PatientTarget(t, m)))
            }),
        )?;
        // The app's session summary, kept for the station's summary (never sent to the loop).
        let summary = Arc::new(SessionSummarySlot::default());
        let slot = summary.clone();
        subscribe(
            &keys.session_summary,
            Box::new(move |b| {
                protocol::validate_session_summary(b).map(|m| {
                    slot.store(m);
                    None
                })
            }),
        )?;
        // Session requests (start, pause, stop) go on to the station's app on `session`.
        let session_out = Arc::new(
            session
                .declare_publisher(keys.session.clone())
                .wait()
                .map_err(zerr(&keys.session))?,
        );
        subscribers.push(declare_session_relay(
            session,
            keys,
            session_out.clone(),
            channels,
            &rejections,
        )?);
        // Emergency stop: any payload stops, on the device's key and the global one.
        subscribers.extend(declare_estops(session, keys, channels)?);
        // Ping → pong, echoed at once from the callback (round-trip measurements).
        let pong = session
            .declare_publisher(keys.pong.clone())
            .congestion_control(CongestionControl::Drop)
            .priority(Priority::RealTime)
            .express(true)
            .wait()
            .map_err(zerr(&keys.pong))?;
        let reject = rejections.clone();
        let ping_key = keys.ping.clone();
        let sub = session
            .declare_subscriber(&keys.ping)
            .callback(move |sample| {
                // Only a well-formed ping is echoed (an echo of any size would amplify a flood).
                let bytes = sample.payload().to_bytes();
                match protocol::validate_ping(&bytes) {
                    Ok(()) => {
                        let _ = pong.put(sample.payload().clone()).wait();
                    }
                    Err(e) => reject.push(&ping_key, e.to_string()),
                }
            })
            .wait()
            .map_err(zerr(&keys.ping))?;
        subscribers.push(sub);

        let profile_json =
            serde_json::to_string(profile.as_ref()).map_err(|e| NetworkError(e.to_string()))?;
        let (queryable, token) = declare_presence(session, keys, profile_json.clone())?;
        let ward_publishers = Arc::new(OnceLock::new());
        let ward_thread = ward
            .map(|config| {
                ward_link::spawn(
                    config,
                    ward_link::StationSurface {
                        keys: keys.clone(),
                        profile: profile.clone(),
                        profile_json,
                        channels: channels.clone(),
                        rejections: rejections.clone(),
                        publishers: ward_publishers.clone(),
                        session_out,
                    },
                )
            })
            .transpose()?;
        let publisher_thread = Some(spawn_publisher(
            session,
            keys,
            profile.dof(),
            channels.clone(),
            rejections,
            insecure_listen,
            PublisherSources {
                ward: ward_publishers,
                session_summary: summary,
                live: live.map(DeviceLiveView::new),
            },
        )?);
        Ok(Self {
            _subscribers: subscribers,
            _queryable: queryable,
            _token: token,
            publisher_thread,
            ward_thread,
        })
    }

    /// Waits for the publisher thread (and the ward's, if any) after the loop's stop flag was set.
    pub fn join(mut self) {
        for h in [self.publisher_thread.take(), self.ward_thread.take()]
            .into_iter()
            .flatten()
        {
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

/// A command subscriber on `session`: decode + validate off the loop, then queue; refusals are
/// published.
pub(crate) fn declare_command(
    session: &zenoh::Session,
    key: &str,
    handle: CommandDecoder,
    channels: &LoopChannels,
    rejections: &Arc<Rejections>,
) -> Result<zenoh::pubsub::Subscriber<()>, NetworkError> {
    let channels = channels.clone();
    let reject = rejections.clone();
    let key_name = key.to_owned();
    let limit = protocol::max_payload(key);
    session
        .declare_subscriber(key)
        .callback(move |sample| {
            let size = sample.payload().len();
            let refusal = if size > limit {
                Some(MessageError::TooLarge { bytes: size, limit }.to_string())
            } else {
                let bytes = sample.payload().to_bytes();
                match handle(&bytes) {
                    Ok(None) => None,
                    Ok(Some(command)) if channels.send(command) => None,
                    Ok(Some(_)) => Some("the control loop's command queue is full".to_owned()),
                    Err(e) => Some(e.to_string()),
                }
            };
            if let Some(reason) = refusal {
                reject.push(&key_name, reason);
            }
        })
        .wait()
        .map_err(zerr(key))
}

/// `cmd/session` on `on` (the station's own session or the ward's): a command subscriber
/// ([`declare_command`]) whose valid requests are handed to the station's app on `session` instead
/// of the loop.
pub(crate) fn declare_session_relay(
    on: &zenoh::Session,
    keys: &DeviceKeys,
    out: Arc<zenoh::pubsub::Publisher<'static>>,
    channels: &LoopChannels,
    rejections: &Arc<Rejections>,
) -> Result<zenoh::pubsub::Subscriber<()>, NetworkError> {
    let relay: CommandDecoder = Box::new(move |bytes| {
        protocol::validate_session_request(bytes).map(|m| {
            tracing::info!(action = ?m.action, source = %m.source, "session request");
            let _ = out.put(bytes.to_vec()).wait();
            None
        })
    });
    declare_command(on, &keys.session_request, relay, channels, rejections)
}

/// The decoder of `cmd/control` (arm, disarm, reset, gains) for `profile`.
pub(crate) fn control_decoder(profile: &Arc<DeviceProfile>) -> CommandDecoder {
    let p = profile.clone();
    Box::new(move |b| protocol::validate_control(b, &p).map(|c| Some(DeviceCommand::Loop(c))))
}

/// The e-stop subscribers (the device's key and the global one) on `session`.
pub(crate) fn declare_estops(
    session: &zenoh::Session,
    keys: &DeviceKeys,
    channels: &LoopChannels,
) -> Result<Vec<zenoh::pubsub::Subscriber<()>>, NetworkError> {
    let mut subscribers = Vec::new();
    for key in [keys.estop.as_str(), GLOBAL_ESTOP_KEY] {
        let channels = channels.clone();
        let sub = session
            .declare_subscriber(key)
            .callback(move |sample| {
                // Never refused: a stop that cannot be queued is retried until it is.
                let command = DeviceCommand::Loop(LoopCommand::EmergencyStop(StopSource::Message));
                while channels.commands.push(command).is_err() {
                    std::thread::yield_now();
                }
                // Who and why, for the log, from a payload of a sane size only.
                let size = sample.payload().len();
                let parsed = (size <= protocol::MAX_JSON_BYTES)
                    .then(|| {
                        serde_json::from_slice::<EmergencyStopMsg>(&sample.payload().to_bytes())
                            .ok()
                    })
                    .flatten();
                match parsed {
                    Some(m) => {
                        tracing::warn!(source = %m.source, reason = %m.reason, "emergency stop")
                    }
                    None => tracing::warn!(bytes = size, "emergency stop (unparsed payload)"),
                }
            })
            .wait()
            .map_err(zerr(key))?;
        subscribers.push(sub);
    }
    Ok(subscribers)
}

/// The profile queryable and the liveliness token on `session`.
pub(crate) fn declare_presence(
    session: &zenoh::Session,
    keys: &DeviceKeys,
    profile_json: String,
) -> Result<
    (
        zenoh::query::Queryable<()>,
        zenoh::liveliness::LivelinessToken,
    ),
    NetworkError,
> {
    let queryable = session
        .declare_queryable(&keys.profile)
        .callback(move |query| {
            let _ = query
                .reply(query.key_expr().clone(), profile_json.clone())
                .wait();
        })
        .wait()
        .map_err(zerr(&keys.profile))?;
    let token = session
        .liveliness()
        .declare_token(&keys.alive)
        .wait()
        .map_err(zerr(&keys.alive))?;
    Ok((queryable, token))
}

/// Puts `json` on the station's own session and, once the ward's session is up, on the ward's
/// (whose failures are not the station's: only the station's own result is returned).
fn put_here_and_on_ward(
    here: &zenoh::pubsub::Publisher<'static>,
    ward: Option<&zenoh::pubsub::Publisher<'static>>,
    json: String,
) -> zenoh::Result<()> {
    if let Some(w) = ward {
        let _ = w.put(json.clone()).wait();
    }
    here.put(json).wait()
}

fn spawn_publisher(
    session: &zenoh::Session,
    keys: &DeviceKeys,
    dof: usize,
    channels: LoopChannels,
    rejections: Arc<Rejections>,
    insecure_listen: Option<String>,
    PublisherSources {
        ward,
        session_summary,
        mut live,
    }: PublisherSources,
) -> Result<JoinHandle<()>, NetworkError> {
    // Block, not Drop: this thread may wait on a congested link (the loop never does; its
    // one-second queue absorbs it and counts what it cannot), so no sample is lost silently.
    let state = session
        .declare_publisher(keys.state.clone())
        .congestion_control(CongestionControl::Block)
        .priority(Priority::RealTime)
        .wait()
        .map_err(zerr(&keys.state))?;
    let status = session
        .declare_publisher(keys.status.clone())
        .wait()
        .map_err(zerr(&keys.status))?;
    let stats = session
        .declare_publisher(keys.stats.clone())
        .wait()
        .map_err(zerr(&keys.stats))?;
    let rejected = session
        .declare_publisher(keys.rejected.clone())
        .wait()
        .map_err(zerr(&keys.rejected))?;
    let summary = session
        .declare_publisher(keys.summary.clone())
        .congestion_control(CongestionControl::Drop)
        .wait()
        .map_err(zerr(&keys.summary))?;
    let arm_truth = session
        .declare_publisher(keys.arm_truth.clone())
        .congestion_control(CongestionControl::Drop)
        .wait()
        .map_err(zerr(&keys.arm_truth))?;
    let input = session
        .declare_publisher(keys.input.clone())
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(zerr(&keys.input))?;
    std::thread::Builder::new()
        .name("device-publisher".into())
        .spawn(move || {
            let clock = crate::timekeeping::MonotonicClock::new();
            let mut next_summary = 1.0;
            let mut summarised = 0_u64;
            let mut last_refusal: Option<RejectedMsg> = None;
            let mut station = StationSummaryMsg {
                version: PROTOCOL_VERSION,
                time: 0.0,
                state: crate::control_loop::SafetyState::Idle,
                cause: String::new(),
                session: None,
            };
            let mut next_station_summary = 0.0;
            let mut next_ward_state = f64::NEG_INFINITY;
            loop {
                while let Some(out) = channels.outbound.pop() {
                    let result = match out {
                        Outbound::State(s) => {
                            let msg = DeviceStateMsg::from_sample(&s, dof).on_grid();
                            // Downsampled for a console that follows the station, only then.
                            if let Some(w) = ward.get()
                                && w.followed.load(Ordering::Relaxed)
                                && s.time >= next_ward_state
                            {
                                next_ward_state = s.time + 1.0 / ward_link::WARD_STATE_HZ;
                                let _ = w.state.put(protocol::encode_cdr(&msg)).wait();
                            }
                            let cdr = protocol::encode_cdr(&msg);
                            if let Some(view) = &mut live {
                                view.on_state(&msg, &cdr);
                            }
                            let r = state.put(cdr).wait();
                            if r.is_err() {
                                channels.publish_failed.fetch_add(1, Ordering::Relaxed);
                            }
                            if let Some(t) = s.arm_truth {
                                let truth = ArmJointsMsg {
                                    version: PROTOCOL_VERSION,
                                    measured_swivel: 1,
                                    sequence: s.sequence,
                                    time: s.time,
                                    joints: t.joints,
                                    swivel: t.swivel,
                                }
                                .on_grid();
                                let _ = arm_truth.put(protocol::encode_cdr(&truth)).wait();
                            }
                            r
                        }
                        Outbound::Status {
                            time,
                            state: st,
                            cause,
                        } => {
                            let msg = StatusMsg {
                                insecure_listen: insecure_listen.clone(),
                                ..StatusMsg::new(time, st, cause)
                            };
                            if let Some(view) = &mut live {
                                view.on_status(msg.time, msg.state, &msg.cause);
                            }
                            // A change of state goes into the station's summary at once
                            // (a ward's card shows a fault without waiting for the next tenth).
                            if station.state != msg.state {
                                next_station_summary = f64::NEG_INFINITY;
                            }
                            (station.time, station.state) = (msg.time, msg.state);
                            station.cause.clone_from(&msg.cause);
                            let json = serde_json::to_string(&msg).unwrap_or_default();
                            put_here_and_on_ward(&status, ward.get().map(|w| &w.status), json)
                        }
                        Outbound::Stats(msg) => {
                            let json = serde_json::to_string(&msg).unwrap_or_default();
                            put_here_and_on_ward(&stats, ward.get().map(|w| &w.stats), json)
                        }
                        Outbound::Input { time, pressed } => {
                            let msg = protocol::InputMsg {
                                version: PROTOCOL_VERSION,
                                time,
                                input: "user_button".into(),
                                pressed,
                            };
                            input
                                .put(serde_json::to_string(&msg).unwrap_or_default())
                                .wait()
                        }
                    };
                    if let Err(e) = result {
                        tracing::debug!("publish failed: {e}");
                    }
                }
                // Refusals after the state, a few per pass: a storm of them never delays a sample.
                for _ in 0..REJECTIONS_PER_PASS {
                    let Some(r) = rejections.queue.pop() else {
                        break;
                    };
                    let json = serde_json::to_string(&r).unwrap_or_default();
                    let on_ward = ward.get().map(|w| &w.rejected);
                    let _ = put_here_and_on_ward(&rejected, on_ward, json);
                    last_refusal = Some(r);
                }
                let now = clock.now();
                if now >= next_station_summary {
                    next_station_summary = now + STATION_SUMMARY_PERIOD;
                    station.session = session_summary.latest(SESSION_SUMMARY_STALE);
                    let json = serde_json::to_string(&station).unwrap_or_default();
                    let _ = put_here_and_on_ward(&summary, ward.get().map(|w| &w.summary), json);
                }
                if now >= next_summary {
                    next_summary = now + 1.0;
                    let total = rejections.total.load(Ordering::Relaxed);
                    if total > summarised {
                        let (key, reason) = last_refusal
                            .as_ref()
                            .map_or(("", ""), |r| (r.key.as_str(), r.reason.as_str()));
                        tracing::info!(
                            rejected = total - summarised,
                            total,
                            last_key = key,
                            last_reason = reason,
                            "commands rejected in the last second"
                        );
                        summarised = total;
                    }
                }
                if channels.stop.load(Ordering::Relaxed) && channels.outbound.is_empty() {
                    break;
                }
                std::thread::park_timeout(std::time::Duration::from_millis(5));
            }
        })
        .map_err(|e| NetworkError(format!("starting the publisher thread: {e}")))
}
