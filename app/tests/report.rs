//! Reports: the report of a recorded session has its plots (hand paths over the desired
//! paths, velocity profiles) and its indicator table in the PDF, the HTML and the CSV; its first
//! printed page matches the golden image `tests/golden/report_page_1.png` (drawn on the CPU with
//! plotters and a bundled font, so the pixels are the same on every machine; a small tolerance
//! covers rounding). A period report from the records has sessions, adherence, trends with the
//! MDC, diagnostics and scales, and its blinded form hides the study group.
//!
//! `REHAB_UPDATE_GOLDEN=1 cargo test -p rehab-app --test report` rewrites the golden page.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::clinic::records::therapy::{Prescription, SessionOutcome, SessionStatus};
use rehab_app::clinic::records::{Diagnostic, Patient, Records};
use rehab_app::clinic::report::{period_report, session_report};
use rehab_app::recording::reader::Recording;
use rehab_games::activity::Activity;
use rehab_games::exercise::Exercise;
use rehab_games::language::Language;
use rehab_games::plan::SessionPlan;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("report")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_session_report_has_its_plots_and_table_and_its_page_matches_the_golden_image() {
    let file = data("data/clock_golden.mcap");
    let recording = Recording::read(&file).unwrap();
    let report = session_report(&recording, &file, Language::English).unwrap();
    let out = scratch("session");
    let written = report.write(&out).unwrap();
    assert_eq!(written.len(), 3, "{written:?}");

    let pdf = std::fs::read(out.join("report.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-") && pdf.trim_ascii_end().ends_with(b"%%EOF"));
    let pages = report.pages().unwrap();
    let page_objects = pdf.windows(11).filter(|w| w == b"/Type /Page").count();
    // "/Type /Pages" (the tree) matches too.
    assert_eq!(page_objects, pages.len() + 1, "pages in the PDF");

    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<img ").count(), 2, "two plots");
    assert!(html.contains("Hand paths over the desired paths"));
    assert!(html.contains("Hand speed over the reach"));
    assert!(html.contains("<th>toward</th>") && html.contains("<td>N</td>"));
    let csv = std::fs::read_to_string(out.join("indicators.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("toward,reached,time s"));
    assert!(lines.next().unwrap().starts_with("N,1 of 1,"));

    let page = &pages[0];
    let golden_path = data("golden/report_page_1.png");
    if std::env::var_os("REHAB_UPDATE_GOLDEN").is_some() {
        page.save(&golden_path).unwrap();
        return;
    }
    let golden = image::open(&golden_path)
        .unwrap_or_else(|e| panic!("{}: {e}", golden_path.display()))
        .to_rgb8();
    assert_eq!(page.dimensions(), golden.dimensions());
    let off = page
        .pixels()
        .zip(golden.pixels())
        .filter(|(a, b)| (0..3).any(|i| a.0[i].abs_diff(b.0[i]) > 16))
        .count();
    let fraction = off as f64 / f64::from(page.width() * page.height());
    if fraction > 0.001 {
        page.save(out.join("page_1_got.png")).unwrap();
    }
    assert!(
        fraction <= 0.001,
        "{off} pixels ({:.3} %) differ from {}; this run's page is in {}",
        fraction * 100.0,
        golden_path.display(),
        out.display()
    );
}

#[test]
fn a_period_report_from_the_records_and_its_blinded_form() {
    let out = scratch("period");
    let db = out.join("records.sqlite");
    let mut r = Records::open(&db).unwrap();
    r.add_patient(&Patient {
        pseudonym: "R-7".into(),
        affected_side: "right".into(),
        neglect_side: None,
        language: None,
        upper_arm_m: 0.3,
        forearm_m: 0.26,
        hand_m: 0.19,
        stroke_date: Some("2026-10-01".into()),
        admission_date: Some("2026-10-03".into()),
        study_group: Some("robot-arm".into()),
    })
    .unwrap();
    let today = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
    let plan = SessionPlan {
        exercises: vec![Activity::Clock(Default::default())],
        ..SessionPlan::default()
    };
    let id = r
        .add_prescription(
            "R-7",
            &Prescription {
                id: 0,
                name: "clock".into(),
                plan: plan.clone(),
                sessions_per_week: 7,
                start_date: today.clone(),
                end_date: None,
                active: true,
            },
        )
        .unwrap();
    // A completed session whose recording is the committed clock session: the report analyses it.
    let recording = data("data/clock_golden.mcap");
    let s = r
        .start_session(
            "R-7",
            Some(id),
            &Exercise::Plan(plan),
            Some(recording.to_str().unwrap()),
        )
        .unwrap();
    r.finish_session(
        &s,
        &SessionOutcome {
            status: SessionStatus::Completed,
            active_seconds: 1200.0,
            cycles_done: 5,
            cycles_planned: 5,
            indicators: None,
            failure: None,
        },
    )
    .unwrap();
    r.add_diagnostics(
        "R-7",
        &[Diagnostic {
            date: today.clone(),
            axis: "x".into(),
            range_of_motion: 0.21,
            max_force_positive: 9.0,
            max_force_negative: 7.5,
            recording: None,
        }],
    )
    .unwrap();
    let report = period_report(&mut r, "R-7", (&today, &today), false, Language::English).unwrap();
    let html = report.html().unwrap();
    for section in [
        "Adherence",
        "sessions completed: 1 of 1 planned (100 %)",
        "Sessions",
        "Movement indicators across sessions",
        "Latest session",
        "Hand paths over the desired paths",
        "beyond MDC",
        "Diagnostics: range of motion and maximum force",
        "Clinical scales",
        "study group robot-arm",
    ] {
        assert!(html.contains(section), "no {section:?} in the report");
    }
    // The session's indicators were analysed from its recording and stored.
    assert!(
        r.sessions("R-7", None, None).unwrap()[0]
            .indicators
            .is_some()
    );
    // The same report in Italian: its words, its dates day first.
    let italian = period_report(&mut r, "R-7", (&today, &today), false, Language::Italian)
        .unwrap()
        .html()
        .unwrap();
    let day_first = format!("{}/{}/{}", &today[8..10], &today[5..7], &today[..4]);
    for section in [
        "Aderenza",
        "sedute completate: 1 su 1 previste (100 %)",
        "Sedute",
        "Ultima seduta",
        "oltre la MDC",
        "Diagnostica: escursione e forza massima",
        "Scale cliniche",
        "gruppo di studio robot-arm",
        "<td>0,210</td>",
        &format!("Periodo dal {day_first} al {day_first}"),
    ] {
        assert!(
            italian.contains(section),
            "no {section:?} in the Italian report"
        );
    }
    let blinded = period_report(&mut r, "R-7", (&today, &today), true, Language::English).unwrap();
    let html = blinded.html().unwrap();
    assert!(
        !html.contains("robot-arm"),
        "the blinded report shows the group"
    );
    assert!(html.contains("(blinded)"));
    let files = blinded.write(&out).unwrap();
    assert!(files.iter().any(|f| f.ends_with("sessions.csv")));
    assert!(files.iter().any(|f| f.ends_with("indicator_trends.csv")));
}

/// A patient's sessions with surface EMG: the period report follows each muscle's indicators
/// and the co-contraction across them (stored in the records with the movement indicators).
#[test]
fn a_period_report_follows_the_muscles_and_the_joints_across_sessions() {
    let out = scratch("period_emg");
    let recording = out.join("emg.mcap");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["session", "--headless", "--device", "sim:planar"])
        .args(["--patient", "moderate", "--exercise", "clock_planar"])
        .args(["--duration", "6", "--emg"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/emg/planar_arm.toml"))
        .arg("--out")
        .arg(&recording)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = Records::open(&out.join("records.sqlite")).unwrap();
    r.add_patient(&Patient {
        pseudonym: "E-1".into(),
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
    let today = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
    for _ in 0..2 {
        let s = r
            .start_session(
                "E-1",
                None,
                &Exercise::Activity(Activity::Clock(Default::default())),
                Some(recording.to_str().unwrap()),
            )
            .unwrap();
        r.finish_session(
            &s,
            &SessionOutcome {
                status: SessionStatus::Completed,
                active_seconds: 6.0,
                cycles_done: 1,
                cycles_planned: 1,
                indicators: None,
                failure: None,
            },
        )
        .unwrap();
    }
    let report = period_report(&mut r, "E-1", (&today, &today), false, Language::English).unwrap();
    let html = report.html().unwrap();
    assert!(
        html.contains("Muscle activity across sessions (EMG)"),
        "{html}"
    );
    assert!(html.contains("co-contraction, triceps / biceps"), "{html}");
    let stored = r.sessions("E-1", None, None).unwrap()[0]
        .indicators
        .clone()
        .unwrap();
    let emg = stored["emg"].as_object().unwrap();
    assert!(emg["triceps.mean_activation"].as_f64().unwrap() > 0.0);
    assert!(emg.contains_key("co_contraction.posterior_deltoid/pectoralis"));
    // The arm reconstructed on the planar robot: its joints across the sessions too.
    assert!(html.contains("The arm's joints across sessions"), "{html}");
    assert!(html.contains("elbow flexion, range of motion"), "{html}");
    let joints = stored["joints"].as_object().unwrap();
    assert!(
        joints["elbow_flexion.rom"].as_f64().unwrap() > 0.0,
        "{joints:?}"
    );
    assert!(
        joints["manipulability_w1"].as_f64().unwrap() > 0.0,
        "{joints:?}"
    );
    let files = report.write(&out.join("report")).unwrap();
    assert!(files.iter().any(|f| f.ends_with("emg_trends.csv")));
    assert!(files.iter().any(|f| f.ends_with("joints_trends.csv")));
    // The CSV keeps the records' keys, for a script to look up.
    let csv = std::fs::read_to_string(out.join("report/joints_trends.csv")).unwrap();
    assert!(csv.contains("\nelbow_flexion.rom,2,"), "{csv}");
}

/// `rehab report --language it`: the PDF's and the HTML's words, decimal marks and dates in
/// Italian; the CSV files the same as the English report's (data for scripts).
#[test]
fn a_report_in_italian_through_the_binary_and_its_csv_unchanged() {
    let file = data("data/clock_golden.mcap");
    let run = |language: &str| {
        let out = scratch(&format!("language_{language}"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_rehab"))
            .arg("report")
            .arg(&file)
            .args(["--language", language, "--png"])
            .arg("--out")
            .arg(&out)
            .env("RUST_LOG", "warn")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (en, it) = (run("en"), run("it"));
    let html = std::fs::read_to_string(it.join("report.html")).unwrap();
    for words in [
        "<html lang=\"it\">",
        "Referto della seduta",
        "Traiettorie della mano sulle traiettorie desiderate",
        "Profili di velocità, medi per direzione",
        "<th>verso</th>",
        "Indicatori per direzione",
        "su 1</td>",
    ] {
        assert!(html.contains(words), "no {words:?} in the Italian report");
    }
    assert!(
        !html.contains("Hand paths"),
        "English left in the Italian report"
    );
    // A decimal comma in the table's cells (the indicators have three decimals).
    let cells: Vec<&str> = html.split("<td>").skip(1).collect();
    assert!(
        cells.iter().any(|c| c.starts_with("0,")) && !cells.iter().any(|c| c.starts_with("0.")),
        "the table's numbers are not written the Italian way"
    );
    // The date of the recording, day first.
    let start = Recording::read(&file).unwrap().header.unwrap().start_time;
    let (y, m, d) = (&start[..4], &start[5..7], &start[8..10]);
    assert!(html.contains(&format!("{d}/{m}/{y}")), "no Italian date");
    assert_eq!(
        std::fs::read(en.join("indicators.csv")).unwrap(),
        std::fs::read(it.join("indicators.csv")).unwrap(),
        "the CSV differs with the report's language"
    );
    // The printed page differs from the English one (its words do).
    assert_ne!(
        std::fs::read(en.join("page_1.png")).unwrap(),
        std::fs::read(it.join("page_1.png")).unwrap()
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_rehab"))
        .arg("report")
        .arg(&file)
        .args(["--language", "xx", "--out"])
        .arg(scratch("language_xx"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("en, it"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}
