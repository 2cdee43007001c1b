//! Tests of the drinking task.

use super::*;
use crate::clock::Side;

/// A kinematic hand that moves at a steady 0.1 m/s to each phase's target.
fn run(config: DrinkingConfig) -> (DrinkingTask, Vec<GameEvent>) {
    run_with(config, |_| {})
}

/// [`run`], calling `each` with the task after every step.
fn run_with(
    config: DrinkingConfig,
    mut each: impl FnMut(&DrinkingTask),
) -> (DrinkingTask, Vec<GameEvent>) {
    let mut task = DrinkingTask::new(config).unwrap();
    let mut hand = HandState {
        position: task.config().rest_position(),
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    let mut events = Vec::new();
    for _ in 0..200_000 {
        if task.is_done() {
            break;
        }
        let target = task.hand_target();
        let d = [
            target[0] - hand.position[0],
            target[1] - hand.position[1],
            target[2] - hand.position[2],
        ];
        let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let speed: f64 = if dist > 1e-4 { 0.1 } else { 0.0 };
        let step = (speed * 0.001).min(dist);
        for i in 0..3 {
            let u = if dist > 0.0 { d[i] / dist } else { 0.0 };
            hand.position[i] += u * step;
            hand.velocity[i] = u * step / 0.001;
        }
        task.step(&hand, &mut events);
        each(&task);
    }
    (task, events)
}

#[test]
fn the_water_moves_with_the_sloshing_model() {
    let mut most_tilt: f64 = 0.0;
    let mut frames = 0;
    run_with(DrinkingConfig::default(), |task| {
        frames += 1;
        if frames % 50 != 0 {
            return;
        }
        let scene = task.scene();
        let surface = scene.items.iter().find(|i| i.name == "liquid_surface");
        if let Some(SceneItem {
            shape: Shape::Cylinder { axis, .. },
            ..
        }) = surface
        {
            most_tilt = most_tilt.max(axis[2].acos());
        }
    });
    // The hand starts and stops at 0.1 m/s: the surface tilts off level, and only a little.
    assert!(most_tilt > 1e-3 && most_tilt < 0.5, "{most_tilt} rad");
}

#[test]
fn a_steady_hand_drinks_without_spilling() {
    let (task, events) = run(DrinkingConfig::default());
    let o = task
        .outcome()
        .cloned()
        .unwrap_or_else(|| panic!("not done: {:?}", task.phase()));
    assert!(o.completed, "{o:?}");
    assert_eq!(o.spills, 0, "{o:?}");
    assert!(o.remaining > 0.999, "{o:?}");
    let phases: Vec<&str> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::PhaseChanged { phase, .. } => Some(phase.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        phases,
        [
            "reach_glass",
            "carry_to_mouth",
            "drink",
            "return_glass",
            "return_to_rest",
            "done"
        ]
    );
    assert_eq!(o.phase_times.len(), 5);
    assert!(o.score > 0.5, "{o:?}");
}

#[test]
fn geometry_follows_the_arm_and_side() {
    let right = DrinkingConfig::default();
    let left = DrinkingConfig {
        arm: ArmGeometry {
            side: Side::Left,
            ..ArmGeometry::default()
        },
        ..DrinkingConfig::default()
    };
    assert!((right.grasp_point()[0] + left.grasp_point()[0]).abs() < 1e-12);
    assert!(
        right.grasp_point()[0] > right.glass_position()[0],
        "grasped from the side"
    );
    let e = DrinkingConfig {
        glass_place: [0.1, 0.6],
        ..DrinkingConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("glass_place") && e.contains("reach"), "{e}");
    let e = DrinkingConfig {
        fill: 1.5,
        ..DrinkingConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("fill = 1.5"), "{e}");
}

#[test]
fn button_grasp_waits_for_the_button() {
    let mut task = DrinkingTask::new(DrinkingConfig {
        grasp_mode: GraspMode::Button,
        ..DrinkingConfig::default()
    })
    .unwrap();
    let hand = HandState {
        position: task.config().grasp_point(),
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    let mut events = Vec::new();
    for _ in 0..3000 {
        task.step(&hand, &mut events);
    }
    assert_eq!(task.phase(), DrinkingPhase::ReachGlass);
    task.set_grasp_input(true);
    task.step(&hand, &mut events);
    assert_eq!(task.phase(), DrinkingPhase::CarryToMouth);
    assert_eq!(task.world().held(), Some(task.glass));
}
