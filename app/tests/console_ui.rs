//! The therapist console without a window (egui_kittest, AccessKit queries): a parameter out of
//! bounds is shown with its bound and blocks Start; the emergency-stop button publishes an
//! emergency stop on the device's zenoh key.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable};
use rehab_app::ui::console::{ConsoleAction, ConsolePanel};
use rehab_device::client::DeviceClient;
use rehab_device::zenoh_config::ZenohArgs;
use rehab_games::activity::Activity;
use std::path::Path;
use std::time::Duration;
use zenoh::Wait;

#[path = "support/console_harness.rs"]
mod console_harness;
use console_harness::{State, harness};

fn console() -> ConsolePanel {
    console_harness::clock_console()
}

#[test]
fn a_value_out_of_bounds_blocks_start_and_shows_its_bound() {
    let mut c = console();
    c.set_parameter("reach", serde_json::json!(-0.1));
    let mut h = harness(c);
    h.run();
    assert!(
        h.query_by_label_contains("Cannot start: Reach must be between 2 cm and 40 cm")
            .is_some(),
        "the error with the field and its bound is shown"
    );
    assert!(
        h.query_by_label_contains("(-10 cm was set)").is_some(),
        "and the value"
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
        Some(rehab_games::exercise::Exercise::Activity(Activity::Clock(c))) => {
            assert_eq!(c.reach, 0.12)
        }
        other => panic!("expected a clock start, got {other:?}"),
    }
}

