//! The sound cues through the real processes: `rehab session --headless` (no audio device here:
//! the silent output) records every cue on `/audio/cues` beside the event that asked for it; a
//! patient's neglected side (`--neglect left`) hears a target there from the left and only there;
//! NeReBot's rhythm (001 §V) beats on the wire-driven robot, louder at the start and the end; and
//! `rehab replay --audio` writes what was played as a WAV track.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::recording::reader::Recording;
use rehab_games::cue::SoundCue;
use rehab_games::event::EventKind;
use std::path::{Path, PathBuf};
use std::process::Command;

fn rehab(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "rehab {args:?}: {text}");
    text
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sound_cues");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    let _ = std::fs::remove_file(&file);
    file
}

/// A headless session of the short planar clock (8 targets out and back) on `device`.
fn clock_session(device: &str, extra: &[&str], name: &str) -> Recording {
    let file = scratch(name);
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_planar_short.toml");
    let mut args = vec![
        "session",
        "--headless",
        "--device",
        device,
        "--exercise",
        exercise.to_str().unwrap(),
        "--until-done",
        "--out",
        file.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = rehab(&args);
    assert!(out.contains("finished"), "{out}");
    Recording::read(&file).unwrap()
}

#[test]
fn every_cue_is_recorded_beside_its_event_and_the_neglected_side_is_heard_from_it() {
    let r = clock_session("sim:planar", &["--neglect", "left"], "neglect_left.mcap");
    let cues_of = |cue: SoundCue| r.cues.iter().filter(move |(_, c)| c.cue == cue);
    let shown: Vec<_> = r
        .events
        .iter()
        .filter_map(|(t, e)| match &e.kind {
            EventKind::TargetShown { direction, .. } => Some((*t, direction.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(shown.len(), 16, "8 targets out and back");
    for (t, direction) in &shown {
        let (_, cue) = cues_of(SoundCue::TargetShown)
            .find(|(ct, _)| ct == t)
            .unwrap_or_else(|| panic!("no cue for target {direction} at {t} ns"));
        // The planar clock's west targets lie left of the centre: heard from the left; the
        // others, and the centre, from the middle.
        let left = matches!(direction.as_str(), "W" | "NW" | "SW");
        assert_eq!(
            cue.pan,
            if left { -1.0 } else { 0.0 },
            "{direction}: {cue:?}"
        );
        assert!(!cue.muted && cue.gain > 0.0, "{cue:?}");
    }
    let reached = r
        .events
        .iter()
        .filter(|(_, e)| matches!(e.kind, EventKind::TargetReached { .. }))
        .count();
    assert_eq!(cues_of(SoundCue::TargetReached).count(), reached);
    assert_eq!(cues_of(SoundCue::SessionDone).count(), 1);
    assert_eq!(
        cues_of(SoundCue::Rhythm).count(),
        0,
        "no rhythm on the planar robot"
    );

    // The replay's sound track: the cues where they were, silence between.
    let wav = scratch("neglect_left.wav");
    let recording = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sound_cues/neglect_left.mcap");
    let out = rehab(&[
        "replay",
        recording.to_str().unwrap(),
        "--audio",
        wav.to_str().unwrap(),
    ]);
    assert!(
        out.contains(&format!("{} sound cues", r.cues.len())),
        "{out}"
    );
    let bytes = std::fs::read(&wav).unwrap();
    assert_eq!(&bytes[..4], b"RIFF");
    // 32-bit float stereo at 44.1 kHz: the samples follow the `data` chunk's id and size.
    let data = bytes.windows(4).position(|w| w == b"data").unwrap() + 8;
    let samples: Vec<f32> = bytes[data..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let at = |ns: u64| (ns as f64 * 1e-9 * 44_100.0) as usize * 2;
    let (first_shown, _) = shown[0];
    let loud = |from: usize| {
        samples[from..from + 4410 * 2]
            .iter()
            .map(|s| s.abs())
            .fold(0.0, f32::max)
    };
    assert!(loud(at(first_shown)) > 0.1, "the first target's cue sounds");
    let (west, _) = shown.iter().find(|(_, d)| d == "W").unwrap();
    let i = at(*west);
    let (l, rgt) = samples[i..i + 4410 * 2]
        .chunks_exact(2)
        .fold((0.0_f32, 0.0_f32), |(l, r), p| {
            (l.max(p[0].abs()), r.max(p[1].abs()))
        });
    // The centre's "reached" cue (from the middle) starts at the same tick: the west target's own
    // cue adds to the left only.
    assert!(
        l > 1.5 * rgt,
        "the west target is heard from the left: {l} {rgt}"
    );
}

/// 001 §V: "a repetitive sound signal ... sound level was increased to indicate the start and
/// the end of the exercise", on the wire-driven robot.
#[test]
fn nerebots_rhythm_beats_each_second_louder_at_the_start_and_the_end() {
    let r = clock_session("sim:nerebot", &[], "nerebot_rhythm.mcap");
    let beats: Vec<_> = r
        .cues
        .iter()
        .filter(|(_, c)| c.cue == SoundCue::Rhythm)
        .collect();
    assert!(beats.len() > 20, "{} beats", beats.len());
    for pair in beats.windows(2) {
        let gap = (pair[1].0 - pair[0].0) as f64 * 1e-9;
        assert!((gap - 1.0).abs() < 0.01, "beats {gap} s apart");
    }
    let levels: Vec<f32> = beats.iter().map(|(_, c)| c.level).collect();
    assert!(levels[..3].iter().all(|l| *l == 1.0), "{levels:?}");
    assert!(levels[3] < 0.5, "quieter after the start: {levels:?}");
    assert_eq!(
        *levels.last().unwrap(),
        1.0,
        "louder at the end: {levels:?}"
    );
    let last_reach_started = r
        .events
        .iter()
        .filter(|(_, e)| matches!(e.kind, EventKind::TargetShown { .. }))
        .map(|(t, _)| *t)
        .max()
        .unwrap();
    assert!(
        beats
            .iter()
            .filter(|(t, _)| *t > last_reach_started)
            .all(|(_, c)| c.level == 1.0),
        "the last repetition is accented"
    );
}
