//! A client of a device over zenoh: what the app's haptic thread, the tests and the benchmarks use
//! to read state and send commands. It speaks only the documented protocol.

#![allow(clippy::disallowed_methods)] // Network timeouts read the wall clock; no control law does.

use crate::profile::DeviceProfile;
use crate::protocol::{
    self, ControlAction, ControlMsg, DeviceKeys, DeviceStateMsg, EmergencyStopMsg, HeartbeatMsg,
    PROTOCOL_VERSION, PatientTargetMsg, ProxyCommandMsg, RejectedMsg, StatsMsg, StatusMsg,
};
use std::sync::mpsc;
use std::time::Duration;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};

/// Errors of the client.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// A zenoh call failed.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// No reply in time.
    #[error("no reply from {0} in time")]
    Timeout(String),
    /// A reply did not decode.
    #[error("{0}")]
    Message(#[from] protocol::MessageError),
}

fn zerr(e: zenoh::Error) -> ClientError {
    ClientError::Zenoh(e.to_string())
}

/// Subscribes to `key`, decoding each sample with `decode` into a channel; undecodable samples are
/// skipped. The subscriber is kept in `subscribers` (dropping it ends the stream).
fn subscribe<T: Send + 'static>(
    session: &zenoh::Session,
    key: &str,
    decode: fn(&[u8]) -> Option<T>,
    subscribers: &mut Vec<zenoh::pubsub::Subscriber<()>>,
) -> Result<mpsc::Receiver<T>, ClientError> {
    let (tx, rx) = mpsc::channel();
    let subscriber = session
        .declare_subscriber(key)
        .callback(move |sample| {
            if let Some(m) = decode(&sample.payload().to_bytes()) {
                let _ = tx.send(m);
            }
        })
        .wait()
        .map_err(zerr)?;
    subscribers.push(subscriber);
    Ok(rx)
}

/// A client of one device.
pub struct DeviceClient {
    session: zenoh::Session,
    keys: DeviceKeys,
    proxy: zenoh::pubsub::Publisher<'static>,
    heartbeat: zenoh::pubsub::Publisher<'static>,
    ping: zenoh::pubsub::Publisher<'static>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

/// What the client receives, through channels.
pub struct DeviceStreams {
    /// State samples.
    pub state: mpsc::Receiver<DeviceStateMsg>,
    /// Status changes.
    pub status: mpsc::Receiver<StatusMsg>,
    /// Refused commands.
    pub rejected: mpsc::Receiver<RejectedMsg>,
    /// Pong echoes of pings.
    pub pong: mpsc::Receiver<HeartbeatMsg>,
    /// Loop statistics (1 Hz).
    pub stats: mpsc::Receiver<StatsMsg>,
    /// The device's operator inputs (the therapist's button), on change.
    pub input: mpsc::Receiver<protocol::InputMsg>,
    /// Requests about the station's session from a console (start, pause, resume, stop).
    pub session_requests: mpsc::Receiver<protocol::SessionRequestMsg>,
    /// Blocks of surface EMG (a device with a montage), each checked by
    /// [`protocol::validate_emg_block`]; a refused block is logged (its scans then show as a gap).
    pub emg: mpsc::Receiver<protocol::EmgBlockMsg>,
    /// A simulated patient's true arm joints (`sim/arm_truth`), every tick.
    pub arm_truth: mpsc::Receiver<protocol::ArmJointsMsg>,
}

impl DeviceClient {
    /// Opens a session with `config` and subscribes to device `id`.
    pub fn connect(config: zenoh::Config, id: &str) -> Result<(Self, DeviceStreams), ClientError> {
        let keys = DeviceKeys::new(id).map_err(ClientError::Zenoh)?;
        let session = zenoh::open(config).wait().map_err(zerr)?;
        let fast = |key: &str| {
            session
                .declare_publisher(key.to_owned())
                .congestion_control(CongestionControl::Drop)
                .priority(Priority::RealTime)
                .express(true)
                .wait()
                .map_err(zerr)
        };
        let proxy = fast(&keys.proxy)?;
        let heartbeat = fast(&keys.heartbeat)?;
        let ping = fast(&keys.ping)?;
        let mut subscribers = Vec::new();
        let state = subscribe(
            &session,
            &keys.state,
            |b| DeviceStateMsg::decode(b).ok(),
            &mut subscribers,
        )?;
        let status = subscribe(
            &session,
            &keys.status,
            |b| protocol::decode_json::<StatusMsg>(b, "status").ok(),
            &mut subscribers,
        )?;
        let rejected = subscribe(
            &session,
            &keys.rejected,
            |b| protocol::decode_json::<RejectedMsg>(b, "rejected").ok(),
            &mut subscribers,
        )?;
        let pong = subscribe(
            &session,
            &keys.pong,
            |b| protocol::decode_cdr::<HeartbeatMsg>(b, "pong").ok(),
            &mut subscribers,
        )?;
        let stats = subscribe(
            &session,
            &keys.stats,
            |b| protocol::decode_json::<StatsMsg>(b, "stats").ok(),
            &mut subscribers,
        )?;
        let input = subscribe(
            &session,
            &keys.input,
            |b| protocol::decode_json::<protocol::InputMsg>(b, "input").ok(),
            &mut subscribers,
        )?;
        let session_requests = subscribe(
            &session,
            &keys.session,
            |b| protocol::validate_session_request(b).ok(),
            &mut subscribers,
        )?;
        let emg = subscribe(
            &session,
            &keys.emg,
            |b| match protocol::validate_emg_block(b) {
                Ok(m) => Some(m),
                Err(e) => {
                    tracing::warn!("EMG block refused: {e}");
                    None
                }
            },
            &mut subscribers,
        )?;
        let arm_truth = subscribe(
            &session,
            &keys.arm_truth,
            |b| protocol::ArmJointsMsg::decode(b).ok(),
            &mut subscribers,
        )?;
        Ok((
            Self {
                session,
                keys,
                proxy,
                heartbeat,
                ping,
                _subscribers: subscribers,
            },
            DeviceStreams {
                state,
                status,
                rejected,
                pong,
                stats,
                input,
                session_requests,
                emg,
                arm_truth,
            },
        ))
    }

