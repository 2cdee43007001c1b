//! A full disk during a session: `rehab session --headless` of a registered patient, run with
//! its file size limited (RLIMIT_FSIZE through the shell's `ulimit -f`, SIGXFSZ ignored so a
//! write past the limit fails with EFBIG as on a full disk). The recorder's first write error is
//! logged while the session still runs (before its summary), the session runs to its end, the
//! patient's session row ends `failed` with the reason, what was written before stays readable,
//! and the command exits with an error naming the file.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::clinic::records::Records;
use rehab_app::clinic::records::therapy::SessionStatus;
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn a_full_disk_fails_the_recording_at_once_and_the_session_row_says_so() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("recording_disk_full");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    {
        let mut r = Records::open(&Records::default_path(&dir)).unwrap();
        r.add_patient(&rehab_app::clinic::records::Patient {
            pseudonym: "DF-1".into(),
            affected_side: "left".into(),
            neglect_side: None,
            language: None,
            upper_arm_m: 0.31,
            forearm_m: 0.27,
            hand_m: 0.19,
            stroke_date: None,
            admission_date: None,
            study_group: None,
        })
        .unwrap();
    }
    let out = dir.join("full.mcap");
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_planar_short.toml");
    // 400 KiB: the records stay well under it, the recording (about 11 MB a minute) passes it
    // within seconds.
    let script = format!(
        "trap '' XFSZ; ulimit -f 400; exec {rehab} --data-dir {dir} session --headless \
         --device sim:planar --patient healthy --patient-id DF-1 --exercise {exercise} \
         --duration 8 --out {out} 2>&1",
        rehab = env!("CARGO_BIN_EXE_rehab"),
        dir = dir.display(),
        exercise = exercise.display(),
        out = out.display(),
    );
    let o = Command::new("bash")
        .args(["-c", &script])
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        !o.status.success(),
        "a failed recording must fail the command:\n{text}"
    );
    let failed_at = text
        .find("the recording failed")
        .unwrap_or_else(|| panic!("no error line:\n{text}"));
    let summary_at = text
        .find("session: ")
        .unwrap_or_else(|| panic!("the session did not run to its end:\n{text}"));
    assert!(
        failed_at < summary_at,
        "the error was not shown while the session ran:\n{text}"
    );
    assert!(text.contains("recording FAILED"), "{text}");
    assert!(
        text.contains("written to the records of patient DF-1"),
        "{text}"
    );
    assert!(text.contains(&out.display().to_string()), "{text}");

    // The session's row ends failed, with the reason.
    let r = Records::open(&Records::default_path(&dir)).unwrap();
    let sessions = r.sessions("DF-1", None, None).unwrap();
    assert_eq!(sessions.len(), 1);
    assert_eq!(
        sessions[0].status,
        SessionStatus::Failed,
        "{:?}",
        sessions[0]
    );
    let failure = sessions[0].failure.as_deref().unwrap_or_default();
    assert!(failure.contains("full.mcap"), "{failure}");
    // What was written before the disk filled is still there to read.
    let rec = rehab_app::recording::reader::Recording::read(&out).unwrap();
    assert!(rec.messages > 0 && rec.incomplete().is_some());
}
