//! The ward's cards: what each station last said, whether it is reachable, and the order in which
//! a therapist should look at them. Pure: events in, cards out, time given by the caller.

use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::StationSummaryMsg;
use std::collections::{BTreeMap, VecDeque};

/// A station that has said nothing for this long is shown as not answering, s (its summary comes
/// at 10 Hz; the bound for a killed station is 2 s).
pub const STALE_AFTER_S: f64 = 1.5;

/// What came from the ward.
#[derive(Debug, Clone, PartialEq)]
pub enum WardEvent {
    /// Station `id`'s liveliness token appeared (its device runs and reaches the router).
    Alive(String),
    /// It went (the device stopped, or the link to it or to the router broke).
    Gone(String),
    /// Its summary.
    Summary(String, StationSummaryMsg),
    /// This console's own link to the router came up (`true`) or broke (`false`).
    Linked(bool),
    /// A followed station's state, downsampled at the station (its card's plots).
    Sample(String, rehab_device::protocol::DeviceStateMsg),
    /// A followed station's event: a change of safety state, a refused command.
    Log(String, String),
    /// A followed station's axes, from its profile: (name, whether rotary).
    Axes(String, Vec<(String, bool)>),
}

/// How much a card needs the therapist, most urgent first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Attention {
    /// A sensor or link fault: the robot is off.
    Fault,
    /// Stopped (an e-stop, a limit): waiting for a reset.
    Stopped,
    /// The station cannot be reached, or stopped answering.
    Unreachable,
    /// The assistant says the patient has not moved for a while.
    IdleAlert,
    /// A session is being played.
    Playing,
    /// Up, nothing going on.
    Quiet,
}

impl Attention {
    /// Words for the card.
    pub fn describe(self) -> &'static str {
        match self {
            Attention::Fault => "FAULT",
            Attention::Stopped => "stopped",
            Attention::Unreachable => "not reachable",
            Attention::IdleAlert => "patient idle",
            Attention::Playing => "playing",
            Attention::Quiet => "ready",
        }
    }

    /// Its words in the translation files (`attention-fault`, …).
    pub fn message_id(self) -> &'static str {
        match self {
            Attention::Fault => "attention-fault",
            Attention::Stopped => "attention-stopped",
            Attention::Unreachable => "attention-unreachable",
            Attention::IdleAlert => "attention-idle",
            Attention::Playing => "attention-playing",
            Attention::Quiet => "attention-ready",
        }
    }

    /// Whether it sounds the alarm and flashes the card.
    pub fn alarms(self) -> bool {
        matches!(
            self,
            Attention::Fault | Attention::Unreachable | Attention::IdleAlert
        )
    }
}

/// One station's card.
#[derive(Debug, Clone, PartialEq)]
pub struct StationCard {
    /// The station (its device id).
    pub id: String,
    /// Its liveliness token is there.
    pub alive: bool,
    /// Its latest summary.
    pub summary: Option<StationSummaryMsg>,
    /// When its latest summary came (the caller's clock, s).
    pub heard_at: f64,
    /// While followed: its state over the last [`TRACE_S`] (device time, s; position and the
    /// person's force per axis), oldest first.
    pub trace: VecDeque<TracePoint>,
    /// While followed: its events (changes of safety state, refusals), the last [`LOG_LINES`].
    pub log: VecDeque<String>,
    /// Its axes once its profile was read: (name, whether rotary).
    pub axes: Vec<(String, bool)>,
}

/// What a card's plots keep of a followed station, s.
pub const TRACE_S: f64 = 10.0;
/// Lines a card's event log keeps.
pub const LOG_LINES: usize = 50;

/// One point of a followed station's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Device time, s.
    pub time: f64,
    /// Axes in use.
    pub dof: usize,
    /// Position per axis, m or rad.
    pub position: [f64; rehab_device::profile::MAX_DOF],
    /// The person's force on the handle per axis, N or N·m.
    pub force: [f64; rehab_device::profile::MAX_DOF],
}

impl StationCard {
    /// Whether it answers: its token is there and a summary came within [`STALE_AFTER_S`].
    pub fn reachable(&self, now: f64) -> bool {
        self.alive && self.summary.is_some() && now - self.heard_at <= STALE_AFTER_S
    }

    /// How much it needs the therapist at `now`.
    pub fn attention(&self, now: f64) -> Attention {
        let Some(s) = self.summary.as_ref().filter(|_| self.reachable(now)) else {
            return Attention::Unreachable;
        };
        match s.state {
            SafetyState::Fault => Attention::Fault,
            SafetyState::Stopped | SafetyState::Stopping => Attention::Stopped,
            _ if s.session.as_ref().is_some_and(|p| p.idle_alert) => Attention::IdleAlert,
            _ if s
                .session
                .as_ref()
                .is_some_and(|p| matches!(p.activity.as_str(), "playing" | "resting")) =>
            {
                Attention::Playing
            }
            _ => Attention::Quiet,
        }
    }
}

/// Every station of the ward seen so far.
#[derive(Debug, Clone, Default)]
pub struct WardBoard {
    cards: BTreeMap<String, StationCard>,
    linked: bool,
}