    /// The device's keys.
    pub fn keys(&self) -> &DeviceKeys {
        &self.keys
    }

    /// Waits until the device's liveliness token is seen.
    pub fn wait_alive(&self, timeout: Duration) -> Result<(), ClientError> {
        let deadline = std::time::Instant::now() + timeout;
        while std::time::Instant::now() < deadline {
            let replies = self
                .session
                .liveliness()
                .get(&self.keys.alive)
                .timeout(Duration::from_millis(200))
                .wait()
                .map_err(zerr)?;
            if replies.recv().is_ok_and(|r| r.result().is_ok()) {
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        Err(ClientError::Timeout(self.keys.alive.clone()))
    }

    /// Queries the device's profile.
    pub fn profile(&self, timeout: Duration) -> Result<DeviceProfile, ClientError> {
        let replies = self
            .session
            .get(&self.keys.profile)
            .timeout(timeout)
            .wait()
            .map_err(zerr)?;
        let reply = replies
            .recv()
            .map_err(|_| ClientError::Timeout(self.keys.profile.clone()))?;
        let sample = reply
            .result()
            .map_err(|e| ClientError::Zenoh(format!("{e:?}")))?;
        Ok(protocol::decode_json(
            &sample.payload().to_bytes(),
            "profile",
        )?)
    }

    /// Queries the device's EMG montage: `None` for a device without EMG.
    pub fn emg_montage(
        &self,
        timeout: Duration,
    ) -> Result<Option<crate::emg::EmgMontage>, ClientError> {
        let replies = self
            .session
            .get(&self.keys.emg_montage)
            .timeout(timeout)
            .wait()
            .map_err(zerr)?;
        let reply = replies
            .recv()
            .map_err(|_| ClientError::Timeout(self.keys.emg_montage.clone()))?;
        let sample = reply
            .result()
            .map_err(|e| ClientError::Zenoh(format!("{e:?}")))?;
        let msg: protocol::EmgMontageMsg =
            protocol::decode_json(&sample.payload().to_bytes(), "EMG montage")?;
        protocol::check_version("EMG montage", msg.version)?;
        if let Some(m) = &msg.montage {
            m.validate("emg").map_err(|e| {
                ClientError::Message(protocol::MessageError::Decode {
                    kind: "EMG montage",
                    reason: e.to_string(),
                })
            })?;
        }
        Ok(msg.montage)
    }

    /// Sends the proxy state.
    pub fn send_proxy(&self, msg: &ProxyCommandMsg) -> Result<(), ClientError> {
        self.proxy
            .put(protocol::encode_cdr(msg))
            .wait()
            .map_err(zerr)
    }

    /// Sends raw bytes on a command key (for tests of malformed messages).
    pub fn send_raw(&self, key: &str, bytes: Vec<u8>) -> Result<(), ClientError> {
        self.session.put(key, bytes).wait().map_err(zerr)
    }

    /// Sends an assistance command.
    pub fn send_assistance(&self, msg: &protocol::AssistanceMsg) -> Result<(), ClientError> {
        self.session
            .put(&self.keys.assistance, protocol::encode_cdr(msg))
            .congestion_control(CongestionControl::Drop)
            .express(true)
            .wait()
            .map_err(zerr)
    }

    /// Sends a heartbeat.
    pub fn heartbeat(&self, sequence: u64) -> Result<(), ClientError> {
        let msg = HeartbeatMsg {
            version: PROTOCOL_VERSION,
            reserved: 0,
            sequence,
            sender_time: 0.0,
        };
        self.heartbeat
            .put(protocol::encode_cdr(&msg))
            .wait()
            .map_err(zerr)
    }

    /// Sends a ping (echoed on the pong stream).
    pub fn ping(&self, sequence: u64, sender_time: f64) -> Result<(), ClientError> {
        let msg = HeartbeatMsg {
            version: PROTOCOL_VERSION,
            reserved: 0,
            sequence,
            sender_time,
        };
        self.ping
            .put(protocol::encode_cdr(&msg))
            .wait()
            .map_err(zerr)
    }

    /// Sends a control action.
    pub fn control(&self, action: ControlAction) -> Result<(), ClientError> {
        let msg = ControlMsg {
            version: PROTOCOL_VERSION,
            action,
        };
        let json = serde_json::to_string(&msg).map_err(|e| ClientError::Zenoh(e.to_string()))?;
        self.session
            .put(&self.keys.control, json)
            .wait()
            .map_err(zerr)
    }

    /// Gives the virtual patient a target.
    pub fn patient_target(
        &self,
        target: &[f64],
        movement_time: Option<f64>,
    ) -> Result<(), ClientError> {
        let msg = PatientTargetMsg {
            version: PROTOCOL_VERSION,
            target: target.to_vec(),
            movement_time,
        };
        let json = serde_json::to_string(&msg).map_err(|e| ClientError::Zenoh(e.to_string()))?;
        self.session
            .put(&self.keys.patient, json)
            .wait()
            .map_err(zerr)
    }

    /// Says what the station's session is doing, for the ward (`cmd/summary`; at most 10 Hz).
    pub fn send_session_summary(
        &self,
        summary: &protocol::SessionSummaryMsg,
    ) -> Result<(), ClientError> {
        let json = serde_json::to_string(summary).map_err(|e| ClientError::Zenoh(e.to_string()))?;
        self.session
            .put(&self.keys.session_summary, json)
            .congestion_control(CongestionControl::Drop)
            .wait()
            .map_err(zerr)
    }

    /// Asks the station's app to start, pause, resume or stop its session (`cmd/session`).
    pub fn request_session(
        &self,
        action: protocol::SessionAction,
        source: &str,
    ) -> Result<(), ClientError> {
        let msg = protocol::SessionRequestMsg {
            version: PROTOCOL_VERSION,
            action,
            source: source.to_owned(),
        };
        let json = serde_json::to_string(&msg).map_err(|e| ClientError::Zenoh(e.to_string()))?;
        self.session
            .put(&self.keys.session_request, json)
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(zerr)
    }

    /// Stops the device (`estop`, never refused), saying who and why for its log.
    pub fn emergency_stop(&self, source: &str, reason: &str) -> Result<(), ClientError> {
        let msg = EmergencyStopMsg {
            version: PROTOCOL_VERSION,
            source: source.into(),
            reason: reason.into(),
        };
        let json = serde_json::to_string(&msg).map_err(|e| ClientError::Zenoh(e.to_string()))?;
        self.session
            .put(&self.keys.estop, json)
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(zerr)
    }
}
