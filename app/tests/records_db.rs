//! The therapist's records: the schema is made from an empty database by the migrations;
//! patients and assessments round-trip; every out-of-range or inconsistent value is refused with
//! its field named; a process killed mid-write leaves a consistent database with every confirmed
//! write in it. The tests of the records' API run on both stores, an SQLite file and a PostgreSQL
//! server (a throwaway one: `postgres_server`); two stations writing at once lose nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::clinic::records::assessment::{ClinicalScales, Fim, FuglMeyer, MotorStatusScale};
use rehab_app::clinic::records::{Patient, RecordError, Records, RecordsLocation, SCHEMA_VERSION};
use rehab_games::activity::Activity;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};

#[path = "../../tests/src/postgres_server.rs"]
#[allow(dead_code)] // Stopping and restarting a server: the cross-process tests use them.
mod postgres_server;

/// Where a test's records are: a new SQLite file, or a new database on a PostgreSQL server.
enum Store {
    Sqlite(PathBuf),
    Postgres(String, #[allow(dead_code)] postgres_server::PostgresServer),
}

impl Store {
    fn sqlite(name: &str) -> Self {
        Self::Sqlite(db(&format!("{name}.sqlite")))
    }

    fn postgres(name: &str) -> Self {
        let server = postgres_server::PostgresServer::shared_or_start();
        Self::Postgres(server.create_database(name), server)
    }

    fn location(&self) -> RecordsLocation {
        match self {
            Self::Sqlite(path) => RecordsLocation::Sqlite(path.clone()),
            Self::Postgres(url, _) => RecordsLocation::Postgres(url.clone()),
        }
    }

    fn open(&self) -> Records {
        Records::open_at(&self.location(), None).unwrap()
    }
}

/// The test `$name(store: Store)` on an SQLite file and on a PostgreSQL server.
macro_rules! on_both_stores {
    ($($name:ident),* $(,)?) => {$(
        mod $name {
            #[test]
            fn sqlite() {
                super::$name(super::Store::sqlite(stringify!($name)));
            }
            #[test]
            fn postgres() {
                super::$name(super::Store::postgres(stringify!($name)));
            }
        }
    )*};
}

on_both_stores!(
    schema_from_empty_and_round_trips,
    every_refusal_names_its_field,
    csv_export_and_its_blinded_form,
    taught_paths_prescriptions_and_sessions_round_trip_with_adherence,
    two_stations_writing_at_once_lose_nothing,
);

fn db(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("records");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    for ext in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{ext}", path.display()));
    }
    path
}

fn patient(pseudonym: &str) -> Patient {
    Patient {
        pseudonym: pseudonym.into(),
        affected_side: "left".into(),
        neglect_side: None,
        language: None,
        upper_arm_m: 0.31,
        forearm_m: 0.27,
        hand_m: 0.19,
        stroke_date: Some("2026-10-02".into()),
        admission_date: Some("2026-10-05".into()),
        study_group: Some("B".into()),
    }
}

fn scales() -> ClinicalScales {
    let mut s = ClinicalScales {
        fugl_meyer: Some(FuglMeyer {
            total: 38,
            shoulder_elbow_coordination: 28,
            wrist_hand: 10,
        }),
        motor_power: Some(45),
        mss: Some(MotorStatusScale {
            shoulder_elbow: 22.0,
            wrist_hand: 14.5,
        }),
        fim: Some(Fim {
            total: 90,
            motor: 62,
        }),
        vas_pain: Some(12.0),
        vas_acceptance: Some(80.0),
        nine_hole_peg_s: Some(48.2),
        mmse: Some(27),
        ..ClinicalScales::default()
    };
    s.mrc.insert("shoulder_flexion".into(), 3);
    s.modified_ashworth
        .insert("elbow_flexors".into(), "1+".into());
    s
}