impl WardBoard {
    /// Applies one event at `now` (the caller's clock, s).
    pub fn apply(&mut self, event: WardEvent, now: f64) {
        match event {
            WardEvent::Alive(id) => self.entry(&id).alive = true,
            WardEvent::Gone(id) => {
                if let Some(c) = self.cards.get_mut(&id) {
                    c.alive = false;
                }
            }
            WardEvent::Summary(id, summary) => {
                let c = self.entry(&id);
                c.summary = Some(summary);
                c.heard_at = now;
            }
            WardEvent::Sample(id, s) => {
                let c = self.entry(&id);
                // A restarted device's clock starts again: its old trace goes.
                if c.trace.back().is_some_and(|p| s.time < p.time) {
                    c.trace.clear();
                }
                c.trace.push_back(TracePoint {
                    time: s.time,
                    dof: (s.dof as usize).min(rehab_device::profile::MAX_DOF),
                    position: s.position,
                    force: s.measured_force,
                });
                while c.trace.front().is_some_and(|p| s.time - p.time > TRACE_S) {
                    c.trace.pop_front();
                }
            }
            WardEvent::Axes(id, axes) => self.entry(&id).axes = axes,
            WardEvent::Log(id, line) => {
                let c = self.entry(&id);
                c.log.push_back(line);
                while c.log.len() > LOG_LINES {
                    c.log.pop_front();
                }
            }
            WardEvent::Linked(up) => {
                self.linked = up;
                if !up {
                    for c in self.cards.values_mut() {
                        c.alive = false;
                    }
                }
            }
        }
    }

    fn entry(&mut self, id: &str) -> &mut StationCard {
        self.cards
            .entry(id.to_owned())
            .or_insert_with(|| StationCard {
                id: id.to_owned(),
                alive: false,
                summary: None,
                heard_at: f64::NEG_INFINITY,
                trace: VecDeque::new(),
                log: VecDeque::new(),
                axes: Vec::new(),
            })
    }

    /// Station `id`'s card, if seen.
    pub fn card(&self, id: &str) -> Option<&StationCard> {
        self.cards.get(id)
    }

    /// Whether this console reaches the router.
    pub fn linked(&self) -> bool {
        self.linked
    }

    /// The cards, most urgent first (then by station id).
    pub fn cards(&self, now: f64) -> Vec<&StationCard> {
        let mut cards: Vec<&StationCard> = self.cards.values().collect();
        cards.sort_by(|a, b| {
            (a.attention(now), &a.id)
                .partial_cmp(&(b.attention(now), &b.id))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        cards
    }

    /// The stations whose cards alarm at `now`.
    pub fn alarming(&self, now: f64) -> Vec<&str> {
        self.cards(now)
            .into_iter()
            .filter(|c| c.attention(now).alarms())
            .map(|c| c.id.as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_device::protocol::{PROTOCOL_VERSION, SessionSummaryMsg};

    fn summary(state: SafetyState, activity: &str, idle_alert: bool) -> StationSummaryMsg {
        StationSummaryMsg {
            version: PROTOCOL_VERSION,
            time: 1.0,
            state,
            cause: String::new(),
            session: Some(SessionSummaryMsg {
                version: PROTOCOL_VERSION,
                patient: "p-1".into(),
                exercise: "clock".into(),
                activity: activity.into(),
                done: 1,
                total: 8,
                elapsed: 10.0,
                idle_alert,
            }),
        }
    }

    #[test]
    fn cards_are_ordered_by_what_needs_the_therapist() {
        let mut board = WardBoard::default();
        for (id, s) in [
            ("bed1", summary(SafetyState::Armed, "playing", false)),
            ("bed2", summary(SafetyState::Fault, "playing", false)),
            ("bed3", summary(SafetyState::Armed, "playing", true)),
            ("bed4", summary(SafetyState::Idle, "idle", false)),
            ("bed5", summary(SafetyState::Stopped, "paused", false)),
        ] {
            board.apply(WardEvent::Alive(id.into()), 0.0);
            board.apply(WardEvent::Summary(id.into(), s), 0.0);
        }
        board.apply(WardEvent::Alive("bed6".into()), 0.0);
        let order: Vec<(&str, Attention)> = board
            .cards(0.5)
            .iter()
            .map(|c| (c.id.as_str(), c.attention(0.5)))
            .collect();
        assert_eq!(
            order,
            vec![
                ("bed2", Attention::Fault),
                ("bed5", Attention::Stopped),
                ("bed6", Attention::Unreachable),
                ("bed3", Attention::IdleAlert),
                ("bed1", Attention::Playing),
                ("bed4", Attention::Quiet),
            ]
        );
        assert_eq!(board.alarming(0.5), vec!["bed2", "bed6", "bed3"]);
    }

    #[test]
    fn a_station_that_goes_or_falls_silent_is_unreachable_and_comes_back() {
        let mut board = WardBoard::default();
        board.apply(WardEvent::Linked(true), 0.0);
        board.apply(WardEvent::Alive("bed1".into()), 0.0);
        let s = summary(SafetyState::Armed, "playing", false);
        board.apply(WardEvent::Summary("bed1".into(), s.clone()), 0.0);
        assert_eq!(board.cards(1.0)[0].attention(1.0), Attention::Playing);
        // Silent for longer than the bound: not reachable, though its token is still there.
        assert_eq!(board.cards(2.0)[0].attention(2.0), Attention::Unreachable);
        board.apply(WardEvent::Summary("bed1".into(), s.clone()), 2.0);
        assert_eq!(board.cards(2.1)[0].attention(2.1), Attention::Playing);
        // Its token goes (killed): at once.
        board.apply(WardEvent::Gone("bed1".into()), 2.2);
        assert_eq!(board.cards(2.2)[0].attention(2.2), Attention::Unreachable);
        board.apply(WardEvent::Alive("bed1".into()), 3.0);
        board.apply(WardEvent::Summary("bed1".into(), s), 3.0);
        assert!(board.cards(3.0)[0].reachable(3.0));
        // This console loses the router: every card at once.
        board.apply(WardEvent::Linked(false), 3.1);
        assert!(!board.linked());
        assert_eq!(board.cards(3.1)[0].attention(3.1), Attention::Unreachable);
    }
}
