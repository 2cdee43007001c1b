//! The one-axis robots' own games through the real processes: `rehab session --headless` on the
//! embedded simulated bedside robot (block and brick breaker, 003 §1.2.2) and wrist robot (gates,
//! 002), played by the healthy virtual patient to their end and recorded; each recording replays
//! bit for bit. A game made for another robot is refused at start with the reason.

#![allow(clippy::unwrap_used, clippy::expect_used)]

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

/// A headless session of `exercise` (a file of `tests/data/` or a shipped preset's name) on the
/// simulated `profile`; (recording, success, output).
fn session(exercise: &str, profile: &str) -> (PathBuf, bool, String) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("robot_games_headless");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{exercise}-{profile}.mcap"));
    let _ = std::fs::remove_file(&file);
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/{exercise}.toml"));
    let exercise = if data.exists() {
        data.display().to_string()
    } else {
        exercise.to_owned()
    };
    let device = format!("sim:{profile}");
    let (ok, out) = rehab(&[
        "session",
        "--headless",
        "--device",
        &device,
        "--patient",
        "healthy",
        "--exercise",
        &exercise,
        "--until-done",
        "--out",
        file.to_str().unwrap(),
    ]);
    (file, ok, out)
}

fn played_to_the_end(exercise: &str, profile: &str, completed: &str) {
    let (file, ok, out) = session(exercise, profile);
    assert!(ok, "{out}");
    assert!(out.contains("finished"), "{out}");
    assert!(out.contains(completed), "{exercise} on {profile}: {out}");
    let (ok, out) = rehab(&["replay", file.to_str().unwrap(), "--verify"]);
    assert!(ok && out.contains("bit for bit"), "{out}");
    assert!(
        !out.contains("scenes not compared"),
        "a new recording's scenes are: {out}"
    );
}

#[test]
fn the_block_is_pushed_to_the_line_on_the_simulated_bedside_robot() {
    played_to_the_end("block_two", "bedside", "movements completed: 2 of 2");
}

#[test]
fn the_bricks_are_broken_with_the_foot_on_the_simulated_bedside_robot() {
    played_to_the_end("bricks_two", "bedside", "movements completed: 2 of 2");
}

#[test]
fn the_boat_is_steered_through_the_gates_on_the_simulated_wrist_robot() {
    played_to_the_end("gates_three", "wrist", "movements completed: 3 of 3");
}

#[test]
fn a_game_for_another_robot_is_refused_at_start_with_the_reason() {
    let (file, ok, out) = session("clock_planar", "bedside");
    assert!(!ok, "{out}");
    assert!(
        out.contains("clock moves axis 1 as a linear axis")
            && out.contains("profile bedside has 1 axes"),
        "{out}"
    );
    assert!(!file.exists(), "nothing recorded: {}", file.display());
    let (_, ok, out) = session("wrist_gates", "bedside");
    assert!(!ok, "{out}");
    assert!(out.contains("gates moves axis 2 as a rotary axis"), "{out}");
}