#[test]
fn the_emergency_stop_button_publishes_an_emergency_stop() {
    // A stand-in for the device's side: a zenoh peer listening on loopback, subscribed to the
    // device's e-stop key.
    let port = rehab_device::zenoh_config::free_loopback_port().unwrap();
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
            let line = rehab_app::ui::window::send_emergency_stop(&client);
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
    use rehab_app::clinic::records::assessment::{ClinicalScales, FuglMeyer};
    use rehab_app::clinic::records::{Patient, Records};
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
                neglect_side: (id == "P-002").then(|| "right".into()),
                language: None,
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
    c.patients = rehab_app::ui::patients_panel::PatientsPanel::with_records(records);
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
    assert!(h.query_by_label_contains("neglected side: right").is_some());
    assert_eq!(h.state().0.sound.neglect, None);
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
    // Their record comes with them: the neglected side into the sound settings, the limb
    // lengths for the arm.
    use rehab_games::body::Side;
    assert_eq!(h.state().0.sound.neglect, Some(Side::Right));
    let limbs = h.state().0.patient_limbs.expect("the patient's limbs");
    assert_eq!(
        (limbs.upper_arm, limbs.forearm, limbs.hand),
        (0.3, 0.26, 0.19)
    );
    // Changing it on their page stores it in the records and in the sessions' settings.
    h.get_by_label("none").click();
    h.run();
    h.run();
    assert_eq!(h.state().0.sound.neglect, None);
    assert!(h.query_by_label_contains("no neglect recorded").is_some());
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

/// Issue 8's workflow on the patient page: measure range and strength, teach a path, prescribe a
/// plan of a game and the taught path, start it, write the report. The haptic thread's events are
/// fed to the panel as the window does (the sessions themselves run in the headless tests).
#[test]
fn the_therapist_measures_teaches_prescribes_starts_and_reports() {
    use rehab_app::clinic::records::{Patient, Records};
    use rehab_games::event::{EventKind, GameEvent};
    use rehab_games::exercise::Exercise;
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console_program");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut records = Records::open(&dir.join("records.sqlite")).unwrap();
    records
        .add_patient(&Patient {
            pseudonym: "W-1".into(),
            affected_side: "right".into(),
            neglect_side: None,
            language: None,
            upper_arm_m: 0.3,
            forearm_m: 0.26,
            hand_m: 0.19,
            stroke_date: None,
            admission_date: None,
            study_group: None,
        })
        .unwrap();
    let mut c = console();
    let presets = c.patients.program.presets.clone();
    c.patients = rehab_app::ui::patients_panel::PatientsPanel::with_records(records);
    c.patients.program.presets = presets;
    c.patients.program.reports_dir = dir.join("reports");
    let mut h = harness(c);
    h.run();
    h.get_by_label("Patients").click();
    h.run();
    h.get_by_label("W-1").click();
    h.run();
    let feed = |h: &mut Harness<'static, State>, kinds: Vec<EventKind>| {
        for kind in kinds {
            h.state_mut()
                .0
                .patients
                .on_event(&GameEvent { time: 0.0, kind });
        }
    };
    let last_start = |h: &Harness<'static, State>| {
        h.state().1.iter().rev().find_map(|a| match a {
            ConsoleAction::StartFor {
                exercise,
                patient,
                prescription_id,
            } => Some(((**exercise).clone(), patient.clone(), *prescription_id)),
            _ => None,
        })
    };

    // Diagnostics.
    h.get_by_label("Measure range and strength").click();
    h.run();
    let (exercise, patient, _) = last_start(&h).unwrap();
    assert!(matches!(exercise, Exercise::Activity(Activity::Diagnostics(_))) && patient == "W-1");
    h.state_mut()
        .0
        .patients
        .session_started("W-1", None, &exercise, None);
    let m = |what: &str, value: f64, unit: &str| EventKind::Measurement {
        what: what.into(),
        value,
        unit: unit.into(),
    };
    feed(
        &mut h,
        vec![
            m("range_x", 0.24, "m"),
            m("range_y", 0.18, "m"),
            m("range_z", 0.0, "m"),
            m("max_force_+x", 8.5, "N"),
            m("max_force_-x", 7.0, "N"),
            m("max_force_+y", 9.0, "N"),
            m("max_force_-y", 6.0, "N"),
            EventKind::Completed {
                reached: 4,
                total: 4,
            },
        ],
    );
    h.state_mut().0.patients.session_ended(52.0, false, None);
    h.run();
    assert!(
        h.query_by_label_contains("x: range 0.240").is_some(),
        "the diagnostics are on the page"
    );
    // In the console's language, with its decimal mark.
    h.state_mut().0.language = rehab_games::language::Language::Italian;
    h.run();
    h.run();
    assert!(
        h.query_by_label_contains("x: escursione 0,240").is_some(),
        "the diagnostics' line is not in Italian"
    );
    h.state_mut().0.language = rehab_games::language::Language::English;
    h.run();
    h.run();

    // Teach a path of three via points and save it.
    h.get_by_label("Teach a new path").click();
    h.run();
    let (exercise, _, _) = last_start(&h).unwrap();
    assert!(matches!(exercise, Exercise::Teach(_)));
    h.state_mut()
        .0
        .patients
        .session_started("W-1", None, &exercise, None);
    h.get_by_label("Mark via point").click();
    h.run();
    assert!(h.state().1.contains(&ConsoleAction::MarkViaPoint));
    let points = [[0.0, 0.0, 0.0], [0.05, 0.06, 0.0], [0.0, 0.11, 0.0]];
    let mut kinds: Vec<EventKind> = points
        .iter()
        .enumerate()
        .map(|(index, p)| EventKind::ViaPointMarked {
            index,
            position: *p,
        })
        .collect();
    kinds.push(EventKind::Completed {
        reached: 3,
        total: 3,
    });
    feed(&mut h, kinds);
    h.state_mut().0.patients.session_ended(30.0, false, None);
    h.run();
    assert!(
        h.query_by_label_contains("Path taught: 3 via points")
            .is_some()
    );
    h.state_mut()
        .0
        .patients
        .program
        .teaching
        .as_mut()
        .unwrap()
        .name = "reach out".into();
    h.get_by_label("Save path").click();
    h.run();
    assert!(
        h.query_by_label_contains("reach out (3 via points)")
            .is_some()
    );
    h.get_by_label("Replay reach out passively").click();
    h.run();
    let (exercise, _, _) = last_start(&h).unwrap();
    match exercise {
        Exercise::Activity(Activity::Path(c)) => assert_eq!(c.via_points, points),
        other => panic!("{other:?}"),
    }

    // Prescribe the clock game and the taught path, start the prescription.
    h.get_by_label("New prescription").click();
    h.run();
    h.get_by_label("clock_planar").click();
    h.run();
    h.get_by_label("path: reach out").click();
    h.run();
    h.state_mut().0.patients.program.form.name = "arm week 1".into();
    h.get_by_label("Prescribe").click();
    h.run();
    let (ok, line) = h.state().0.patients.program.outcome.clone().unwrap();
    assert!(ok, "{line}");
    h.get_by_label("Start arm week 1").click();
    h.run();
    let (exercise, _, prescription) = last_start(&h).unwrap();
    let Exercise::Plan(plan) = &exercise else {
        panic!("{exercise:?}")
    };
    assert_eq!(
        plan.exercises
            .iter()
            .map(Activity::name)
            .collect::<Vec<_>>(),
        ["clock", "path"]
    );
    assert!(prescription.is_some());
    h.state_mut()
        .0
        .patients
        .session_started("W-1", prescription, &exercise, None);
    feed(
        &mut h,
        (0..plan.cycles)
            .map(|cycle| EventKind::CycleEnded {
                cycle,
                game: "clock".into(),
                done: 8,
                total: 8,
                finished: true,
                duration: 120.0,
            })
            .chain([EventKind::Completed {
                reached: plan.cycles as usize,
                total: plan.cycles as usize,
            }])
            .collect(),
    );
    h.state_mut().0.patients.session_ended(900.0, false, None);
    h.run();
    assert!(
        h.query_by_label_contains("plan: completed, 10.0 active min, 5 of 5 cycles")
            .is_some(),
        "the session is in the history"
    );
    // A session whose recording failed (a full disk) is in the history as failed, with why.
    h.state_mut()
        .0
        .patients
        .session_started("W-1", prescription, &exercise, None);
    h.state_mut().0.patients.session_ended(
        60.0,
        false,
        Some("recordings/x.mcap: No space left on device".into()),
    );
    h.run();
    assert!(
        h.query_by_label_contains("FAILED (recordings/x.mcap: No space left on device)")
            .is_some(),
        "the failed session and its reason are in the history"
    );

    // The report.
    h.get_by_label("Write report").click();
    h.run();
    let (ok, line) = h.state().0.patients.program.outcome.clone().unwrap();
    assert!(ok, "{line}");
    let today = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
    let written = dir.join(format!("reports/W-1_{today}_{today}/report.pdf"));
    assert!(written.exists(), "{line}");
}

