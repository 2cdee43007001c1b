//! The console and the patient's screen in two languages (egui_kittest, AccessKit queries): the
//! therapist switches the console to Italian and its words, plot values and refusals follow; the
//! patient's screen takes its own language from the console or from the patient's record.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::kittest::Queryable;
use rehab_app::ui::console::ConsolePanel;
use rehab_games::language::Language;

#[path = "support/console_harness.rs"]
mod console_harness;
use console_harness::harness;

fn console() -> ConsolePanel {
    console_harness::clock_console()
}

#[test]
fn the_therapist_switches_the_console_to_italian() {
    use rehab_app::live::haptic::PlotPoint;
    let mut c = console();
    for k in 0..100 {
        c.push_plot(PlotPoint {
            time: f64::from(k) * 0.005,
            position: [0.1, -0.05, 0.0],
            velocity: [0.0; 3],
            measured_force: [0.0; 3],
            rendered_force: [2.5, 0.0, 0.0],
            reference: Some([0.12, -0.05, 0.0]),
        });
    }
    c.set_parameter("reach", serde_json::json!(-0.1));
    let mut h = harness(c);
    h.run();
    assert!(h.query_by_label("Start").is_some());
    assert!(h.query_by_label("Therapist console").is_some());
    // The chooser lists each language in its own name.
    h.get_by_label("Console language").click();
    h.run();
    h.get_by_label("Italiano").click();
    h.run();
    h.run();
    assert_eq!(h.state().0.language, Language::Italian);
    for italian in [
        "Console del terapista",
        "Avvia",
        "Arresto di emergenza",
        "Ripristina",
        "Posizione [m]",
        "Forza misurata [N]",
        "Blocca",
        "Compito",
        "Aiuto dal robot",
        "Giri",
    ] {
        assert!(
            h.query_all_by_label(italian).next().is_some(),
            "no {italian:?} in the Italian console"
        );
    }
    assert!(h.query_by_label("Start").is_none(), "English left behind");
    // Values in the Italian way: a decimal comma.
    assert!(h.query_by_label_contains("x +0,100 m").is_some());
    assert!(h.query_by_label_contains("x +2,500 N").is_some());
    assert!(h.query_by_label("x riferimento").is_some());
    // The parameters in clinical Italian, and the refusal with its bound in Italian words.
    assert!(
        h.query_all_by_label("Ampiezza").next().is_some(),
        "the label of reach"
    );
    assert!(
        h.query_by_label_contains("Impossibile avviare: Ampiezza deve essere tra 2 cm e 40 cm")
            .is_some(),
        "the refusal in Italian"
    );
    assert!(h.query_by_label_contains("(impostato -10 cm)").is_some());
    // The patient's screen follows the console until the therapist gives it its own.
    assert_eq!(h.state().0.view_style.language, Language::English);
    h.get_by_label("Schermo del paziente").click();
    h.run();
    h.get_by_label("Lingua (schermo e voce)").click();
    h.run();
    h.get_by_label("Italiano").click();
    h.run();
    assert_eq!(h.state().0.view_style.language, Language::Italian);
}

#[test]
fn the_patients_record_gives_their_screen_its_language() {
    use rehab_app::clinic::records::{Patient, Records};
    let path =
        std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console_language.sqlite");
    for ext in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{ext}", path.display()));
    }
    let mut records = Records::open(&path).unwrap();
    let patient = |id: &str, language: Option<&str>| Patient {
        pseudonym: id.into(),
        affected_side: "right".into(),
        neglect_side: None,
        language: language.map(str::to_owned),
        upper_arm_m: 0.3,
        forearm_m: 0.26,
        hand_m: 0.19,
        stroke_date: Some("2026-10-01".into()),
        admission_date: None,
        study_group: None,
    };
    records.add_patient(&patient("IT-01", Some("it"))).unwrap();
    // A language the app has no texts in is refused, the field named.
    let e = records
        .add_patient(&patient("XX-01", Some("de")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("language") && e.contains("en, it"), "{e}");
    assert_eq!(
        records.patient("IT-01").unwrap().language(),
        Some(Language::Italian)
    );
    let mut c = console();
    c.patients = rehab_app::ui::patients_panel::PatientsPanel::with_records(records);
    c.patients.search = "IT-".into();
    let mut h = harness(c);
    h.run();
    h.get_by_label("Patients").click();
    h.run();
    h.get_by_label("IT-01").click();
    h.run();
    h.get_by_label("Use for sessions").click();
    h.run();
    // The console stays English; the patient's screen and voice go Italian.
    assert_eq!(h.state().0.language, Language::English);
    assert_eq!(h.state().0.view_style.language, Language::Italian);
    // Set back to the console's on their page: stored in the record, and the screen follows.
    h.get_by_label("Language (screen and voice):").click();
    h.run();
    h.get_by_label("the console's").click();
    h.run();
    h.run();
    assert_eq!(h.state().0.view_style.language, Language::English);
    let stored = Records::open(&path).unwrap().patient("IT-01").unwrap();
    assert_eq!(stored.language, None);
    // The patient's page in the console's Italian: its words, the side, the date's format.
    h.get_by_label("Console language").click();
    h.run();
    h.get_by_label("Italiano").click();
    h.run();
    h.run();
    assert!(
        h.query_by_label("Le sedute sono registrate per questo paziente")
            .is_some()
    );
    assert!(
        h.query_by_label_contains("lato colpito destro; braccio 0,30 m")
            .is_some()
    );
    assert!(h.query_by_label_contains("ictus 01/10/2026").is_some());
    // Its therapy program too.
    for italian in [
        "Misura escursione e forza",
        "Insegna un nuovo percorso",
        "ancora nessuna prescrizione",
        "Scrivi la relazione",
    ] {
        assert!(
            h.query_all_by_label(italian).next().is_some(),
            "no {italian:?} on the Italian program"
        );
    }
}
