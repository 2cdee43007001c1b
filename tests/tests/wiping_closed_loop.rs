//! Wiping the table in closed loop with the virtual patient on the simulated 3D end-effector
//! robot: the patient sweeps the rows of dirty patches, aiming a little below the table top so
//! that it presses (its own stiffness against the table's decides how hard). Pressing firmly it
//! cleans the table; aiming at the surface it presses too lightly and cleans nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::PatientPreset;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::wiping::{WipingConfig, WipingOutcome, WipingTask};
use rehab_tests::ClosedLoopRig;

/// `depth`: how far below the table top the patient aims, m.
fn play(depth: f64) -> (WipingOutcome, Vec<GameEvent>) {
    let config = WipingConfig::default();
    let mut rig = ClosedLoopRig::new("endpoint3d", PatientPreset::Healthy.params(), 11);
    let mut task = WipingTask::new(config.clone()).unwrap();
    let mut hand = rig.settle_at(config.start_position(), 4.0);
    let z = config.hand_height() - depth;
    // Back and forth along each row, past the area's ends, three times, then the next row.
    let half = config.area_size[0] / 2.0 + 0.02;
    let mut waypoints = Vec::new();
    for row in 0..config.patches[1] {
        let y = config.patch_centre(0, row)[1];
        for _ in 0..3 {
            waypoints.push([config.area_centre[0] - half, y, z]);
            waypoints.push([config.area_centre[0] + half, y, z]);
        }
    }
    let mut events = Vec::new();
    let mut next = 0;
    let mut since = 0;
    for tick in 0..200_000 {
        if task.is_done() {
            break;
        }
        if tick == 0 || tick - since > 2500 {
            let Some(w) = waypoints.get(next % waypoints.len()) else {
                break;
            };
            rig.aim(*w, Some(1.5));
            next += 1;
            since = tick;
        }
        let frame = task.step(&hand, &mut events);
        hand = rig.tick(Some(&frame));
    }
    let o = task.outcome().copied().unwrap_or_else(|| {
        panic!(
            "not finished: dirt {:?}, pressing {} N",
            task.dirt(),
            task.pressing_force()
        )
    });
    (o, events)
}

#[test]
fn healthy_patient_pressing_firmly_cleans_the_table() {
    let (o, events) = play(0.012);
    assert!(o.completed, "{o:?}");
    assert!(o.in_band_time > 0.5 * o.wiping_time, "{o:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Score { .. }))
    );
}

#[test]
fn pressing_too_lightly_cleans_nothing_and_is_told_so() {
    let (o, events) = play(0.0);
    assert_eq!(o.cleaned, 0, "{o:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(&e.kind, EventKind::Feedback { cue } if cue == "press_harder")),
        "{o:?}"
    );
}