#[test]
fn a_device_open_to_the_network_is_shown_in_the_console() {
    let mut h = harness(console());
    h.run();
    assert!(h.query_by_label_contains("Not secured").is_none());
    h.state_mut().0.device.insecure_listen = Some("tcp/0.0.0.0:7450".into());
    h.run();
    assert!(
        h.query_by_label_contains("Not secured: the device listens on tcp/0.0.0.0:7450")
            .is_some(),
        "the console says the device is open to the network"
    );
}

#[test]
fn the_exercise_list_offers_only_what_the_connected_robot_can_play() {
    let mut c = console();
    let dir = rehab_device::profile::default_profile_dir();
    c.set_device_profile(rehab_device::profile::DeviceProfile::find("bedside", &dir).unwrap());
    let mut h = harness(c);
    h.run();
    // The planar clock the console had selected gave way to the first bedside game.
    assert!(
        h.state().0.fits(
            &rehab_games::exercise::Exercise::from_file(
                &Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises/block_push.toml")
            )
            .unwrap()
        )
    );
    let chooser = h
        .query_all_by_role(egui::accesskit::Role::ComboBox)
        .find(|n| n.accesskit_node().label().as_deref() == Some("Exercise"))
        .expect("the exercise chooser");
    assert_eq!(chooser.value().as_deref(), Some("block_push"), "selected");
    chooser.click();
    h.run();
    assert!(h.query_by_label("bricks").is_some(), "listed");
    assert!(h.query_by_label("clock_planar").is_none(), "not listed");
    assert!(h.query_by_label("wrist_gates").is_none(), "not listed");
}

