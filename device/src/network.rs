//! The device's side of zenoh: subscribers that validate commands and queue them for the loop,
//! the e-stop keys, the profile queryable, the liveliness token, the ping echo, and the publisher
//! thread that sends what the loop hands over. Nothing here runs on the control-loop thread.

use crate::control_loop::{LoopCommand, StopSource};
use crate::profile::DeviceProfile;
use crate::protocol::{
    self, DeviceKeys, DeviceStateMsg, EmergencyStopMsg, GLOBAL_ESTOP_KEY, MessageError,
    PROTOCOL_VERSION, RejectedMsg, StatusMsg,
};
use crate::runner::{DeviceCommand, LoopChannels, Outbound};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::thread::JoinHandle;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};

/// Decodes and validates one command payload.
type CommandDecoder = Box<dyn Fn(&[u8]) -> Result<DeviceCommand, MessageError> + Send + Sync>;

/// Errors starting the node.
#[derive(Debug, thiserror::Error)]
#[error("zenoh: {0}")]
pub struct NetworkError(String);

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> NetworkError + '_ {
    move |e| NetworkError(format!("{what}: {e}"))
}

/// Everything declared on the session for one device; dropping it undeclares them.
pub struct DeviceNode {
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
    publisher_thread: Option<JoinHandle<()>>,
}

impl DeviceNode {
    /// The publisher thread, to be woken by the loop after each tick.
    pub fn publisher(&self) -> Option<std::thread::Thread> {
        self.publisher_thread.as_ref().map(|h| h.thread().clone())
    }

    /// Declares everything for device `keys` on `session`.
    pub fn start(
        session: &zenoh::Session,
        keys: &DeviceKeys,
        profile: &DeviceProfile,
        channels: &LoopChannels,
    ) -> Result<Self, NetworkError> {
        let (reject_tx, reject_rx) = mpsc::channel::<RejectedMsg>();
        let profile = Arc::new(profile.clone());
        let mut subscribers = Vec::new();

        // A command subscriber: decode + validate off the loop, then queue; refusals are published.
        let mut subscribe = |key: &str, handle: CommandDecoder| {
            let channels = channels.clone();
            let reject = reject_tx.clone();
            let key_name = key.to_owned();
            let sub = session
                .declare_subscriber(key)
                .callback(move |sample| {
                    let bytes = sample.payload().to_bytes();
                    let refusal = match handle(&bytes) {
                        Ok(command) if channels.send(command) => None,
                        Ok(_) => Some("the control loop's command queue is full".to_owned()),
                        Err(e) => Some(e.to_string()),
                    };
                    if let Some(reason) = refusal {
                        let _ = reject.send(RejectedMsg {
                            version: PROTOCOL_VERSION,
                            key: key_name.clone(),
                            reason,
                        });
                    }
                })
                .wait()
                .map_err(zerr(key))?;
            subscribers.push(sub);
            Ok::<(), NetworkError>(())
        };
        let p = profile.clone();
        subscribe(
            &keys.proxy,
            Box::new(move |b| protocol::validate_proxy(b, &p).map(DeviceCommand::Loop)),
        )?;
        subscribe(
            &keys.heartbeat,
            Box::new(|b| {
                protocol::validate_heartbeat(b).map(|_| DeviceCommand::Loop(LoopCommand::Heartbeat))
            }),
        )?;
        let p = profile.clone();
        subscribe(
            &keys.control,
            Box::new(move |b| protocol::validate_control(b, &p).map(DeviceCommand::Loop)),
        )?;
        let p = profile.clone();
        subscribe(
            &keys.patient,
            Box::new(move |b| {
                protocol::validate_patient_target(b, &p)
                    .map(|(t, m)| DeviceCommand::PatientTarget(t, m))
            }),
        )?;
        // Emergency stop: any payload stops, on the device's key and the global one.
        for key in [keys.estop.as_str(), GLOBAL_ESTOP_KEY] {
            let channels = channels.clone();
            let sub = session
                .declare_subscriber(key)
                .callback(move |sample| {
                    // Never refused: a stop that cannot be queued is retried until it is.
                    let command =
                        DeviceCommand::Loop(LoopCommand::EmergencyStop(StopSource::Message));
                    while channels.commands.push(command).is_err() {
                        std::thread::yield_now();
                    }
                    let bytes = sample.payload().to_bytes();
                    match serde_json::from_slice::<EmergencyStopMsg>(&bytes) {
                        Ok(m) => {
                            tracing::warn!(source = %m.source, reason = %m.reason, "emergency stop")
                        }
                        Err(_) => {
                            tracing::warn!(bytes = bytes.len(), "emergency stop (unparsed payload)")
                        }
                    }
                })
                .wait()
                .map_err(zerr(key))?;
            subscribers.push(sub);
        }
        // Ping → pong, echoed at once from the callback (round-trip measurements).
        let pong = session
            .declare_publisher(keys.pong.clone())
            .congestion_control(CongestionControl::Drop)
            .priority(Priority::RealTime)
            .express(true)
            .wait()
            .map_err(zerr(&keys.pong))?;
        let sub = session
            .declare_subscriber(&keys.ping)
            .callback(move |sample| {
                let _ = pong.put(sample.payload().clone()).wait();
            })
            .wait()
            .map_err(zerr(&keys.ping))?;
        subscribers.push(sub);

        let profile_json =
            serde_json::to_string(profile.as_ref()).map_err(|e| NetworkError(e.to_string()))?;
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

        let publisher_thread = Some(spawn_publisher(
            session,
            keys,
            profile.dof(),
            channels.clone(),
            reject_rx,
        )?);
        Ok(Self {
            _subscribers: subscribers,
            _queryable: queryable,
            _token: token,
            publisher_thread,
        })
    }

    /// Waits for the publisher thread after the loop's stop flag was set.
    pub fn join(mut self) {
        if let Some(h) = self.publisher_thread.take() {
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

fn spawn_publisher(
    session: &zenoh::Session,
    keys: &DeviceKeys,
    dof: usize,
    channels: LoopChannels,
    rejects: mpsc::Receiver<RejectedMsg>,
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
    let input = session
        .declare_publisher(keys.input.clone())
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(zerr(&keys.input))?;
    std::thread::Builder::new()
        .name("device-publisher".into())
        .spawn(move || {
            loop {
                while let Some(out) = channels.outbound.pop() {
                    let result = match out {
                        Outbound::State(s) => {
                            let r = state
                                .put(protocol::encode_cdr(&DeviceStateMsg::from_sample(&s, dof)))
                                .wait();
                            if r.is_err() {
                                channels.publish_failed.fetch_add(1, Ordering::Relaxed);
                            }
                            r
                        }
                        Outbound::Status {
                            time,
                            state: st,
                            cause,
                        } => {
                            let msg = StatusMsg::new(time, st, cause);
                            status
                                .put(serde_json::to_string(&msg).unwrap_or_default())
                                .wait()
                        }
                        Outbound::Stats(msg) => stats
                            .put(serde_json::to_string(&msg).unwrap_or_default())
                            .wait(),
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
                while let Ok(r) = rejects.try_recv() {
                    tracing::info!(key = %r.key, reason = %r.reason, "command rejected");
                    let _ = rejected
                        .put(serde_json::to_string(&r).unwrap_or_default())
                        .wait();
                }
                if channels.stop.load(Ordering::Relaxed) && channels.outbound.is_empty() {
                    break;
                }
                std::thread::park_timeout(std::time::Duration::from_millis(5));
            }
        })
        .map_err(|e| NetworkError(format!("starting the publisher thread: {e}")))
}
