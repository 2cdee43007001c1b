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

use rehab_app::recording::reader::Recording;
use rehab_app::replay::{RenderOptions, render_frames, verify};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A channel may differ by this much (of 255) from the golden image…
const CHANNEL_TOLERANCE: u8 = 12;
/// …and this fraction of the pixels may differ by more (rasterisation at edges), on lavapipe.
const PIXEL_FRACTION_LAVAPIPE: f64 = 0.002;
/// On another adapter (a real GPU) the golden images are only a loose check.
const PIXEL_FRACTION_OTHER: f64 = 0.03;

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
        },
        |_, _| {},
    )
    .unwrap();
    assert!(n >= 3, "{n} frames");
    let adapter = rehab_app::render::OffscreenRenderer::new()
        .unwrap()
        .adapter_name;
    let lavapipe = adapter.contains("llvmpipe");
    let update = std::env::var_os("REHAB_UPDATE_GOLDEN").is_some();
    let allowed = if lavapipe {
        PIXEL_FRACTION_LAVAPIPE
    } else {
        PIXEL_FRACTION_OTHER
    };
    for k in [0, 1, 2] {
        let name = format!("frame_{k:05}.png");
        let got = image::open(out.join(&name)).unwrap().to_rgba8();
        let golden_path = data("golden").join(format!("clock_{name}"));
        if update && lavapipe {
            std::fs::create_dir_all(golden_path.parent().unwrap()).unwrap();
            got.save(&golden_path).unwrap();
            continue;
        }
        let golden = image::open(&golden_path)
            .unwrap_or_else(|e| panic!("{}: {e}", golden_path.display()))
            .to_rgba8();
        assert_eq!(got.dimensions(), golden.dimensions(), "{name}");
        let off = got
            .pixels()
            .zip(golden.pixels())
            .filter(|(a, b)| (0..3).any(|i| a.0[i].abs_diff(b.0[i]) > CHANNEL_TOLERANCE))
            .count();
        let fraction = off as f64 / f64::from(got.width() * got.height());
        assert!(
            fraction <= allowed,
            "{name}: {off} pixels ({:.2} %) differ by more than {CHANNEL_TOLERANCE} from {} on {adapter}",
            fraction * 100.0,
            golden_path.display()
        );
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
    // Several chunks on disk (a chunk is ~1 s of session), then SIGKILL.
    let start = Instant::now();
    loop {
        let len = std::fs::metadata(&file).map_or(0, |m| m.len());
        if len > 400_000 {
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
