//! A headless session on the embedded simulated device, recorded to MCAP, then read back: it
//! verifies bit for bit, renders frames and a contact sheet, a truncated copy still verifies up to
//! its cut (reported), and a foreign file is refused with a clear message.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::recording::reader::Recording;
use std::path::Path;
use std::process::Command;

fn rehab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap()
}

#[test]
fn headless_session_records_replays_and_verifies() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("session_replay");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("clock.mcap");
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_window_test.toml");
    let session = || {
        rehab(&[
            "session",
            "--headless",
            "--device",
            "sim:endpoint3d",
            "--patient",
            "healthy",
            "--exercise",
            exercise.to_str().unwrap(),
            "--until-done",
            "--out",
            file.to_str().unwrap(),
        ])
    };
    let out = session();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("movements completed: 8 of 8"), "{stdout}");
    assert!(stdout.contains(" 0 lost"), "{stdout}");

    let out = rehab(&["replay", file.to_str().unwrap(), "--verify"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("bit for bit"),
        "{stdout}"
    );

    let frames = dir.join("frames");
    let out = rehab(&[
        "replay",
        file.to_str().unwrap(),
        "--out",
        frames.to_str().unwrap(),
        "--fps",
        "2",
        "--size",
        "320x180",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(frames.join("contact_sheet.png").exists());
    assert!(frames.join("frame_00000.png").exists());

    // Truncated copies: everything before the cut is recovered and the cut is reported.
    let bytes = std::fs::read(&file).unwrap();
    let whole = Recording::from_bytes(&bytes, &file).unwrap();
    assert!(whole.truncated.is_none());
    for fraction in [0.3, 0.6, 0.9] {
        let cut = &bytes[..(bytes.len() as f64 * fraction) as usize];
        let r = Recording::from_bytes(cut, &file).unwrap();
        assert!(r.truncated.is_some(), "cut at {fraction}: not reported");
        assert!(
            r.messages > 0 && r.messages < whole.messages,
            "cut at {fraction}"
        );
        let v = rehab_app::replay::verify(&r).unwrap();
        assert_eq!(v.divergence, None, "cut at {fraction}");
        assert!(v.scenes > 0);
    }

    // Single-bit flips inside the data: never a silent change. Each copy is either refused as
    // corrupt (named, and `--verify` fails) or, where the flip hit bytes no reader uses, reads
    // back exactly as the original.
    let mut refused = 0;
    let mut most_recovered = 0;
    for k in 1..=9 {
        let mut flipped = bytes.clone();
        let at = 64 + (bytes.len() - 128) * k / 10;
        flipped[at] ^= 1 << (k % 8);
        let copy = dir.join(format!("flipped-{k}.mcap"));
        std::fs::write(&copy, &flipped).unwrap();
        let r = Recording::from_bytes(&flipped, &copy).unwrap();
        let out = rehab(&["replay", copy.to_str().unwrap(), "--verify"]);
        if r.corrupt.is_some() {
            refused += 1;
            most_recovered = most_recovered.max(r.messages);
            assert!(!out.status.success(), "flip {k}: a corrupt file verified");
            assert!(String::from_utf8_lossy(&out.stderr).contains("corrupt"));
        } else {
            assert_eq!(r.states, whole.states, "flip {k}: states changed silently");
            assert_eq!(r.scenes, whole.scenes, "flip {k}: scenes changed silently");
        }
    }
    assert!(refused >= 5, "only {refused} of 9 flips detected");
    // A corrupt chunk is skipped, not the end of the reading: the chunks after it are used.
    assert!(
        most_recovered * 2 > whole.messages,
        "at most {most_recovered} of {} messages recovered around a corrupt chunk",
        whole.messages
    );

    // A recording with no haptic ticks has nothing to verify.
    let mut empty = whole.clone();
    empty.ticks.clear();
    assert!(
        rehab_app::replay::verify(&empty)
            .unwrap_err()
            .contains("no haptic ticks")
    );
    // A scene stamped far past the session's end does not make the replay run on.
    let mut far = whole.clone();
    far.scenes.push((1 << 62, far.scenes[0].1.clone()));
    assert!((far.duration() - whole.duration()).abs() < 1e-9);

    // An existing recording is never overwritten.
    let again = session();
    assert!(!again.status.success(), "overwrote {}", file.display());
    assert_eq!(
        std::fs::read(&file).unwrap(),
        bytes,
        "the first recording changed"
    );

    let foreign = dir.join("foreign.mcap");
    std::fs::write(&foreign, b"this is not a recording").unwrap();
    let out = rehab(&["replay", foreign.to_str().unwrap(), "--verify"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an MCAP file"));
}
