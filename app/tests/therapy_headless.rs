//! Issue 8: an isometric and an isokinetic exercise run headless with the virtual patient on the
//! embedded simulated device (its own process, over zenoh), recorded; each recording verifies bit
//! for bit, and what the device measured shows the exercise: the handle held while the patient
//! pushes to the target force (isometric), the handle moving at the set speed (isokinetic).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::recording::reader::Recording;
use rehab_games::event::EventKind;
use std::path::{Path, PathBuf};
use std::process::Command;

fn rehab(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    (
        out.status.success(),
        format!(
            "{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

/// A headless session of `tests/data/{name}.toml` on the simulated planar robot, recorded to
/// `{name}.mcap` (removed first: a recording is never overwritten); (file, success, output).
fn session(name: &str) -> (PathBuf, bool, String) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("therapy_headless");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.mcap"));
    let _ = std::fs::remove_file(&file);
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/{name}.toml"));
    let (ok, out) = rehab(&[
        "session",
        "--headless",
        "--device",
        "sim:planar",
        "--patient",
        "healthy",
        "--exercise",
        exercise.to_str().unwrap(),
        "--until-done",
        "--out",
        file.to_str().unwrap(),
    ]);
    (file, ok, out)
}

fn run(name: &str) -> (PathBuf, Recording) {
    let (file, ok, out) = session(name);
    assert!(ok, "{out}");
    assert!(out.contains("movements completed: 2 of 2"), "{out}");
    let (ok, out) = rehab(&["replay", file.to_str().unwrap(), "--verify"]);
    assert!(ok && out.contains("bit for bit"), "{out}");
    let recording = Recording::read(&file).unwrap();
    (file, recording)
}

/// Log-time windows (ns) between the phase changes into `start` and the next phase change.
fn windows(recording: &Recording, start: &str) -> Vec<(u64, u64)> {
    let mut out = Vec::new();
    let mut open = None;
    for (t, e) in &recording.events {
        if let EventKind::PhaseChanged { phase, .. } = &e.kind {
            if let Some(s) = open.take() {
                out.push((s, *t));
            }
            if phase == start {
                open = Some(*t);
            }
        }
    }
    out
}

/// Log time of the first outward stroke.
fn strokes_start(recording: &Recording) -> u64 {
    windows(recording, "out").first().map_or(u64::MAX, |w| w.0)
}

#[test]
fn isometric_exercise_headless() {
    let (_, recording) = run("isometric_short");
    let contractions = windows(&recording, "contract");
    assert_eq!(contractions.len(), 2, "{:?}", recording.events);
    for (a, b) in contractions {
        let states: Vec<_> = recording
            .states
            .iter()
            .filter(|(t, _)| (a..b).contains(t))
            .map(|(_, s)| s)
            .collect();
        assert!(states.len() > 1000, "{} states", states.len());
        let first = states[0].position;
        let moved = states
            .iter()
            .map(|s| {
                ((s.position[0] - first[0]).powi(2) + (s.position[1] - first[1]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        let peak = states
            .iter()
            .map(|s| s.measured_force[1])
            .fold(f64::MIN, f64::max);
        assert!(peak >= 4.0, "peak force {peak} N");
        assert!(moved < 0.008, "the handle moved {moved} m");
    }
}

#[test]
fn isokinetic_exercise_headless() {
    let (_, recording) = run("isokinetic_short");
    let strokes = windows(&recording, "out");
    assert!(!strokes.is_empty());
    let mut speeds = Vec::new();
    for (a, b) in strokes {
        // The middle half of each outward stroke: steady motion.
        let (a, b) = (a + (b - a) / 4, b - (b - a) / 4);
        speeds.extend(
            recording
                .states
                .iter()
                .filter(|(t, _)| (a..b).contains(t))
                .map(|(_, s)| s.velocity[1]),
        );
    }
    assert!(speeds.len() > 500, "{} samples", speeds.len());
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    assert!(
        (mean - 0.04).abs() < 0.01,
        "mean speed {mean} m/s, set 0.04 m/s"
    );
    // From the first stroke on (after the get-ready time, the device armed) the handle stays on
    // its 6 cm line, within the holding's compliance (the patient's 9 N against the coupling in
    // series with K_d: about 5 mm), never running ahead of the ramp.
    let first = strokes_start(&recording);
    let start = recording
        .states
        .iter()
        .find(|(t, _)| *t >= first)
        .map(|(_, s)| s.position[1])
        .unwrap();
    let (lo, hi) = recording
        .states
        .iter()
        .filter(|(t, _)| *t >= first)
        .map(|(_, s)| s.position[1] - start)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    assert!(
        lo > -0.012 && hi < 0.06 + 0.012,
        "the handle went from {lo} to {hi} m along a 0.06 m line"
    );
}

#[test]
fn a_session_plan_runs_its_cycles_with_a_rest_between() {
    let (_, recording) = run("plan_short");
    let started: Vec<&str> = recording
        .events
        .iter()
        .filter_map(|(_, e)| match &e.kind {
            EventKind::CycleStarted { game, .. } => Some(game.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(started, ["isometric", "isokinetic"]);
    let ended: Vec<(u64, usize, usize, bool)> = recording
        .events
        .iter()
        .filter_map(|(t, e)| match &e.kind {
            EventKind::CycleEnded {
                done,
                total,
                finished,
                ..
            } => Some((*t, *done, *total, *finished)),
            _ => None,
        })
        .collect();
    assert_eq!(ended.len(), 2, "{:?}", recording.events);
    assert!(
        ended.iter().all(|&(_, d, t, f)| d == 2 && t == 2 && f),
        "{ended:?}"
    );
    // The rest between the cycles lasted the plan's 2 s.
    let second_start = recording
        .events
        .iter()
        .filter(|(_, e)| matches!(e.kind, EventKind::CycleStarted { .. }))
        .nth(1)
        .map(|(t, _)| *t)
        .unwrap();
    let rest = (second_start - ended[0].0) as f64 * 1e-9;
    assert!((rest - 2.0).abs() < 0.05, "rest {rest} s");
}

/// A headless session of a registered patient is written to the records (as the window's are),
/// and the period report of the command line reads it.
#[test]
fn a_registered_patients_headless_session_goes_into_the_records_and_the_report() {
    use rehab_app::clinic::records::therapy::SessionStatus;
    use rehab_app::clinic::records::{Patient, Records};
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("therapy_records");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    {
        let mut r = Records::open(&Records::default_path(&dir)).unwrap();
        r.add_patient(&Patient {
            pseudonym: "H-1".into(),
            affected_side: "left".into(),
            neglect_side: None,
            language: None,
            upper_arm_m: 0.32,
            forearm_m: 0.26,
            hand_m: 0.19,
            stroke_date: None,
            admission_date: None,
            study_group: None,
        })
        .unwrap();
    }
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/isometric_short.toml");
    let (ok, out) = rehab(&[
        "session",
        "--headless",
        "--device",
        "sim:planar",
        "--patient",
        "healthy",
        "--exercise",
        exercise.to_str().unwrap(),
        "--until-done",
        "--patient-id",
        "H-1",
        "--data-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(
        ok && out.contains("written to the records of patient H-1"),
        "{out}"
    );
    let r = Records::open(&Records::default_path(&dir)).unwrap();
    let sessions = r.sessions("H-1", None, None).unwrap();
    assert_eq!(sessions.len(), 1);
    let s = &sessions[0];
    assert_eq!(s.status, SessionStatus::Completed);
    assert_eq!(
        (s.game.as_str(), s.cycles_done, s.cycles_planned),
        ("isometric", 1, 1)
    );
    assert!(s.active_seconds > 5.0, "{}", s.active_seconds);
    assert!(Path::new(s.recording.as_deref().unwrap()).exists());
    // The arm was reconstructed with the patient's own limbs: the upper arm as recorded, the
    // forearm to the middle of the hand (0.26 + 0.19 / 2 m); the replay and analysis read it.
    let recording = Recording::read(Path::new(s.recording.as_deref().unwrap())).unwrap();
    let arm = recording.arm.clone().expect("no /session/arm");
    assert_eq!(arm.upper_arm_length, 0.32);
    assert!((arm.forearm_length - 0.355).abs() < 1e-12, "{arm:?}");
    assert_eq!(recording.arm_geometry(), arm);
    assert!(!recording.arm_joints.is_empty());
    let report = dir.join("report");
    let (ok, out) = rehab(&[
        "report",
        "--patient",
        "H-1",
        "--data-dir",
        dir.to_str().unwrap(),
        "--out",
        report.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(
        html.contains("isometric") && html.contains("Measurements of the exercise"),
        "{html}"
    );
}

#[test]
fn an_exercise_past_the_devices_force_stop_is_refused_at_start() {
    let (file, ok, out) = session("isometric_too_strong");
    assert!(!ok, "{out}");
    assert!(
        out.contains("isometric.target_force = 100") && out.contains("15 N"),
        "{out}"
    );
    assert!(
        !file.exists(),
        "nothing is recorded for a session that never started"
    );
}
