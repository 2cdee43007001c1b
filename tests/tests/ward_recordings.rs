//! A ward's recordings directory through the real commands (issue 18): a station's headless
//! session records locally, copies the finished file into the ward's directory with its SHA-256
//! in the records; the period report reads the copy after checking it, and a copy changed or gone
//! is named with its session in the report, never a crash. A directory that is not there (a share
//! not mounted) is refused before the session starts.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::clinic::archive::sha256_of;
use rehab_app::clinic::records::{Patient, Records};
use rehab_tests::process::{rehab_binary, serial};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rehab(data: &Path, args: &[&str]) -> Output {
    Command::new(rehab_binary())
        .arg("--data-dir")
        .arg(data)
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap()
}

fn report_html(data: &Path, out: &Path, today: &str) -> String {
    let o = rehab(
        data,
        &[
            "report",
            "--patient",
            "W-1",
            "--from",
            today,
            "--to",
            today,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("report.html")).unwrap()
}

#[test]
fn recordings_are_archived_with_their_hash_and_a_changed_or_missing_copy_is_named() {
    let _turn = serial();
    let root = dir("ward_recordings");
    let (data, ward) = (root.join("data"), root.join("ward"));
    std::fs::create_dir_all(&ward).unwrap();
    let mut records = Records::open(&Records::default_path(&data)).unwrap();
    records
        .add_patient(&Patient {
            pseudonym: "W-1".into(),
            affected_side: "left".into(),
            neglect_side: None,
            language: None,
            upper_arm_m: 0.3,
            forearm_m: 0.25,
            hand_m: 0.18,
            stroke_date: None,
            admission_date: None,
            study_group: None,
        })
        .unwrap();
    drop(records);
    let local = root.join("local.mcap");
    let session = |ward: &Path| {
        rehab(
            &data,
            &[
                "session",
                "--headless",
                "--device",
                "sim:planar",
                "--exercise",
                "clock_planar",
                "--duration",
                "4",
                "--patient-id",
                "W-1",
                "--ward-recordings",
                ward.to_str().unwrap(),
                "--out",
                local.to_str().unwrap(),
            ],
        )
    };

    // A share that is not there: refused before anything runs, nothing recorded.
    let o = session(&root.join("not-mounted"));
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("--ward-recordings") && stderr.contains("not-mounted"),
        "{stderr}"
    );
    assert!(!local.exists());

    let o = session(&ward);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("archived to "), "{stdout}");
    let records = Records::open(&Records::default_path(&data)).unwrap();
    let s = records.sessions("W-1", None, None).unwrap().remove(0);
    let (archived, sha) = s.archived.clone().expect("the archive in the records");
    let archived = PathBuf::from(archived);
    assert!(archived.starts_with(&ward), "{}", archived.display());
    assert_eq!(
        sha,
        sha256_of(&local).unwrap(),
        "the copy's hash is the local file's"
    );
    assert_eq!(sha, sha256_of(&archived).unwrap());
    assert_eq!(sha.len(), 64);
    drop(records);

    let today = s.started[..10].to_owned();
    let html = report_html(&data, &root.join("report_ok"), &today);
    assert!(
        !html.contains("could not be used"),
        "a sound copy is read as is"
    );
    assert!(html.contains("Latest session"));

    // One byte of the archived copy changed: the report names the session and the corruption,
    // and reads the station's own file instead.
    let mut bytes = std::fs::read(&archived).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x40;
    std::fs::write(&archived, &bytes).unwrap();
    let html = report_html(&data, &root.join("report_corrupt"), &today);
    assert!(html.contains("could not be used"), "{html}");
    assert!(
        html.contains("corrupted") && html.contains("the session of"),
        "{html}"
    );
    assert!(
        html.contains("Latest session"),
        "the local file is read instead"
    );

    // Both gone: named as missing, the report still written.
    std::fs::remove_file(&archived).unwrap();
    std::fs::remove_file(&local).unwrap();
    let html = report_html(&data, &root.join("report_missing"), &today);
    assert!(html.contains("missing"), "{html}");
    assert!(!html.contains("Latest session"));
}
