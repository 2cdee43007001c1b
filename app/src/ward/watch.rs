//! The console's session with the ward's router: the stations' liveliness tokens and summaries
//! in, e-stops and control commands out. Opened on a thread of its own, retried every second
//! until the router answers; its link to the router is checked twice a second.

use super::WardEvent;
use rehab_device::protocol::{
    ControlAction, ControlMsg, DeviceKeys, EmergencyStopMsg, GLOBAL_ESTOP_KEY, PROTOCOL_VERSION,
    SessionAction, SessionRequestMsg, StationSummaryMsg, device_id_of,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock, mpsc};
use std::time::Duration;
use zenoh::Wait as _;
use zenoh::qos::CongestionControl;

/// The largest station summary read, bytes (one is a few hundred: two 64-character texts).
const MAX_SUMMARY_BYTES: usize = 4096;
/// Every station's liveliness token.
const ALIVE: &str = "rehab/device/*/alive";

/// The console's view of the ward. Dropping it closes the session.
pub struct WardWatch {
    events: mpsc::Receiver<WardEvent>,
    /// Stations to follow (`true`) or let go (`false`), for the watch thread.
    follow: mpsc::Sender<(String, bool)>,
    session: Arc<OnceLock<zenoh::Session>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl WardWatch {
    /// Starts watching with `config` (a console's or display's, from `rehab ward config`).
    pub fn start(config: zenoh::Config, who: &str) -> std::io::Result<Self> {
        let (tx, events) = mpsc::channel();
        let (follow, follows) = mpsc::channel();
        let session = Arc::new(OnceLock::new());
        let stop = Arc::new(AtomicBool::new(false));
        let (s, st) = (session.clone(), stop.clone());
        let who = who.to_owned();
        let thread = std::thread::Builder::new()
            .name("ward-watch".into())
            .spawn(move || watch(config, &tx, &follows, &s, &st, &who))?;
        Ok(Self {
            events,
            follow,
            session,
            stop,
            thread: Some(thread),
        })
    }

    /// What came since the last call.
    pub fn events(&self) -> Vec<WardEvent> {
        self.events.try_iter().collect()
    }

    /// Follows station `id` (its card's plots and event log open: its state, downsampled at the
    /// station, its status changes and refusals come as [`WardEvent::Sample`] and
    /// [`WardEvent::Log`]), or lets it go (`false`: the station then stops sending its state).
    pub fn follow(&self, id: &str, on: bool) {
        let _ = self.follow.send((id.to_owned(), on));
    }

    fn put(&self, key: &str, json: String) -> Result<(), String> {
        let session = self
            .session
            .get()
            .ok_or_else(|| "not linked to the ward's router yet".to_owned())?;
        // Sent at once (express), never dropped (block): an e-stop or a request of the
        // therapist's is one small message.
        session
            .put(key, json)
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| e.to_string())
    }

    /// Stops station `id`'s robot (its `estop` key); `who` and `why` go to its log.
    pub fn estop(&self, id: &str, who: &str, why: &str) -> Result<(), String> {
        let keys = DeviceKeys::new(id)?;
        self.put(&keys.estop, estop_json(who, why))
    }

    /// Stops every robot of the ward (`rehab/estop`).
    pub fn estop_all(&self, who: &str, why: &str) -> Result<(), String> {
        self.put(GLOBAL_ESTOP_KEY, estop_json(who, why))
    }

    /// Asks station `id`'s app to start, pause, resume or end its session; `who` goes to its log.
    pub fn session(&self, id: &str, action: SessionAction, who: &str) -> Result<(), String> {
        let keys = DeviceKeys::new(id)?;
        let msg = SessionRequestMsg {
            version: PROTOCOL_VERSION,
            action,
            source: who.to_owned(),
        };
        self.put(
            &keys.session_request,
            serde_json::to_string(&msg).map_err(|e| e.to_string())?,
        )
    }

    /// Sends station `id`'s device a control command (arm, disarm, reset).
    pub fn control(&self, id: &str, action: ControlAction) -> Result<(), String> {
        let keys = DeviceKeys::new(id)?;
        let msg = ControlMsg {
            version: PROTOCOL_VERSION,
            action,
        };
        self.put(
            &keys.control,
            serde_json::to_string(&msg).map_err(|e| e.to_string())?,
        )
    }
}

impl Drop for WardWatch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

fn estop_json(who: &str, why: &str) -> String {
    serde_json::to_string(&EmergencyStopMsg {
        version: PROTOCOL_VERSION,
        source: who.to_owned(),
        reason: why.to_owned(),
    })
    .unwrap_or_default()
}