fn schema_from_empty_and_round_trips(store: Store) {
    let mut r = store.open();
    assert_eq!(r.schema_version().unwrap(), SCHEMA_VERSION);
    r.add_patient(&patient("P-001")).unwrap();
    r.add_patient(&patient("P-002")).unwrap();
    r.add_assessment("P-001", "2026-10-06", &scales(), "baseline")
        .unwrap();
    drop(r);
    // Reopening applies nothing twice and finds everything.
    let mut r = store.open();
    assert_eq!(r.schema_version().unwrap(), SCHEMA_VERSION);
    assert_eq!(r.patient("P-001").unwrap(), patient("P-001"));
    // The neglected side is kept per patient, changed, and cleared.
    let right = Some(rehab_games::body::Side::Right);
    r.set_neglect_side("P-002", right).unwrap();
    assert_eq!(r.patient("P-002").unwrap().neglect(), right);
    assert_eq!(
        r.patient("P-002").unwrap().neglect_side.as_deref(),
        Some("right")
    );
    r.set_neglect_side("P-002", None).unwrap();
    assert_eq!(r.patient("P-002").unwrap().neglect(), None);
    assert!(matches!(
        r.set_neglect_side("NOBODY", right),
        Err(RecordError::NotFound { .. })
    ));
    assert_eq!(r.search_patients("p-00").unwrap(), vec!["P-001", "P-002"]);
    let a = r.assessments("P-001").unwrap();
    assert_eq!(a.len(), 1);
    assert_eq!(a[0].scales, scales());
    assert_eq!(a[0].notes, "baseline");
    assert!(matches!(
        r.patient("nobody"),
        Err(RecordError::NotFound { .. })
    ));
    assert_eq!(r.integrity_check().unwrap(), "ok");
}

fn every_refusal_names_its_field(store: Store) {
    let mut r = store.open();
    r.add_patient(&patient("P-1")).unwrap();
    type Change = Box<dyn Fn(&mut ClinicalScales)>;
    let cases: Vec<(&str, Change)> = vec![
        (
            "mrc.shoulder_flexion",
            Box::new(|s| {
                s.mrc.insert("shoulder_flexion".into(), 6);
            }),
        ),
        (
            "fugl_meyer.total",
            Box::new(|s| {
                s.fugl_meyer = Some(FuglMeyer {
                    total: 40,
                    shoulder_elbow_coordination: 28,
                    wrist_hand: 10,
                });
            }),
        ),
        (
            "fugl_meyer.shoulder_elbow_coordination",
            Box::new(|s| {
                s.fugl_meyer = Some(FuglMeyer {
                    total: 50,
                    shoulder_elbow_coordination: 43,
                    wrist_hand: 7,
                });
            }),
        ),
        (
            "fugl_meyer.wrist_hand",
            Box::new(|s| {
                s.fugl_meyer = Some(FuglMeyer {
                    total: 45,
                    shoulder_elbow_coordination: 20,
                    wrist_hand: 25,
                });
            }),
        ),
        (
            "fugl_meyer.total",
            Box::new(|s| {
                s.fugl_meyer = Some(FuglMeyer {
                    total: 67,
                    shoulder_elbow_coordination: 42,
                    wrist_hand: 24,
                });
            }),
        ),
        ("motor_power", Box::new(|s| s.motor_power = Some(71))),
        (
            "mss.shoulder_elbow",
            Box::new(|s| {
                s.mss = Some(MotorStatusScale {
                    shoulder_elbow: 40.5,
                    wrist_hand: 1.0,
                });
            }),
        ),
        (
            "mss.wrist_hand",
            Box::new(|s| {
                s.mss = Some(MotorStatusScale {
                    shoulder_elbow: 1.0,
                    wrist_hand: f64::NAN,
                });
            }),
        ),
        (
            "fim.total",
            Box::new(|s| {
                s.fim = Some(Fim {
                    total: 17,
                    motor: 13,
                })
            }),
        ),
        (
            "fim.motor",
            Box::new(|s| {
                s.fim = Some(Fim {
                    total: 100,
                    motor: 92,
                })
            }),
        ),
        (
            "fim.motor",
            Box::new(|s| {
                s.fim = Some(Fim {
                    total: 60,
                    motor: 60,
                })
            }),
        ),
        ("vas_pain", Box::new(|s| s.vas_pain = Some(-1.0))),
        (
            "vas_acceptance",
            Box::new(|s| s.vas_acceptance = Some(101.0)),
        ),
        (
            "modified_ashworth.elbow_flexors",
            Box::new(|s| {
                s.modified_ashworth
                    .insert("elbow_flexors".into(), "2+".into());
            }),
        ),
        (
            "nine_hole_peg_s",
            Box::new(|s| s.nine_hole_peg_s = Some(0.0)),
        ),
        ("mmse", Box::new(|s| s.mmse = Some(31))),
    ];
    for (field, change) in cases {
        let mut s = scales();
        change(&mut s);
        let e = r.add_assessment("P-1", "2026-10-06", &s, "").unwrap_err();
        assert!(
            matches!(&e, RecordError::Invalid { field: f, .. } if f == field),
            "{field}: {e}"
        );
    }
    let e = r
        .add_assessment("P-1", "2026-02-30", &scales(), "")
        .unwrap_err();
    assert!(e.to_string().starts_with("date:"), "{e}");
    type PatientChange = Box<dyn Fn(&mut Patient)>;
    let cases: Vec<(&str, PatientChange)> = vec![
        ("pseudonym", Box::new(|p| p.pseudonym = "Jane Doe".into())),
        ("pseudonym", Box::new(|p| p.pseudonym = "P-1".into())),
        (
            "affected_side",
            Box::new(|p| p.affected_side = "both".into()),
        ),
        (
            "neglect_side",
            Box::new(|p| p.neglect_side = Some("centre".into())),
        ),
        ("upper_arm_m", Box::new(|p| p.upper_arm_m = 1.2)),
        ("forearm_m", Box::new(|p| p.forearm_m = f64::NAN)),
        ("hand_m", Box::new(|p| p.hand_m = 0.0)),
        (
            "stroke_date",
            Box::new(|p| p.stroke_date = Some("yesterday".into())),
        ),
        (
            "admission_date",
            Box::new(|p| p.admission_date = Some("2026-09-01".into())),
        ),
    ];
    for (field, change) in cases {
        let mut p = patient("P-2");
        change(&mut p);
        let e = r.add_patient(&p).unwrap_err();
        assert!(
            matches!(&e, RecordError::Invalid { field: f, .. } if f == field),
            "{field}: {e}"
        );
    }
    // Nothing refused was written.
    assert!(r.assessments("P-1").unwrap().is_empty());
    assert_eq!(r.search_patients("").unwrap(), vec!["P-1"]);
}

