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
    assert!(frames.join("frame_00000.png").exists());
    assert_contact_sheet_shows_the_frames(&frames);
    // Several renderers at once (frame k by renderer k mod n) write the same frames, bit for
    // bit, as one; a count out of range is refused.
    for n in ["1", "3"] {
        let other = dir.join(format!("frames_{n}"));
        let out = rehab(&[
            "replay",
            file.to_str().unwrap(),
            "--out",
            other.to_str().unwrap(),
            "--fps",
            "2",
            "--size",
            "320x180",
            "--renderers",
            n,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let names = |d: &Path| {
            let mut v: Vec<_> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            v.sort();
            v
        };
        assert_eq!(names(&frames), names(&other), "--renderers {n}");
        for name in names(&frames) {
            assert!(
                std::fs::read(frames.join(&name)).unwrap()
                    == std::fs::read(other.join(&name)).unwrap(),
                "--renderers {n}: {name:?} differs"
            );
        }
    }
    let out = rehab(&[
        "replay",
        file.to_str().unwrap(),
        "--out",
        "x",
        "--renderers",
        "9",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--renderers"));

    // The replayed scene has the force arrow where the robot pushed hardest if it was felt (over
    // 0.3 N; the healthy patient leads, so the assistance may hardly push), as the window had.
    let recording = Recording::read(&file).unwrap();
    let size = |f: &[f64; 6]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    let (t_max, hardest) = recording
        .states
        .iter()
        .filter(|(t, _)| *t > 1_000_000_000)
        .map(|(t, s)| (*t, size(&s.rendered_force)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let scene = rehab_app::replay::ReplayedScenes::new(&recording).at(t_max);
    assert_eq!(
        scene.items.iter().any(|i| i.name == "force"),
        hardest > 0.3,
        "the force arrow at {t_max} ns ({hardest} N)"
    );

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

/// The replay draws the world the window drew: on the wire-driven robot (NeReBot's display, 001
/// §V) the limb with an arrow per wire and the force at the hand, from the recorded profile and
/// states; frames render at either quality through `rehab replay --quality`.
#[test]
fn a_nerebot_session_replays_with_an_arrow_per_wire() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("session_replay_nerebot");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("nerebot.mcap");
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_window_test.toml");
    let out = rehab(&[
        "session",
        "--headless",
        "--device",
        "sim:nerebot",
        "--exercise",
        exercise.to_str().unwrap(),
        "--duration",
        "6",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recording = Recording::read(&file).unwrap();
    let Some(rehab_device::profile::KinematicsProfile::WireDriven { anchors, .. }) =
        recording.profile.as_ref().map(|p| &p.kinematics)
    else {
        panic!(
            "the recording's profile is not wire-driven: {:?}",
            recording.profile
        );
    };
    let mut scenes = rehab_app::replay::ReplayedScenes::new(&recording);
    let mut with_force = 0;
    for second in 1..=5u64 {
        let ns = second * 1_000_000_000;
        let scene = scenes.at(ns);
        let names: Vec<&str> = scene.items.iter().map(|i| i.name.as_str()).collect();
        let wires = names
            .iter()
            .filter(|n| n.starts_with("arm_wire_") && !n.ends_with("_head"))
            .count();
        assert_eq!(wires, anchors.len(), "at {second} s: {names:?}");
        assert!(
            names.iter().any(|n| n.starts_with("arm_upper")),
            "no arm at {second} s: {names:?}"
        );
        // The force arrow where the state then had a force to show (over 0.3 N).
        let state = recording
            .states
            .iter()
            .take_while(|(t, _)| *t <= ns)
            .last()
            .map(|(_, s)| s)
            .unwrap();
        let f = &state.rendered_force;
        let felt = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() > 0.3;
        assert_eq!(names.contains(&"force"), felt, "at {second} s: force {f:?}");
        with_force += usize::from(felt);
    }
    eprintln!("the force arrow drawn at {with_force} of 5 instants");
    for quality in ["full", "fast"] {
        let frames = dir.join(format!("frames_{quality}"));
        let out = rehab(&[
            "replay",
            file.to_str().unwrap(),
            "--out",
            frames.to_str().unwrap(),
            "--fps",
            "1",
            "--size",
            "320x180",
            "--quality",
            quality,
            "--bench",
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.contains(&format!("{quality} quality")),
            "{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(frames.join("frame_00003.png").exists());
    }
    let out = rehab(&[
        "replay",
        file.to_str().unwrap(),
        "--out",
        "x",
        "--quality",
        "ultra",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("ultra"));
}

/// The contact sheet in `frames` is a 4 × 4 grid of quarter-size thumbnails of evenly spaced
/// frames (the first top left, the last at the end), as the frames' files hold them.
fn assert_contact_sheet_shows_the_frames(frames: &Path) {
    let sheet = image::open(frames.join("contact_sheet.png"))
        .unwrap()
        .to_rgba8();
    let total = std::fs::read_dir(frames)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("frame_")
        })
        .count();
    let n = total.min(16);
    assert!(n > 1, "{total} frames");
    let first = image::open(frames.join("frame_00000.png"))
        .unwrap()
        .to_rgba8();
    let (tw, th) = (first.width() / 4, first.height() / 4);
    assert_eq!(sheet.dimensions(), (tw * 4, th * 4));
    let mut tiles = Vec::new();
    for i in [0, n / 2, n - 1] {
        let k = i * (total - 1) / (n - 1);
        let frame = image::open(frames.join(format!("frame_{k:05}.png")))
            .unwrap()
            .to_rgba8();
        let thumbnail = image::imageops::thumbnail(&frame, tw, th);
        let (x, y) = ((i % 4) as u32 * tw, (i / 4) as u32 * th);
        let tile = image::imageops::crop_imm(&sheet, x, y, tw, th).to_image();
        assert!(tile == thumbnail, "tile {i} is not frame {k}");
        tiles.push(tile);
    }
    // A session's frames move: the first and the last differ.
    assert!(tiles.first() != tiles.last(), "the first tile is the last");
}
