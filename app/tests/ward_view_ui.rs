//! The therapist's ward view without a window (egui_kittest): its cards in the order of what
//! needs attention, what they say, and the stop buttons.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rehab_app::ui::ward_view::{WardAction, WardView};
use rehab_app::ward::WardEvent;
use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::{PROTOCOL_VERSION, SessionSummaryMsg, StationSummaryMsg};

type State = (WardView, Vec<WardAction>);

fn station(state: SafetyState, cause: &str, activity: &str, idle: bool) -> StationSummaryMsg {
    StationSummaryMsg {
        version: PROTOCOL_VERSION,
        time: 10.0,
        state,
        cause: cause.into(),
        session: Some(SessionSummaryMsg {
            version: PROTOCOL_VERSION,
            patient: "p-17".into(),
            exercise: "clock_planar".into(),
            activity: activity.into(),
            done: 3,
            total: 8,
            elapsed: 95.0,
            idle_alert: idle,
        }),
    }
}

/// A view fed with three stations: bed1 playing, bed2 faulted, bed3's patient idle.
fn ward() -> WardView {
    let mut view = WardView::new(None, "console:test", false);
    let mut events = vec![WardEvent::Linked(true)];
    for (id, s) in [
        (
            "bed1",
            station(SafetyState::Armed, "armed", "playing", false),
        ),
        (
            "bed2",
            station(SafetyState::Fault, "encoder stuck", "paused", false),
        ),
        (
            "bed3",
            station(SafetyState::Armed, "armed", "playing", true),
        ),
    ] {
        events.push(WardEvent::Alive(id.into()));
        events.push(WardEvent::Summary(id.into(), s));
    }
    view.apply(events, 0.0);
    view
}

fn harness() -> Harness<'static, State> {
    harness_of(ward())
}

/// `view` drawn in a 1280×720 harness, its clicks collected.
fn harness_of(view: WardView) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(
            |ui, state: &mut State| {
                // The view's clock stays at the events' time: nothing goes stale.
                let actions = state.0.ui(ui, 0.5);
                state.1.extend(actions);
            },
            (view, Vec::new()),
        )
}

#[test]
fn the_ward_view_shows_every_station_most_urgent_first_with_its_stop() {
    let mut h = harness();
    h.run();
    for text in [
        "Ward — 3 stations",
        "linked to the ward's router",
        "FAULT",
        "encoder stuck",
        "patient idle",
        "the patient has not moved for a while",
        "clock_planar — playing — 1 min 35 s",
        "3 of 8",
    ] {
        assert!(
            h.query_all_by_label_contains(text).next().is_some(),
            "{text:?} is not shown"
        );
    }
    // Most urgent first: the fault, then the idle patient, then the one playing.
    let order = h.state().0.board().cards(0.5);
    let ids: Vec<&str> = order.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["bed2", "bed3", "bed1"]);
    h.get_by_label("STOP bed2").click();
    h.run();
    h.get_by_label("STOP ALL ROBOTS").click();
    h.run();
    assert_eq!(
        h.state().1,
        vec![WardAction::Stop("bed2".into()), WardAction::StopAll]
    );
    // Without a link to a ward nothing is sent, and the view says so.
    assert!(
        h.query_by_label_contains("nothing sent").is_some(),
        "the view does not say the stop went nowhere"
    );
}

#[test]
fn a_session_request_waits_for_the_therapists_confirmation() {
    let mut h = harness();
    h.run();
    h.get_by_label("End bed1").click();
    h.run();
    assert!(h.state().1.is_empty(), "sent before it was confirmed");
    assert!(
        h.query_by_label_contains("End the session at bed1?")
            .is_some()
    );
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().1.is_empty(), "sent though cancelled");
    h.get_by_label("Pause bed3").click();
    h.run();
    h.get_by_label("Yes, pause").click();
    h.run();
    assert_eq!(
        h.state().1,
        vec![WardAction::Session(
            "bed3".into(),
            rehab_device::protocol::SessionAction::Pause
        )]
    );
    // A faulted robot is offered no start.
    assert!(h.query_by_label_contains("Start bed2").is_none());
}