/// The child of the crash test: registers patients one by one, printing each confirmed one.
#[test]
fn crash_child_writer() {
    let Some(path) = std::env::var_os("REHAB_RECORDS_CRASH_CHILD") else {
        return; // Only as the child of the crash test.
    };
    let mut r = Records::open(std::path::Path::new(&path)).unwrap();
    for n in 0.. {
        r.add_patient(&patient(&format!("C-{n}"))).unwrap();
        println!("confirmed {n}");
    }
}

#[test]
fn a_process_killed_mid_write_leaves_every_confirmed_write() {
    let path = db("crash.sqlite");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "crash_child_writer",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("REHAB_RECORDS_CRASH_CHILD", &path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut confirmed = None;
    for line in BufReader::new(child.stdout.take().unwrap()).lines() {
        let line = line.unwrap();
        if let Some(n) = line.strip_prefix("confirmed ") {
            let n: u64 = n.parse().unwrap();
            confirmed = Some(n);
            if n >= 40 {
                break;
            }
        }
    }
    child.kill().unwrap(); // SIGKILL, mid-write
    child.wait().unwrap();
    let confirmed = confirmed.expect("the child confirmed nothing");
    let r = Records::open(&path).unwrap();
    assert_eq!(r.integrity_check().unwrap(), "ok");
    let stored = r.search_patients("C-").unwrap().len() as u64;
    assert!(
        stored > confirmed,
        "{stored} patients stored, {} confirmed",
        confirmed + 1
    );
    for n in 0..=confirmed {
        r.patient(&format!("C-{n}")).unwrap();
    }
}

#[test]
fn a_version_1_file_is_migrated_and_diagnostics_show_progress() {
    let path = db("upgrade.sqlite");
    {
        // A database as version 1 of this program left it.
        let c = rusqlite::Connection::open(&path).unwrap();
        c.execute_batch(include_str!(
            "../migrations/0001_patients_and_assessments.sql"
        ))
        .unwrap();
        c.pragma_update(None, "user_version", 1).unwrap();
        c.execute(
            "INSERT INTO patient (pseudonym, affected_side, upper_arm_m, forearm_m, hand_m, created) \
             VALUES ('OLD-1', 'right', 0.3, 0.26, 0.19, '2026-01-01T00:00:00Z')",
            [],
        )
        .unwrap();
    }
    let mut r = Records::open(&path).unwrap();
    assert_eq!(r.schema_version().unwrap(), SCHEMA_VERSION);
    assert_eq!(SCHEMA_VERSION, 8);
    // Version 7's neglected side: none for a patient from before, settable.
    assert_eq!(r.patient("OLD-1").unwrap().neglect(), None);
    r.set_neglect_side("OLD-1", Some(rehab_games::body::Side::Left))
        .unwrap();
    assert_eq!(
        r.patient("OLD-1").unwrap().neglect(),
        Some(rehab_games::body::Side::Left)
    );
    // Version 3's tables are there for the old patient.
    assert!(r.taught_paths("OLD-1").unwrap().is_empty());
    assert!(r.prescriptions("OLD-1").unwrap().is_empty());
    assert_eq!(r.patient("OLD-1").unwrap().affected_side, "right");
    // Two transparent sessions' states: the range grows from 0.10 to 0.15 m, the pushing force
    // from 8 to 10 N.
    let states = |range: f64, force: f64| -> Vec<rehab_device::protocol::DeviceStateMsg> {
        (0..=100)
            .map(|k| {
                let mut s = rehab_device::protocol::DeviceStateMsg::default();
                let u = f64::from(k) / 100.0;
                s.position[0] = range * u;
                s.measured_force[0] = force * (std::f64::consts::PI * u).sin();
                s.measured_force[1] = -3.0 * u;
                s
            })
            .collect()
    };
    let axes = vec!["x".to_owned(), "y".to_owned()];
    for (date, range, force) in [("2026-10-06", 0.10, 8.0), ("2026-11-06", 0.15, 10.0)] {
        let d = rehab_app::clinic::records::Diagnostic::from_states(
            date,
            &axes,
            &states(range, force),
            None,
        )
        .unwrap();
        r.add_diagnostics("OLD-1", &d).unwrap();
    }
    let progress = r.diagnostic_progress("OLD-1").unwrap();
    let (axis, rom, push, pull) = &progress[0];
    assert_eq!(axis, "x");
    assert!((rom.change_percent.unwrap() - 50.0).abs() < 1e-9, "{rom:?}");
    assert!(
        (push.change_percent.unwrap() - 25.0).abs() < 1e-6,
        "{push:?}"
    );
    assert_eq!(pull.change_percent, None, "no force toward − on x");
    assert!((progress[1].3.latest - 3.0).abs() < 1e-9);
    // A measurement that makes no sense is refused and nothing is stored.
    let mut bad = rehab_app::clinic::records::Diagnostic::from_states(
        "2026-12-01",
        &axes,
        &states(0.1, 1.0),
        None,
    )
    .unwrap();
    bad[1].range_of_motion = f64::NAN;
    let e = r.add_diagnostics("OLD-1", &bad).unwrap_err();
    assert!(e.to_string().starts_with("range_of_motion"), "{e}");
    assert_eq!(r.diagnostics("OLD-1").unwrap().len(), 4);
}

fn csv_export_and_its_blinded_form(store: Store) {
    let mut r = store.open();
    r.add_patient(&patient("E-1")).unwrap();
    r.add_assessment("E-1", "2026-10-06", &scales(), "")
        .unwrap();
    // A session with its indicators, exported in long form.
    let exercise = rehab_games::exercise::Exercise::Activity(Activity::Clock(Default::default()));
    let s = r.start_session("E-1", None, &exercise, None).unwrap();
    r.finish_session(
        &s,
        &rehab_app::clinic::records::therapy::SessionOutcome {
            status: rehab_app::clinic::records::therapy::SessionStatus::Completed,
            active_seconds: 95.5,
            cycles_done: 1,
            cycles_planned: 1,
            indicators: Some(serde_json::json!({"N": {"duration_s": 1.5, "peak_speed_m_s": 0.2}})),
            failure: None,
        },
    )
    .unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(match store {
        Store::Sqlite(_) => "export_sqlite",
        Store::Postgres(..) => "export_postgres",
    });
    for (blinded, sub) in [(false, "open"), (true, "blinded")] {
        let out = dir.join(sub);
        let files = r.export_csv(&out, blinded).unwrap();
        assert_eq!(files.len(), 5);
        let sessions = std::fs::read_to_string(out.join("sessions.csv")).unwrap();
        assert!(
            sessions.contains(",clock,completed,95.5,1,1,"),
            "{sessions}"
        );
        let long = std::fs::read_to_string(out.join("session_indicators.csv")).unwrap();
        assert!(
            long.contains(",N,duration_s,1.5") && long.contains(",N,peak_speed_m_s,0.2"),
            "{long}"
        );
        let patients = std::fs::read_to_string(out.join("patients.csv")).unwrap();
        assert_eq!(patients.contains("study_group"), !blinded, "{patients}");
        assert!(patients.contains("neglect_side"), "{patients}");
        assert_eq!(patients.contains(",B"), !blinded, "{patients}");
        let mut rows = csv::Reader::from_path(out.join("assessments.csv")).unwrap();
        let headers = rows.headers().unwrap().clone();
        let row = rows.records().next().unwrap().unwrap();
        let get = |name: &str| {
            row.get(headers.iter().position(|h| h == name).unwrap())
                .unwrap()
                .to_owned()
        };
        assert_eq!(get("patient"), "E-1");
        assert_eq!(get("fugl_meyer_total"), "38");
        assert_eq!(get("fim_motor"), "62");
        assert_eq!(get("mmse"), "27");
    }
}

fn taught_paths_prescriptions_and_sessions_round_trip_with_adherence(store: Store) {
    use rehab_app::clinic::records::therapy::{Prescription, SessionOutcome, SessionStatus};
    use rehab_games::exercise::Exercise;
    use rehab_games::plan::SessionPlan;
    use rehab_games::therapy::IsometricConfig;

    let mut r = store.open();
    r.add_patient(&patient("T-1")).unwrap();
    let points = [[0.0, 0.0, 0.0], [0.05, 0.06, 0.0], [0.0, 0.11, 0.0]];
    r.add_taught_path("T-1", "reach out", &points).unwrap();
    let paths = r.taught_paths("T-1").unwrap();
    assert_eq!(paths.len(), 1);
    assert_eq!(paths[0].points, points);
    // Refusals name their field.
    let field = |e: RecordError| match e {
        RecordError::Invalid { field, .. } => field,
        other => panic!("{other}"),
    };
    assert_eq!(
        field(r.add_taught_path("T-1", "reach out", &points).unwrap_err()),
        "name"
    );
    assert_eq!(
        field(r.add_taught_path("T-1", "one", &points[..1]).unwrap_err()),
        "points"
    );
    assert_eq!(
        field(
            r.add_taught_path("T-1", "far", &[[0.0; 3], [f64::NAN, 0.0, 0.0]])
                .unwrap_err()
        ),
        "points"
    );

    let plan = SessionPlan {
        name: "week 1".into(),
        cycles: 2,
        exercises: vec![Activity::Isometric(IsometricConfig::default())],
        ..SessionPlan::default()
    };
    let prescription = Prescription {
        id: 0,
        name: "arm".into(),
        plan: plan.clone(),
        sessions_per_week: 10,
        start_date: "2026-12-01".into(),
        end_date: Some("2026-12-14".into()),
        active: true,
    };
    let id = r.add_prescription("T-1", &prescription).unwrap();
    let stored = r.prescription("T-1", id).unwrap();
    assert_eq!(stored.plan, plan);
    assert_eq!(stored.sessions_per_week, 10);
    for (bad, name) in [
        (
            Prescription {
                sessions_per_week: 20,
                ..prescription.clone()
            },
            "sessions_per_week",
        ),
        (
            Prescription {
                end_date: Some("2026-11-30".into()),
                ..prescription.clone()
            },
            "end_date",
        ),
        (
            Prescription {
                plan: SessionPlan {
                    cycles: 0,
                    ..plan.clone()
                },
                ..prescription.clone()
            },
            "plan.cycles",
        ),
    ] {
        assert_eq!(field(r.add_prescription("T-1", &bad).unwrap_err()), name);
    }

    // Two sessions: one completed, one stopped early.
    let exercise = Exercise::Plan(plan);
    let a = r
        .start_session("T-1", Some(id), &exercise, Some("a.mcap"))
        .unwrap();
    r.finish_session(
        &a,
        &SessionOutcome {
            status: SessionStatus::Completed,
            active_seconds: 360.0,
            cycles_done: 2,
            cycles_planned: 2,
            indicators: Some(serde_json::json!({"N": {"movement_time": 1.2}})),
            failure: None,
        },
    )
    .unwrap();
    let b = r.start_session("T-1", Some(id), &exercise, None).unwrap();
    r.finish_session(
        &b,
        &SessionOutcome {
            status: SessionStatus::Stopped,
            active_seconds: 90.0,
            cycles_done: 0,
            cycles_planned: 2,
            indicators: None,
            failure: None,
        },
    )
    .unwrap();
    let sessions = r.sessions("T-1", None, None).unwrap();
    assert_eq!(sessions.len(), 2);
    assert_eq!(sessions[0].status, SessionStatus::Completed);
    assert_eq!(
        sessions[0].indicators.as_ref().unwrap()["N"]["movement_time"],
        1.2
    );
    assert_eq!(sessions[1].game, "plan");
    let today = &sessions[0].started[..10];
    // Today's adherence under a prescription from today for a week at 7 a week: 1 planned a day.
    r.add_prescription(
        "T-1",
        &Prescription {
            sessions_per_week: 7,
            start_date: today.into(),
            end_date: None,
            ..prescription.clone()
        },
    )
    .unwrap();
    let adherence = r.adherence("T-1", today, today).unwrap();
    assert_eq!(adherence.completed, 1);
    assert_eq!(adherence.started, 2);
    assert!((adherence.active_minutes - 7.5).abs() < 1e-9);
    let expected = 1.0
        + if ("2026-12-01".."2026-12-15").contains(&today) {
            10.0 / 7.0
        } else {
            0.0
        };
    assert!((adherence.planned - expected).abs() < 1e-9, "{adherence:?}");
    r.deactivate_prescription(id).unwrap();
    assert!(!r.prescription("T-1", id).unwrap().active);
}

#[test]
fn several_processes_opening_a_fresh_data_directory_at_once_all_succeed() {
    // Six `rehab export` processes started together on an empty data directory: each opens the
    // records (creating and migrating them); every one must succeed and the schema be complete.
    for round in 0..3 {
        let dir =
            PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("concurrent-open-{round}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let children: Vec<_> = (0..6)
            .map(|k| {
                Command::new(env!("CARGO_BIN_EXE_rehab"))
                    .arg("--data-dir")
                    .arg(&dir)
                    .args(["export", "--csv"])
                    .arg(dir.join(format!("export-{k}")))
                    .env("RUST_LOG", "warn")
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for child in children {
            let out = child.wait_with_output().unwrap();
            assert!(
                out.status.success(),
                "round {round}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let records = Records::open(&Records::default_path(&dir)).unwrap();
        assert_eq!(records.schema_version().unwrap(), SCHEMA_VERSION);
    }
}

#[test]
fn records_of_version_3_migrate_and_keep_their_sessions_and_a_failed_session_keeps_its_reason() {
    use rehab_app::clinic::records::therapy::{SessionOutcome, SessionStatus};
    // A data directory as the previous release left it: migrations 1–3, one patient, one
    // completed session.
    let path = db("v3.sqlite");
    {
        let c = rusqlite::Connection::open(&path).unwrap();
        for sql in [
            include_str!("../migrations/0001_patients_and_assessments.sql"),
            include_str!("../migrations/0002_diagnostics.sql"),
            include_str!("../migrations/0003_prescriptions_and_sessions.sql"),
        ] {
            c.execute_batch(sql).unwrap();
        }
        c.execute_batch(
            "PRAGMA user_version = 3;
             INSERT INTO patient (pseudonym, affected_side, upper_arm_m, forearm_m, hand_m, created)
                 VALUES ('V-3', 'left', 0.3, 0.25, 0.08, '2026-12-01T10:00:00Z');
             INSERT INTO session (patient_id, game, started, ended, status, active_seconds,
                                  cycles_done, cycles_planned, recording)
                 VALUES (1, 'clock', '2026-12-01T10:05:00Z', '2026-12-01T10:15:00Z',
                         'completed', 600, 1, 1, 'old.mcap');",
        )
        .unwrap();
    }
    let mut r = Records::open(&path).unwrap();
    assert_eq!(r.schema_version().unwrap(), SCHEMA_VERSION);
    let sessions = r.sessions("V-3", None, None).unwrap();
    assert_eq!(sessions.len(), 1);
    assert_eq!(sessions[0].status, SessionStatus::Completed);
    assert_eq!(sessions[0].recording.as_deref(), Some("old.mcap"));
    assert_eq!(sessions[0].failure, None);

    let exercise = rehab_games::exercise::Exercise::Activity(Activity::Clock(Default::default()));
    let s = r
        .start_session("V-3", None, &exercise, Some("new.mcap"))
        .unwrap();
    r.finish_session(
        &s,
        &SessionOutcome {
            status: SessionStatus::Failed,
            active_seconds: 42.0,
            cycles_done: 0,
            cycles_planned: 1,
            indicators: None,
            failure: Some("new.mcap: No space left on device".into()),
        },
    )
    .unwrap();
    let sessions = r.sessions("V-3", None, None).unwrap();
    assert_eq!(sessions[1].status, SessionStatus::Failed);
    assert_eq!(
        sessions[1].failure.as_deref(),
        Some("new.mcap: No space left on device")
    );
}

/// Two stations write sessions and assessments into the same records at the same time (two
/// connections, two threads): every row is there afterwards, none doubled.
fn two_stations_writing_at_once_lose_nothing(store: Store) {
    use rehab_app::clinic::records::therapy::{SessionOutcome, SessionStatus};
    let mut r = store.open();
    for p in ["W-1", "W-2"] {
        r.add_patient(&patient(p)).unwrap();
    }
    const EACH: usize = 25;
    let exercise = rehab_games::exercise::Exercise::Activity(Activity::Clock(Default::default()));
    std::thread::scope(|scope| {
        for p in ["W-1", "W-2"] {
            let (store, exercise) = (&store, &exercise);
            scope.spawn(move || {
                let mut station = store.open();
                for i in 0..EACH {
                    let key = station.start_session(p, None, exercise, None).unwrap();
                    station
                        .set_session_recording(&key, &format!("{p}-{i}.mcap"))
                        .unwrap();
                    station
                        .finish_session(
                            &key,
                            &SessionOutcome {
                                status: SessionStatus::Completed,
                                active_seconds: i as f64,
                                cycles_done: 1,
                                cycles_planned: 1,
                                indicators: None,
                                failure: None,
                            },
                        )
                        .unwrap();
                    station
                        .add_assessment(p, "2026-12-17", &scales(), &format!("{i}"))
                        .unwrap();
                }
            });
        }
    });
    for p in ["W-1", "W-2"] {
        let sessions = r.sessions(p, None, None).unwrap();
        assert_eq!(sessions.len(), EACH, "{p}");
        let mut recordings: Vec<String> = sessions
            .iter()
            .filter_map(|s| s.recording.clone())
            .collect();
        recordings.sort();
        recordings.dedup();
        assert_eq!(recordings.len(), EACH, "{p}");
        assert!(
            sessions
                .iter()
                .all(|s| s.status == SessionStatus::Completed)
        );
        assert_eq!(r.assessments(p).unwrap().len(), EACH, "{p}");
    }
    r.add_patient(&patient("W-3")).unwrap();
    assert_eq!(r.search_patients("w-").unwrap(), ["W-1", "W-2", "W-3"]);
}
