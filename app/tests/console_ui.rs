//! The therapist console without a window (egui_kittest, AccessKit queries): a parameter out of
//! bounds is shown with its bound and blocks Start; the emergency-stop button publishes an
//! emergency stop on the device's zenoh key.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rehab_app::console::{ConsoleAction, ConsolePanel};
use rehab_device::client::DeviceClient;
use rehab_device::zenoh_config::ZenohArgs;
use std::path::Path;
use std::time::Duration;
use zenoh::Wait;

type State = (ConsolePanel, Vec<ConsoleAction>);

fn harness(console: ConsolePanel) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(700.0, 2400.0))
        .build_ui_state(
            |ui, state: &mut State| {
                let actions = state.0.ui(ui);
                state.1.extend(actions);
            },
            (console, Vec::new()),
        )
}

fn console() -> ConsolePanel {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
    let mut c = ConsolePanel::new(&dir, "planar", "healthy");
    assert!(c.select("clock_planar"));
    c.device.embedded = true;
    c
}

#[test]
fn a_value_out_of_bounds_blocks_start_and_shows_its_bound() {
    let mut c = console();
    c.set_parameter("reach", serde_json::json!(-0.1));
    let mut h = harness(c);
    h.run();
    assert!(
        h.query_by_label_contains("Cannot start: reach = -0.1")
            .is_some(),
        "the error with the field is shown"
    );
    assert!(
        h.query_by_label_contains("expected").is_some(),
        "and its bound"
    );
    h.get_by_label("Start").click();
    h.run();
    assert!(
        !h.state()
            .1
            .iter()
            .any(|a| matches!(a, ConsoleAction::Start(_))),
        "Start must not fire with an invalid value: {:?}",
        h.state().1
    );
    // Back in range: Start fires with the edited exercise.
    h.state_mut()
        .0
        .set_parameter("reach", serde_json::json!(0.12));
    h.run();
    h.get_by_label("Start").click();
    h.run();
    let started = h.state().1.iter().find_map(|a| match a {
        ConsoleAction::Start(e) => Some(e.clone()),
        _ => None,
    });
    match started.as_deref() {
        Some(rehab_games::exercise::Exercise::Clock(c)) => assert_eq!(c.reach, 0.12),
        other => panic!("expected a clock start, got {other:?}"),
    }
}

#[test]
fn the_emergency_stop_button_publishes_an_emergency_stop() {
    // A stand-in for the device's side: a zenoh peer listening on loopback, subscribed to the
    // device's e-stop key.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let device_side = zenoh::open(
        ZenohArgs {
            listen: vec![endpoint.clone()],
            mode: "peer".into(),
            ..ZenohArgs::default()
        }
        .config()
        .unwrap(),
    )
    .wait()
    .unwrap();
    let estops = device_side
        .declare_subscriber("rehab/device/console-test/estop")
        .wait()
        .unwrap();
    let (client, _streams) = DeviceClient::connect(
        ZenohArgs::client_of(&endpoint).config().unwrap(),
        "console-test",
    )
    .unwrap();
    std::thread::sleep(Duration::from_millis(300)); // let the peers meet

    let mut h = harness(console());
    h.run();
    h.get_by_label("Emergency stop").click();
    h.run();
    let actions = std::mem::take(&mut h.state_mut().1);
    assert!(
        actions.contains(&ConsoleAction::EmergencyStop),
        "{actions:?}"
    );
    for a in &actions {
        if *a == ConsoleAction::EmergencyStop {
            let line = rehab_app::window::send_emergency_stop(&client);
            assert_eq!(line, "EMERGENCY STOP sent");
        }
    }
    let got = estops
        .recv_timeout(Duration::from_secs(5))
        .unwrap()
        .expect("no e-stop arrived on rehab/device/console-test/estop");
    assert!(!got.payload().to_bytes().is_empty());
}

#[test]
fn the_therapist_finds_a_patient_opens_the_page_and_uses_it_for_sessions() {
    use rehab_app::records::assessment::{ClinicalScales, FuglMeyer};
    use rehab_app::records::{Patient, Records};
    let path =
        std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console_patients.sqlite");
    for ext in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{ext}", path.display()));
    }
    let mut records = Records::open(&path).unwrap();
    for id in ["P-001", "P-002", "Q-100"] {
        records
            .add_patient(&Patient {
                pseudonym: id.into(),
                affected_side: "left".into(),
                upper_arm_m: 0.3,
                forearm_m: 0.26,
                hand_m: 0.19,
                stroke_date: None,
                admission_date: None,
                study_group: None,
            })
            .unwrap();
    }
    let scales = ClinicalScales {
        fugl_meyer: Some(FuglMeyer {
            total: 38,
            shoulder_elbow_coordination: 28,
            wrist_hand: 10,
        }),
        ..ClinicalScales::default()
    };
    records
        .add_assessment("P-002", "2026-11-02", &scales, "")
        .unwrap();
    let mut c = console();
    c.patients = rehab_app::patients_panel::PatientsPanel::with_records(records);
    c.patients.search = "P-".into();
    let mut h = harness(c);
    h.run();
    h.get_by_label("Patients").click();
    h.run();
    assert!(h.query_by_label("Q-100").is_none(), "the search filters");
    h.get_by_label("P-002").click();
    h.run();
    assert!(
        h.query_by_label_contains("Fugl-Meyer 38 (28 + 10)")
            .is_some()
    );
    h.get_by_label("Use for sessions").click();
    h.run();
    assert!(
        h.state()
            .1
            .iter()
            .any(|a| matches!(a, ConsoleAction::SelectPatient(p) if p == "P-002")),
        "{:?}",
        h.state().1
    );
    // A registration with a value out of range is refused with the field named.
    let panel = &mut h.state_mut().0.patients;
    panel.form.pseudonym = "P-003".into();
    panel.form.upper_arm_m = 0.9;
    panel.register();
    let (ok, line) = panel.outcome.clone().unwrap();
    assert!(!ok && line.contains("upper_arm_m"), "{line}");
    panel.form.upper_arm_m = 0.3;
    panel.register();
    assert!(panel.outcome.clone().unwrap().0);
    // An assessment whose Fugl-Meyer parts do not add up is refused; a right one is stored.
    panel.assessment.date = "2026-12-01".into();
    panel.assessment.fugl_meyer = (true, 30, 10, 41);
    panel.save_assessment("P-003");
    let (ok, line) = panel.assessment_outcome.clone().unwrap();
    assert!(!ok && line.contains("fugl_meyer.total"), "{line}");
    panel.assessment.date = "2026-12-01".into();
    panel.assessment.fugl_meyer = (true, 30, 10, 40);
    panel.save_assessment("P-003");
    assert!(panel.assessment_outcome.clone().unwrap().0);
    h.run();
    assert!(
        h.query_by_label_contains("2026-12-01: Fugl-Meyer 40 (30 + 10)")
            .is_some()
    );
}