#[test]
fn a_cards_live_view_opens_shows_the_stations_state_and_events_and_closes() {
    use rehab_device::protocol::DeviceStateMsg;
    let mut h = harness();
    h.run();
    // The cards are bed2, bed3, bed1: the first button is bed2's.
    h.query_all_by_label("Live plots and events")
        .next()
        .unwrap()
        .click();
    h.run();
    assert_eq!(h.state().1, vec![WardAction::Follow("bed2".into(), true)]);
    assert!(h.query_by_label_contains("bed2 — live").is_some());
    assert!(
        h.query_by_label_contains("waiting for the station's state")
            .is_some()
    );
    // The station's state and an event come in.
    let samples: Vec<WardEvent> = (0..100)
        .map(|k| {
            let mut s = DeviceStateMsg {
                dof: 2,
                time: 10.0 + f64::from(k) * 0.02,
                ..DeviceStateMsg::default()
            };
            s.position[0] = 0.001 * f64::from(k);
            WardEvent::Sample("bed2".into(), s)
        })
        .chain([
            WardEvent::Log("bed2".into(), "12.0 s: fault (encoder stuck)".into()),
            WardEvent::Axes(
                "bed2".into(),
                vec![("x".into(), false), ("y".into(), false)],
            ),
        ])
        .collect();
    h.state_mut().0.apply(samples, 0.5);
    h.run();
    let card = h.state().0.board().card("bed2").unwrap().clone();
    assert_eq!(card.trace.len(), 100);
    assert!(
        h.query_by_label_contains("waiting for the station's state")
            .is_none()
    );
    assert!(
        h.query_by_label_contains("12.0 s: fault (encoder stuck)")
            .is_some()
    );
    assert!(h.query_by_label_contains("Position [m]").is_some());
    assert!(h.query_by_label_contains("Person's force [N]").is_some());
    // Its Close lets the station go.
    h.get_by_label("Close").click();
    h.run();
    assert_eq!(
        h.state().1,
        vec![
            WardAction::Follow("bed2".into(), true),
            WardAction::Follow("bed2".into(), false)
        ]
    );
    assert!(h.query_by_label_contains("bed2 — live").is_none());
}

#[test]
fn the_bedside_console_shows_the_ward_at_a_glance_and_opens_it_in_a_window() {
    use rehab_app::ui::ward_console::WardConsole;
    type ConsoleState = (WardConsole, Vec<WardAction>);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(
            |ui, state: &mut ConsoleState| {
                state.0.poll(0.5);
                egui::Panel::right("console").show(ui, |ui| {
                    state
                        .0
                        .console_line(ui, 0.5, rehab_games::language::Language::English)
                });
                let actions = state.0.window(&ui.ctx().clone(), 0.5);
                state.1.extend(actions);
            },
            (WardConsole::new(ward()), Vec::new()),
        );
    h.run();
    // The fault and the idle patient need the therapist; the one playing does not.
    assert!(
        h.query_by_label_contains("Ward: 3 stations, 2 need attention")
            .is_some()
    );
    assert!(
        h.query_by_label_contains("Ward — 3 stations").is_none(),
        "opened by itself"
    );
    h.get_by_label("Ward view (F3)").click();
    h.run();
    assert!(h.state().0.open);
    assert!(h.query_by_label_contains("Ward — 3 stations").is_some());
    assert!(h.query_by_label_contains("encoder stuck").is_some());
    h.get_by_label("STOP bed2").click();
    h.run();
    assert_eq!(h.state().1, vec![WardAction::Stop("bed2".into())]);
    h.get_by_label("Close the ward (F3)").click();
    h.run();
    assert!(!h.state().0.open);
    assert!(h.query_by_label_contains("Ward — 3 stations").is_none());
}

/// The ward view in Italian (`rehab ward view --language it`, or the bedside console's language).
#[test]
fn the_ward_view_speaks_italian() {
    let mut view = ward();
    view.language = rehab_games::language::Language::Italian;
    let mut h = harness_of(view);
    h.run();
    for text in [
        "Reparto — 3 postazioni",
        "collegato al router del reparto",
        "FERMA TUTTI I ROBOT",
        "GUASTO",
        "paziente inattivo",
        "clock_planar — playing — 1 min 35 s",
        "3 di 8",
        "STOP bed2",
        "Termina bed1",
    ] {
        assert!(
            h.query_all_by_label_contains(text).next().is_some(),
            "{text:?} is not shown"
        );
    }
    assert!(h.query_all_by_label_contains("FAULT").next().is_none());
}