fn watch(
    config: zenoh::Config,
    tx: &mpsc::Sender<WardEvent>,
    follows: &mpsc::Receiver<(String, bool)>,
    slot: &OnceLock<zenoh::Session>,
    stop: &AtomicBool,
    who: &str,
) {
    let stopped = || stop.load(Ordering::Relaxed);
    let Some(session) = rehab_device::ward::open_when_reachable(&config, &stopped, who) else {
        return;
    };
    // Each station's summary is subscribed by its own key once its token is seen: the ward's
    // access rules let a station hear of subscriptions to its own keys only, not of a wildcard
    // over every station's.
    let (seen_tx, seen) = mpsc::channel::<String>();
    let alive_tx = tx.clone();
    let tokens = session
        .liveliness()
        .declare_subscriber(ALIVE)
        .history(true)
        .callback(move |sample| {
            if let Some(id) = device_id_of(sample.key_expr().as_str()).map(str::to_owned) {
                let event = match sample.kind() {
                    zenoh::sample::SampleKind::Put => {
                        let _ = seen_tx.send(id.clone());
                        WardEvent::Alive(id)
                    }
                    zenoh::sample::SampleKind::Delete => WardEvent::Gone(id),
                };
                let _ = alive_tx.send(event);
            }
        })
        .wait();
    let tokens = match tokens {
        Ok(t) => t,
        Err(e) => {
            tracing::error!("ward: subscribing to the stations' tokens failed: {e}");
            return;
        }
    };
    let session = slot.get_or_init(|| session);
    tracing::info!(who, "ward: linked to the router");
    let mut summaries = std::collections::BTreeMap::new();
    let mut followed = std::collections::BTreeMap::new();
    let mut linked = None;
    let mut next_link_check = 0_u32;
    while !stop.load(Ordering::Relaxed) {
        for id in seen.try_iter() {
            if summaries.contains_key(&id) {
                continue;
            }
            match subscribe_summary(session, &id, tx.clone()) {
                Ok(sub) => {
                    summaries.insert(id, sub);
                }
                Err(e) => tracing::error!(station = %id, "ward: subscribing to its summary: {e}"),
            }
        }
        for (id, on) in follows.try_iter() {
            if !on {
                followed.remove(&id);
            } else if let std::collections::btree_map::Entry::Vacant(slot) = followed.entry(id) {
                match subscribe_followed(session, slot.key(), tx) {
                    Ok(subs) => {
                        slot.insert(subs);
                    }
                    Err(e) => tracing::error!(station = %slot.key(), "ward: following it: {e}"),
                }
            }
        }
        if next_link_check == 0 {
            let up = session.info().routers_zid().wait().next().is_some();
            if linked != Some(up) {
                linked = Some(up);
                let _ = tx.send(WardEvent::Linked(up));
            }
            next_link_check = 5;
        }
        next_link_check -= 1;
        std::thread::park_timeout(Duration::from_millis(100));
    }
    drop((tokens, summaries, followed));
}

/// The largest status or refusal read, bytes.
const MAX_LOG_BYTES: usize = 4096;

/// Station `id`'s downsampled state, status changes and refusals into `tx`.
fn subscribe_followed(
    session: &zenoh::Session,
    id: &str,
    tx: &mpsc::Sender<WardEvent>,
) -> Result<Vec<zenoh::pubsub::Subscriber<()>>, String> {
    use rehab_device::protocol::{RejectedMsg, StatusMsg};
    let keys = DeviceKeys::new(id)?;
    let (sid, stx) = (id.to_owned(), tx.clone());
    let state = session
        .declare_subscriber(&keys.ward_state)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            if let Ok(m) = rehab_device::protocol::DeviceStateMsg::decode(&bytes) {
                let _ = stx.send(WardEvent::Sample(sid.clone(), m));
            }
        })
        .wait()
        .map_err(|e| e.to_string())?;
    let (sid, stx) = (id.to_owned(), tx.clone());
    let last = std::sync::Mutex::new(None);
    let status = session
        .declare_subscriber(&keys.status)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            if bytes.len() > MAX_LOG_BYTES {
                return;
            }
            let Ok(m) = serde_json::from_slice::<StatusMsg>(&bytes) else {
                return;
            };
            // The 1 Hz repeats are not events: only a change of state or cause.
            let now = (m.state, m.cause.clone());
            if let Ok(mut seen) = last.lock()
                && seen.as_ref() != Some(&now)
            {
                *seen = Some(now);
                let line = format!("{:.1} s: {} ({})", m.time, m.state, m.cause);
                let _ = stx.send(WardEvent::Log(sid.clone(), line));
            }
        })
        .wait()
        .map_err(|e| e.to_string())?;
    let (sid, stx) = (id.to_owned(), tx.clone());
    let rejected = session
        .declare_subscriber(&keys.rejected)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            if bytes.len() <= MAX_LOG_BYTES
                && let Ok(m) = serde_json::from_slice::<RejectedMsg>(&bytes)
            {
                let line = format!("refused {}: {}", m.key, m.reason);
                let _ = stx.send(WardEvent::Log(sid.clone(), line));
            }
        })
        .wait()
        .map_err(|e| e.to_string())?;
    // Its axes' names and kinds, for the plots (the profile queryable, answered through the
    // router; a station that does not answer keeps "axis N").
    let (sid, stx) = (id.to_owned(), tx.clone());
    let asked = session
        .get(&keys.profile)
        .timeout(Duration::from_secs(3))
        .callback(move |reply| {
            let Ok(sample) = reply.result() else {
                return;
            };
            let bytes = sample.payload().to_bytes();
            if let Ok(p) = serde_json::from_slice::<rehab_device::profile::DeviceProfile>(&bytes) {
                let axes = p
                    .axes
                    .iter()
                    .map(|a| {
                        (
                            a.name.clone(),
                            a.kind == rehab_device::profile::AxisKind::Rotary,
                        )
                    })
                    .collect();
                let _ = stx.send(WardEvent::Axes(sid.clone(), axes));
            }
        })
        .wait();
    if let Err(e) = asked {
        tracing::debug!(station = id, "ward: asking its profile: {e}");
    }
    Ok(vec![state, status, rejected])
}

/// Station `id`'s summaries into `tx`.
fn subscribe_summary(
    session: &zenoh::Session,
    id: &str,
    tx: mpsc::Sender<WardEvent>,
) -> Result<zenoh::pubsub::Subscriber<()>, String> {
    let keys = DeviceKeys::new(id)?;
    let id = id.to_owned();
    session
        .declare_subscriber(keys.summary)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            if bytes.len() <= MAX_SUMMARY_BYTES
                && let Ok(m) = serde_json::from_slice::<StationSummaryMsg>(&bytes)
            {
                let _ = tx.send(WardEvent::Summary(id.clone(), m));
            }
        })
        .wait()
        .map_err(|e| e.to_string())
}