#[test]
fn the_therapists_presets_come_from_the_data_directory_and_a_broken_one_is_listed_with_its_error() {
    let data = Path::new(env!("CARGO_TARGET_TMPDIR")).join("console_presets");
    let _ = std::fs::remove_dir_all(&data);
    std::fs::create_dir_all(data.join("presets")).unwrap();
    std::fs::write(
        data.join("presets/mrs_b_clock.toml"),
        "game = \"clock\"\nreach = 0.1\n",
    )
    .unwrap();
    std::fs::write(
        data.join("presets/typo.toml"),
        "game = \"clock\"\nreech = 0.1\n",
    )
    .unwrap();
    let mut c = console();
    c.use_data_dir(&data);
    // The own preset is offered and selectable; Save preset writes into the data directory.
    assert!(c.select("mrs_b_clock"));
    let mut h = harness(c);
    h.run();
    let log_names_the_file = h
        .query_all_by_label_contains("typo.toml does not load")
        .next()
        .is_some();
    assert!(log_names_the_file, "the console log names the broken file");
    let chooser = h
        .query_all_by_role(egui::accesskit::Role::ComboBox)
        .find(|n| n.accesskit_node().label().as_deref() == Some("Exercise"))
        .expect("the exercise chooser");
    chooser.click();
    h.run();
    assert!(
        h.query_by_label("typo.toml (does not load)").is_some(),
        "listed, not dropped"
    );
    assert!(
        h.query_by_label(&format!("Presets go to {}", data.join("presets").display()))
            .is_some(),
        "the save path respects the data directory"
    );
}

#[test]
fn the_plots_name_the_connected_devices_axes_in_their_units() {
    let dir = rehab_device::profile::default_profile_dir();
    for (profile, unit) in [("wrist", "Position [rad]"), ("bedside", "Position [m]")] {
        let mut c = console();
        c.set_device_profile(rehab_device::profile::DeviceProfile::find(profile, &dir).unwrap());
        let mut h = harness(c);
        h.run();
        assert!(h.query_by_label(unit).is_some(), "{profile}: {unit}");
    }
}

/// The plots people read: each trace named with its current value in its unit, smoothed for
/// display by default and raw when asked, on a time axis; "Freeze" holds what is shown.
#[test]
fn the_plots_show_each_traces_current_value_and_freeze() {
    use rehab_app::live::haptic::PlotPoint;
    let mut c = console();
    for k in 0..200 {
        c.push_plot(PlotPoint {
            time: f64::from(k) * 0.005,
            position: [0.1, -0.05, 0.0],
            velocity: [0.0; 3],
            measured_force: [0.0; 3],
            rendered_force: [2.5, 0.0, 0.0],
            reference: (k >= 100).then_some([0.12, -0.05, 0.0]),
        });
    }
    let mut h = harness(c);
    h.run();
    assert!(h.query_by_label_contains("x +0.100 m").is_some());
    // The assistance's reference on the same axes as the hand, named in the legend.
    assert!(h.query_by_label("x reference").is_some());
    assert!(h.query_by_label("y reference").is_some());
    assert!(h.query_by_label_contains("y -0.050 m").is_some());
    assert!(h.query_by_label_contains("x +2.500 N").is_some());
    assert!(h.state().0.plot_smoothed);
    h.get_by_label("Freeze").click();
    h.run();
    assert!(h.state().0.plot_frozen.is_some());
    // New samples arrive; the frozen traces stay where they were.
    h.state_mut().0.push_plot(PlotPoint {
        time: 1.0,
        position: [0.3, -0.05, 0.0],
        velocity: [0.0; 3],
        measured_force: [0.0; 3],
        rendered_force: [2.5, 0.0, 0.0],
        reference: None,
    });
    h.run();
    assert!(h.query_by_label_contains("x +0.100 m").is_some());
    h.get_by_label("Frozen: live").click();
    h.run();
    assert!(h.state().0.plot_frozen.is_none());
    assert!(
        h.query_by_label_contains("x +0.100 m").is_none(),
        "live again"
    );
}

/// Accessibility: the therapist sets the patient's screen to larger text and high contrast.
#[test]
fn the_patients_screen_takes_larger_text_and_high_contrast() {
    let mut h = harness(console());
    h.run();
    assert_eq!(h.state().0.view_style.text_scale, 1.0);
    assert!(!h.state().0.view_style.high_contrast);
    h.get_by_label("Patient's screen").click();
    h.run();
    h.get_by_label("larger").click();
    h.run();
    h.get_by_label_contains("High contrast").click();
    h.run();
    let style = h.state().0.view_style;
    assert_eq!(style.text_scale, 1.5);
    assert!(style.high_contrast);
    assert_eq!(style.size(34.0), 51.0);
    assert_eq!(style.background(), egui::Color32::BLACK);
}
