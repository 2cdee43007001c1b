//! A ward's shared records on PostgreSQL through the real commands (issue 18): stations' headless
//! sessions write to the server given by `--records postgres://…`; the server stopped in the
//! middle of a session does not stop the session (its loop and recording are local): its rows
//! wait on disk, and are written when the server is back (`rehab records sync`, or the station's
//! next session), with nothing lost and nothing doubled. Two stations' sessions run at once
//! against the same server.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::clinic::records::pending::PendingRows;
use rehab_app::clinic::records::therapy::SessionStatus;
use rehab_app::clinic::records::{Patient, Records, RecordsLocation};
use rehab_tests::postgres_server::PostgresServer;
use rehab_tests::process::{rehab_binary, serial, wait_until};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn patient(pseudonym: &str) -> Patient {
    Patient {
        pseudonym: pseudonym.into(),
        affected_side: "right".into(),
        neglect_side: None,
        language: None,
        upper_arm_m: 0.3,
        forearm_m: 0.26,
        hand_m: 0.18,
        stroke_date: None,
        admission_date: None,
        study_group: None,
    }
}

fn session(data: &Path, url: &str, pseudonym: &str, seconds: &str, out: &Path) -> Child {
    Command::new(rehab_binary())
        .args(["--data-dir", data.to_str().unwrap(), "--records", url])
        .args([
            "session",
            "--headless",
            "--device",
            "sim:planar",
            "--exercise",
            "clock_planar",
            "--duration",
            seconds,
            "--patient-id",
            pseudonym,
            "--out",
            out.to_str().unwrap(),
        ])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finished(child: Child) -> Output {
    let o = child.wait_with_output().unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn sync(data: &Path, url: &str) -> Output {
    Command::new(rehab_binary())
        .args(["--data-dir", data.to_str().unwrap(), "--records", url])
        .args(["records", "sync"])
        .env("RUST_LOG", "warn")
        .output()
        .unwrap()
}

#[test]
fn a_station_that_loses_the_records_server_keeps_its_session_and_writes_it_when_it_is_back() {
    let _turn = serial();
    let server = PostgresServer::start();
    let url = server.create_database("ward_records");
    let location = RecordsLocation::Postgres(url.clone());
    let root = dir("ward_records_lost");
    let (data, recording) = (root.join("bed1"), root.join("bed1.mcap"));
    let mut records = Records::open_at(&location, None).unwrap();
    records.add_patient(&patient("L-1")).unwrap();

    let child = session(&data, &url, "L-1", "10", &recording);
    // The session's first row is on the server once it runs; then the server goes away.
    assert!(
        wait_until(20.0, || records
            .sessions("L-1", None, None)
            .is_ok_and(|s| s.len() == 1)),
        "the session's start reached the server"
    );
    drop(records);
    server.stop();
    let o = finished(child);
    let stdout = String::from_utf8_lossy(&o.stdout);
    // The session played and recorded to its end; its rows wait on disk.
    assert!(recording.exists(), "{stdout}");
    assert!(stdout.contains("cannot be reached"), "{stdout}");
    let queue = PendingRows::open(&PendingRows::default_path(&data)).unwrap();
    assert_eq!(
        queue.len(),
        2,
        "its recording and how it ended wait: {stdout}"
    );

    // While the server is still away, a sync says so and keeps everything.
    let o = sync(&data, &url);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("still wait"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        PendingRows::open(&PendingRows::default_path(&data))
            .unwrap()
            .len(),
        2
    );

    server.start_again();
    let o = sync(&data, &url);
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("2 queued session rows written"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(!PendingRows::default_path(&data).exists());
    let records = Records::open_at(&location, None).unwrap();
    let sessions = records.sessions("L-1", None, None).unwrap();
    assert_eq!(sessions.len(), 1, "written once");
    let s = &sessions[0];
    assert_eq!(
        s.status,
        SessionStatus::Stopped,
        "ended by --duration: {s:?}"
    );
    assert_eq!(s.recording.as_deref(), recording.to_str());
    assert!(s.ended.is_some() && s.active_seconds > 5.0, "{s:?}");
    // Nothing more to write: a second sync changes nothing.
    assert!(sync(&data, &url).status.success());
    assert_eq!(records.sessions("L-1", None, None).unwrap().len(), 1);
}

#[test]
fn two_stations_sessions_at_once_on_one_server_and_a_station_started_while_it_is_down() {
    let _turn = serial();
    let server = PostgresServer::start();
    let url = server.create_database("ward_two");
    let location = RecordsLocation::Postgres(url.clone());
    let root = dir("ward_records_two");
    let mut records = Records::open_at(&location, None).unwrap();
    for p in ["A-1", "B-1"] {
        records.add_patient(&patient(p)).unwrap();
    }
    let a = session(&root.join("bed_a"), &url, "A-1", "4", &root.join("a.mcap"));
    let b = session(&root.join("bed_b"), &url, "B-1", "4", &root.join("b.mcap"));
    finished(a);
    finished(b);
    for p in ["A-1", "B-1"] {
        let s = records.sessions(p, None, None).unwrap();
        assert_eq!(s.len(), 1, "{p}");
        // Ended by --duration before the game's end: stopped, with its end written.
        assert_eq!(s[0].status, SessionStatus::Stopped, "{p}");
        assert!(s[0].ended.is_some(), "{p}");
    }
    drop(records);

    // A station started while the server is down plays all the same; its next session, with
    // the server back, writes what waited first.
    server.stop();
    let bed = root.join("bed_a");
    let o = finished(session(&bed, &url, "A-1", "3", &root.join("a2.mcap")));
    assert!(String::from_utf8_lossy(&o.stdout).contains("cannot be reached"));
    assert_eq!(
        PendingRows::open(&PendingRows::default_path(&bed))
            .unwrap()
            .len(),
        3,
        "started, its recording, how it ended"
    );
    server.start_again();
    finished(session(&bed, &url, "A-1", "3", &root.join("a3.mcap")));
    assert!(!PendingRows::default_path(&bed).exists());
    let records = Records::open_at(&location, None).unwrap();
    let recordings: Vec<_> = records
        .sessions("A-1", None, None)
        .unwrap()
        .into_iter()
        .map(|s| (s.recording.unwrap_or_default(), s.status))
        .collect();
    assert_eq!(recordings.len(), 3, "{recordings:?}");
    for (name, (file, status)) in ["a.mcap", "a2.mcap", "a3.mcap"].iter().zip(&recordings) {
        assert!(file.ends_with(name), "{recordings:?}");
        assert_eq!(*status, SessionStatus::Stopped, "{recordings:?}");
    }
}

/// TLS to the records' server (libpq's `sslrootcert`, `sslcert`, `sslkey` in the URL): the
/// station checks the server's certificate against the ward's CA and its host name; a server it
/// cannot verify is refused with the reason (never queued as "unreachable"), and TLS asked for
/// without a CA to check against is refused before connecting.
#[test]
fn the_records_server_over_tls_is_verified_by_the_wards_ca() {
    let _turn = serial();
    let root = dir("ward_records_tls");
    let rehab_ok = |args: &[&str]| {
        let o = Command::new(rehab_binary())
            .current_dir(&root)
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    rehab_ok(&["pki", "init", "--dir", "pki", "--ward", "unit3"]);
    // The server's certificate from the ward's CA, for the address the stations use.
    rehab_ok(&[
        "pki",
        "issue",
        "--dir",
        "pki",
        "--role",
        "router",
        "records",
        "--host",
        "127.0.0.1",
    ]);
    rehab_ok(&["pki", "init", "--dir", "other", "--ward", "elsewhere"]);
    let server = PostgresServer::start_with_tls(
        &root.join("pki/router-records.pem"),
        &root.join("pki/router-records.key"),
    );
    let url = server.create_database("ward_tls");
    let ca = root.join("pki/ca.pem");
    let verified = format!("{url}?sslrootcert={}", ca.display());
    let mut records = Records::open_at(&RecordsLocation::Postgres(verified), None).unwrap();
    records.add_patient(&patient("T-1")).unwrap();
    assert_eq!(records.search_patients("").unwrap(), ["T-1"]);
    assert_eq!(
        server.psql_value(
            "SELECT count(*) FROM pg_stat_ssl s JOIN pg_stat_activity a USING (pid) \
             WHERE a.application_name = 'rehab' AND s.ssl"
        ),
        "1",
        "the records' connection is TLS"
    );
    drop(records);

    // Another CA, or a host name the certificate does not give: refused, with the reason.
    let foreign = format!("{url}?sslrootcert={}", root.join("other/ca.pem").display());
    let other_host = url.replace("127.0.0.1", "localhost");
    for bad in [
        foreign,
        format!("{other_host}?sslrootcert={}", ca.display()),
    ] {
        let e = Records::open_at(&RecordsLocation::Postgres(bad.clone()), None).unwrap_err();
        assert!(
            matches!(e, rehab_app::clinic::records::RecordError::Postgres { .. }),
            "{bad}: {e}"
        );
        assert!(e.to_string().contains("TLS"), "{e}");
    }
    let e = Records::open_at(
        &RecordsLocation::Postgres(format!("{url}?sslmode=require")),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("sslrootcert"), "{e}");
}
