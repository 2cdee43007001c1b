//! Determinism of the haptic world in closed loop: the same game, device and patient with the same
//! seed give bit-identical proxy trajectories and rendered forces; another patient seed does not
//! (so the comparison can fail). Runs the maze (planar world) and the drinking task (3D world
//! with a dynamic, grasped glass).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::PatientPreset;
use rehab_games::clock::HandState;
use rehab_games::drinking::{DrinkingConfig, DrinkingTask};
use rehab_games::event::GameEvent;
use rehab_games::maze::{MazeConfig, MazeGame};
use rehab_physics::HapticFrame;
use rehab_tests::ClosedLoopRig;

/// Bits of every proxy position, velocity, coupling force and device force of a run.
type Trace = Vec<[u64; 12]>;

fn record(frame: &HapticFrame, rig: &ClosedLoopRig, trace: &mut Trace) {
    let mut row = [0_u64; 12];
    for i in 0..3 {
        row[i] = frame.proxy_position[i].to_bits();
        row[3 + i] = frame.proxy_velocity[i].to_bits();
        row[6 + i] = frame.coupling_force_on_proxy[i].to_bits();
        row[9 + i] = rig.sample.rendered_force[i].to_bits();
    }
    trace.push(row);
}

fn maze_run(seed: u64) -> Trace {
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Moderate.params(), seed);
    let mut game = MazeGame::new(MazeConfig {
        guidance_stiffness: 300.0,
        ..MazeConfig::default()
    })
    .unwrap();
    let mut hand: HandState = rig.settle_at(game.start_position(), 3.0);
    // The patient aims at the goal through the walls: contacts all along.
    rig.aim(game.goal_position(), Some(3.0));
    let mut events: Vec<GameEvent> = Vec::new();
    let mut trace = Vec::new();
    for _ in 0..6000 {
        let frame = game.step(&hand, &mut events);
        hand = rig.tick(Some(&frame));
        record(&frame, &rig, &mut trace);
    }
    trace
}

fn drinking_run(seed: u64) -> Trace {
    let mut rig = ClosedLoopRig::new("endpoint3d", PatientPreset::Mild.params(), seed);
    let mut task = DrinkingTask::new(DrinkingConfig::default()).unwrap();
    let mut hand = rig.settle_at(task.config().rest_position(), 3.0);
    let mut events = Vec::new();
    let mut trace = Vec::new();
    let mut phase = None;
    for _ in 0..8000 {
        if phase != Some(task.phase()) {
            phase = Some(task.phase());
            rig.aim(task.hand_target(), Some(2.0));
        }
        let frame = task.step(&hand, &mut events);
        hand = rig.tick(Some(&frame));
        record(&frame, &rig, &mut trace);
    }
    trace
}

fn first_difference(a: &Trace, b: &Trace) -> Option<usize> {
    a.iter().zip(b).position(|(x, y)| x != y)
}

#[test]
fn maze_world_replays_bit_for_bit() {
    let (a, b) = (maze_run(4), maze_run(4));
    assert_eq!(a.len(), b.len());
    assert_eq!(first_difference(&a, &b), None, "same seed diverged");
    assert!(
        first_difference(&a, &maze_run(5)).is_some(),
        "another seed gave the same run"
    );
}

#[test]
fn drinking_world_replays_bit_for_bit() {
    let (a, b) = (drinking_run(8), drinking_run(8));
    assert_eq!(first_difference(&a, &b), None, "same seed diverged");
    assert!(
        first_difference(&a, &drinking_run(9)).is_some(),
        "another seed gave the same run"
    );
}
