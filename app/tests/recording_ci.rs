//! Recordings in CI:
//! - a committed clock-game recording replays to frames that match the golden images in
//!   `tests/golden/` (rendered on lavapipe's Vulkan; per-pixel tolerance below) and verifies bit
//!   for bit;
//! - the standard Python MCAP reader (pip `mcap` + `mcap-ros2-support`, no code of ours) decodes
//!   every message of it;
//! - a headless session killed with SIGKILL mid-way leaves a file that the replay, the analysis
//!   and the Python reader open up to the last complete chunk.
//!
//! `REHAB_UPDATE_GOLDEN=1 cargo test -p rehab-app --test recording_ci` rewrites the golden images
//! (on lavapipe only).

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::disallowed_methods)] // Tests time their waits for a child process.

#[path = "support/golden.rs"]
mod golden;

use golden::assert_matches_golden;
use rehab_app::recording::reader::Recording;
use rehab_app::render::RenderQuality;
use rehab_app::replay::{RenderOptions, render_frames, verify};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// This fraction of the pixels may differ from the golden image by more than the tolerance
/// (rasterisation at edges), on lavapipe.
const PIXEL_FRACTION_LAVAPIPE: f64 = 0.002;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn committed_recording_matches_the_golden_frames_and_verifies() {
    let file = data("data/clock_golden.mcap");
    let recording = Recording::read(&file).unwrap();
    assert!(recording.truncated.is_none());
    let v = verify(&recording).unwrap();
    assert_eq!(v.divergence, None);
    // Recorded before the scene version (materials, palette, effects): its haptics are compared,
    // its scenes are not, and the verification says so.
    assert!(
        v.ticks > 2000 && v.assistances > 0 && v.proxies == 0,
        "{v:?}"
    );
    assert_eq!(v.scenes, 0, "{v:?}");
    assert!(
        v.scenes_not_compared
            .as_deref()
            .is_some_and(|w| w.contains("scene version 1")),
        "{v:?}"
    );

    let out = scratch("golden_frames");
    let n = render_frames(
        &recording,
        &out,
        &RenderOptions {
            fps: 1.0,
            size: [320, 180],
            from: 0.0,
            to: None,
            view: None,
            quality: RenderQuality::Full,
            renderers: None,
        },
        |_, _| {},
    )
    .unwrap();
    assert!(n >= 3, "{n} frames");
    let adapter = rehab_app::render::OffscreenRenderer::with_quality(RenderQuality::Full)
        .unwrap()
        .adapter_name;
    for k in [0, 1, 2] {
        let name = format!("frame_{k:05}.png");
        let got = image::open(out.join(&name)).unwrap().to_rgba8();
        let golden_path = data("golden").join(format!("clock_{name}"));
        assert_matches_golden(&got, &golden_path, &adapter, PIXEL_FRACTION_LAVAPIPE);
    }
}

/// The venv `scripts/test` makes; without it (a plain `cargo test`) the Python checks are skipped
/// with a note, since a clinic's PC need not have PyPI.
fn python() -> Option<PathBuf> {
    let p = std::env::var_os("REHAB_PYTHON").map(PathBuf::from);
    if p.is_none() {
        eprintln!(
            "REHAB_PYTHON is not set: skipping the Python MCAP reader check (scripts/test sets it)"
        );
    }
    p
}

fn check_with_python(python: &Path, file: &Path, truncated: bool) -> String {
    let mut cmd = Command::new(python);
    cmd.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/check_mcap.py"))
        .arg(file);
    if truncated {
        cmd.arg("--truncated");
    }
    let out = cmd.output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn the_standard_python_reader_decodes_every_channel() {
    let Some(python) = python() else { return };
    let file = data("data/clock_golden.mcap");
    let stdout = check_with_python(&python, &file, false);
    let recording = Recording::read(&file).unwrap();
    for topic in [
        "/device/state",
        "/device/assistance",
        "/haptic/tick",
        "/haptic/command",
        "/game/events",
        "/game/scene",
        "/session/header",
        "/session/exercise",
        "/session/profile",
        "/session/patient",
        "/recorder/stats",
    ] {
        assert!(stdout.contains(&format!("{topic}: ")), "{topic}:\n{stdout}");
    }
    assert!(
        stdout.contains(&format!("total: {} messages decoded", recording.messages)),
        "{stdout}"
    );
}

#[test]
fn a_session_killed_mid_way_is_readable_up_to_its_last_chunk() {
    let dir = scratch("killed_session");
    let file = dir.join("killed.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args([
            "session",
            "--headless",
            "--device",
            "sim:planar",
            "--patient",
            "healthy",
            "--exercise",
            "clock_planar",
            "--duration",
            "120",
            "--out",
        ])
        .arg(&file)
        .env("RUST_LOG", "warn")
        .spawn()
        .unwrap();
    // Several chunks on disk (a chunk of 256 KiB is under a second of session with the arm's
    // channels), then SIGKILL.
    let start = Instant::now();
    loop {
        let len = std::fs::metadata(&file).map_or(0, |m| m.len());
        if len > 900_000 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "the session wrote only {len} bytes in 90 s"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the session ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();

    let recording = Recording::read(&file).unwrap();
    let cut = recording.truncated.clone().expect("the cut is reported");
    assert!(cut.contains("ends early"), "{cut}");
    assert!(
        recording.ticks.len() > 1000,
        "{} ticks",
        recording.ticks.len()
    );
    let v = verify(&recording).unwrap();
    assert_eq!(v.divergence, None);
    // 1000 ticks or more, at 60 scenes a second of haptic time: about 60 scenes up to the cut.
    assert!(v.scenes >= 50 && v.assistances > 0, "{v:?}");

    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .arg("analyze")
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stderr.contains("ends early"), "{stderr}");
    assert!(stdout.contains("means of the outward reaches"), "{stdout}");

    if let Some(python) = python() {
        let stdout = check_with_python(&python, &file, true);
        assert!(stdout.contains("/device/state: "), "{stdout}");
    }
}
