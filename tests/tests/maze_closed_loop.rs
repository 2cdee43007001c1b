//! The maze in closed loop with the virtual patient on the simulated planar robot (one process, no
//! zenoh): the game's haptic world sends its proxy and wall planes to the device's control loop,
//! which renders coupling and walls from its own fresh position; the patient aims at the cells of
//! the way out one after the other (as a person reading the maze would).
//!
//! Tolerance: the proxy never penetrates a wall by more than 0.5 mm (rapier's contact slop is
//! 0.05 mm at our length unit), and the true hand (behind the coupling) stays within what the
//! wall's stiffness and the patient's strength allow.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::PatientPreset;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::maze::{MazeConfig, MazeGame};
use rehab_tests::ClosedLoopRig;

const PENETRATION_TOLERANCE: f64 = 5e-4;

fn bring_hand_to(rig: &mut ClosedLoopRig, target: [f64; 3]) {
    // The game takes its proxy to the hand if the hand is inside the start cell's free square.
    let h = rig.settle_at(target, 5.0);
    assert!(
        (h.position[0] - target[0]).abs() < 0.009 && (h.position[1] - target[1]).abs() < 0.009,
        "the patient did not reach the start: {h:?}"
    );
}

fn play(preset: PatientPreset, config: MazeConfig) -> (MazeGame, Vec<GameEvent>, f64) {
    let mut rig = ClosedLoopRig::new("planar", preset.params(), 5);
    let mut game = MazeGame::new(config).unwrap();
    bring_hand_to(&mut rig, game.start_position());
    let path = game.maze().solution_path();
    let mut waypoint = 1;
    let mut events = Vec::new();
    let mut hand = rig.hand();
    let mut worst_clearance = f64::INFINITY;
    if let Some(w) = path.get(waypoint) {
        rig.aim([w[0], w[1], 0.0], Some(1.0));
    }
    for _ in 0..600_000 {
        if game.is_done() {
            break;
        }
        let frame = game.step(&hand, &mut events);
        if let Some(c) = game.world().proxy_clearance(0.01) {
            worst_clearance = worst_clearance.min(c);
        }
        hand = rig.tick(Some(&frame));
        // The patient aims at the cell after the one the proxy is in, along the way out.
        let p = frame.proxy_position;
        let here = game.maze().cell_at([p[0], p[1]]);
        if let Some(i) = game.maze().solution().iter().position(|&c| c == here)
            && i + 1 != waypoint
            && let Some(next) = path.get(i + 1)
        {
            waypoint = i + 1;
            rig.aim([next[0], next[1], 0.0], Some(1.0));
        }
    }
    (game, events, worst_clearance)
}

#[test]
fn healthy_patient_solves_the_maze_without_entering_a_wall() {
    let (game, events, clearance) = play(PatientPreset::Healthy, MazeConfig::default());
    let o = game.outcome().copied().expect("the maze did not finish");
    assert!(o.solved, "{o:?}");
    assert!(
        o.max_penetration < PENETRATION_TOLERANCE && clearance > -PENETRATION_TOLERANCE,
        "penetration {} m, clearance {clearance} m",
        o.max_penetration
    );
    assert!(o.score > 0.5, "{o:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Score { .. }))
    );
}

#[test]
fn moderate_patient_with_guidance_solves_it_and_never_passes_a_wall() {
    // Unguided, the moderate patient (weak, tremor, passive stiffness toward rest) stalls short
    // of the far cells; the assist-as-needed guidance takes over where it stalls.
    let (game, _, clearance) = play(
        PatientPreset::Moderate,
        MazeConfig {
            guidance_stiffness: 300.0,
            ..MazeConfig::default()
        },
    );
    let o = game.outcome().copied().expect("the maze did not finish");
    assert!(o.solved && o.guided_time > 0.0, "{o:?}");
    assert!(
        clearance > -PENETRATION_TOLERANCE,
        "clearance {clearance} m"
    );
    assert!(o.max_penetration < PENETRATION_TOLERANCE, "{o:?}");
}
