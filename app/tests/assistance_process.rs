//! The clock game's assistance through the real device process: `rehab session --headless
//! --device sim:planar` runs the app's haptic thread against an embedded `rehab device` child
//! process over zenoh, so the dead-band assistance reaches the device only on `cmd/assistance`.
//! A severe virtual patient fails reaches of round 1 with (almost) no assistance; the levels
//! adaptation raises a failed direction to level 1 (≥ 1000 N/m), which the device renders, and
//! every reach of round 2 succeeds. The same as `tests/tests/clock_closed_loop.rs`, which runs in
//! one process without the network.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_games::event::EventKind;
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn severe_patient_fails_unassisted_and_the_devices_assistance_helps_in_round_two() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("assistance_process");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("severe.mcap");
    let exercise =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_severe_adaptive.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args([
            "session",
            "--headless",
            "--device",
            "sim:planar",
            "--patient",
            "severe",
        ])
        .arg("--exercise")
        .arg(&exercise)
        .arg("--until-done")
        .arg("--out")
        .arg(&out)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = rehab_app::recording::reader::Recording::read(&out).unwrap();
    let total = r
        .events
        .iter()
        .filter(|(_, e)| matches!(e.kind, EventKind::TargetShown { .. }))
        .count();
    assert!(total >= 32, "two rounds of 16 reaches, saw {total} targets");
    let half = total / 2;
    let timeouts: Vec<usize> = r
        .events
        .iter()
        .filter_map(|(_, e)| match e.kind {
            EventKind::ReachTimedOut { reach } => Some(reach),
            _ => None,
        })
        .collect();
    assert!(
        timeouts.iter().any(|&reach| reach < half),
        "a severe patient should fail reaches of round 1 with 0.1 N/m of assistance"
    );
    let raised = r.events.iter().any(|(_, e)| {
        matches!(&e.kind, EventKind::AssistanceChanged { stiffness, .. } if *stiffness >= 1000.0)
    });
    assert!(raised, "the adaptation never raised the assistance");
    assert_eq!(
        timeouts.iter().filter(|&&reach| reach >= half).count(),
        0,
        "with the device rendering the assistance every reach of round 2 succeeds: {timeouts:?}"
    );
    // The device rendered it: a force along the reach on the recorded device state while assisted.
    let pushed = r
        .states
        .iter()
        .any(|(_, s)| s.rendered_force[0].hypot(s.rendered_force[1]) > 2.0);
    assert!(pushed, "the device state never shows an assisting force");
}
