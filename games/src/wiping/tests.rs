//! Tests of the module beside.

use super::*;

/// A kinematic hand sweeping the rows, `depth` below the table top.
fn sweep(depth: f64) -> (WipingTask, Vec<GameEvent>) {
    let config = WipingConfig::default();
    let mut task = WipingTask::new(config.clone()).unwrap();
    let z = config.hand_height() - depth;
    let mut hand = HandState {
        position: [config.start_position()[0], config.start_position()[1], z],
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    let mut events = Vec::new();
    let speed = 0.1;
    let mut t = 0.0;
    while !task.is_done() && t < 130.0 {
        // A serpentine over the rows: x sweeps ±0.14 about the centre, y steps through rows.
        let phase = (t * speed / 0.28) % 2.0;
        let x = config.area_centre[0] - 0.14 + 0.28 * if phase < 1.0 { phase } else { 2.0 - phase };
        let row = ((t * speed / 0.28) / 2.0).floor() as u32 % config.patches[1];
        let row_y = config.patch_centre(0, row)[1];
        let y = hand.position[1] + (row_y - hand.position[1]).clamp(-speed * 0.001, speed * 0.001);
        hand.velocity = [
            (x - hand.position[0]) / 0.001,
            (y - hand.position[1]) / 0.001,
            0.0,
        ];
        hand.position = [x, y, z];
        task.step(&hand, &mut events);
        t += 0.001;
    }
    (task, events)
}

#[test]
fn firm_wiping_cleans_every_patch() {
    // 2 mm below the surface: ≈ (1000 + 3000) N/m × 2 mm = 8 N, inside the band.
    let (task, events) = sweep(0.002);
    let o = task
        .outcome()
        .copied()
        .unwrap_or_else(|| panic!("not done"));
    assert!(o.completed && o.cleaned == 8, "{o:?}");
    assert!(o.in_band_time / o.wiping_time > 0.9, "{o:?}");
    assert_eq!(
        events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::TargetReached { .. }))
            .count(),
        8
    );
}

#[test]
fn skimming_cleans_nothing_and_pressing_too_hard_is_flagged() {
    // Touching the table (within the contact margin) with next to no force.
    let (task, events) = sweep(-0.0005);
    let o = task
        .outcome()
        .copied()
        .unwrap_or_else(|| panic!("not done"));
    assert!(!o.completed && o.cleaned == 0, "{o:?}");
    let (task, events_hard) = sweep(0.006);
    let o = task
        .outcome()
        .copied()
        .unwrap_or_else(|| panic!("not done"));
    assert!(o.cleaned == 0 && o.too_hard_time > 10.0, "{o:?}");
    assert!(
        events_hard
            .iter()
            .any(|e| matches!(&e.kind, EventKind::Feedback { cue } if cue == "press_lighter"))
    );
    assert!(
        events
            .iter()
            .any(|e| matches!(&e.kind, EventKind::Feedback { cue } if cue == "press_harder"))
    );
}

#[test]
fn bad_force_band_is_refused() {
    let e = WipingConfig {
        force_band: [8.0, 3.0],
        ..WipingConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("force_band"), "{e}");
}
