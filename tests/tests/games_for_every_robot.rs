//! The games made for one-axis robots, played in closed loop by the healthy virtual patient on the
//! simulated robot they were made for: pushing a block and the brick breaker on the bedside robot
//! (003 §1.2.2), steering through gates on the wrist robot (002). The loop is the app's haptic
//! thread's: each tick the game steps on the measured hand, its frame goes to the device as the
//! proxy command, and its aim (when it moves by more than a millimetre) to the virtual patient with
//! a 1.5 s movement time. The rig panics if the device's safety layer trips (a speed or force
//! stop), so a game that asks the patient to move faster than the robot allows fails here.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::PatientPreset;
use rehab_games::activity::Activity;
use rehab_games::block::BlockConfig;
use rehab_games::bricks::BricksConfig;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::game::Game;
use rehab_games::gates::GatesConfig;
use rehab_tests::ClosedLoopRig;

/// Plays `activity` on `profile` until it is over (at most `seconds`); returns the game, its
/// events and the largest speed the hand reached on axis `axis`.
fn play(
    activity: &Activity,
    profile: &str,
    seconds: f64,
    axis: usize,
) -> (Box<dyn Game>, Vec<GameEvent>, f64) {
    let mut game = activity.start().unwrap();
    let mut rig = ClosedLoopRig::new(profile, PatientPreset::Healthy.params(), 5);
    let mut hand = rig.hand();
    let mut events = Vec::new();
    let mut last_aim: Option<[f64; 3]> = None;
    let mut peak_speed: f64 = 0.0;
    for _ in 0..(seconds * 1000.0) as usize {
        if game.is_done() {
            break;
        }
        let out = game.step(&hand, &mut events);
        if let Some(aim) = game.patient_aim(&hand, 0.0) {
            let moved = last_aim
                .is_none_or(|l| (0..3).map(|i| (aim[i] - l[i]).powi(2)).sum::<f64>().sqrt() > 1e-3);
            if moved {
                last_aim = Some(aim);
                rig.aim(aim, Some(1.5));
            }
        }
        hand = rig.tick(out.frame.as_ref());
        peak_speed = peak_speed.max(hand.velocity[axis].abs());
    }
    (game, events, peak_speed)
}

fn completed(events: &[GameEvent]) -> (usize, usize) {
    events
        .iter()
        .find_map(|e| match e.kind {
            EventKind::Completed { reached, total } => Some((reached, total)),
            _ => None,
        })
        .expect("the game completed")
}

#[test]
fn a_healthy_patient_pushes_the_block_to_the_line_on_the_bedside_robot() {
    let (game, events, peak) = play(
        &Activity::Block(BlockConfig::default()),
        "bedside",
        120.0,
        0,
    );
    assert!(game.is_done());
    let (reached, total) = completed(&events);
    assert_eq!(total, 5);
    assert!(reached >= 4, "{reached} of {total} pushes on the line");
    assert!(
        events
            .iter()
            .any(|e| matches!(&e.kind, EventKind::Collision { object } if object == "block")),
        "the foot touched the block"
    );
    assert!(peak < 0.23, "within the bedside speed stop: {peak} m/s");
}

#[test]
fn a_healthy_patient_clears_the_bricks_with_the_foot_on_the_bedside_robot() {
    let (game, events, peak) = play(
        &Activity::Bricks(BricksConfig::default()),
        "bedside",
        180.0,
        0,
    );
    assert!(game.is_done());
    let (reached, total) = completed(&events);
    assert_eq!((reached, total), (8, 8), "all bricks broken");
    assert!(peak < 0.23, "within the bedside speed stop: {peak} m/s");
}

#[test]
fn a_healthy_patient_steers_through_the_gates_on_the_wrist_robot() {
    let (game, events, _) = play(&Activity::Gates(GatesConfig::default()), "wrist", 60.0, 2);
    assert!(game.is_done());
    let (passed, total) = completed(&events);
    assert_eq!(total, 10);
    assert!(passed >= 8, "{passed} of {total} gates");
}
