//! Tests of the module beside.

use super::*;

fn config() -> PathExerciseConfig {
    PathExerciseConfig {
        via_points: vec![[0.0, 0.0, 0.0], [0.05, 0.05, 0.0], [0.0, 0.1, 0.0]],
        repetitions: 2,
        series: 2,
        rest_time: 0.1,
        break_time: 0.5,
        range_increase: 0.2,
        mode: PathMode::ActiveAssisted,
        ..PathExerciseConfig::default()
    }
}

#[test]
fn series_repetitions_and_modes_follow_the_plan() {
    let mut ex = PathExercise::new(config()).unwrap();
    let mut events = Vec::new();
    let mut modes = Vec::new();
    let mut farthest: f64 = 0.0;
    let mut t = 0.0;
    while !ex.is_done() && t < 200.0 {
        // A hand that follows the reference exactly.
        let (p, v, _) = ex.reference();
        let hand = HandState {
            position: p,
            velocity: v,
            force: [0.0; 3],
        };
        ex.step(&hand, &mut events);
        farthest = farthest.max(p[1]);
        t += 0.001;
    }
    assert!(ex.is_done());
    for e in &events {
        if let EventKind::TargetShown { direction, .. } = &e.kind {
            modes.push(direction.clone());
        }
    }
    assert_eq!(
        modes,
        ["passive", "active_assisted", "passive", "active_assisted"]
    );
    // The second series reaches 20 % farther.
    assert!((farthest - 0.12).abs() < 1e-3, "{farthest}");
    assert!(events.iter().any(|e| matches!(
        e.kind,
        EventKind::Completed {
            reached: 4,
            total: 4
        }
    )));
}

#[test]
fn repeated_points_and_fast_speeds_are_refused_by_name() {
    let e = PathExercise::new(PathExerciseConfig {
        via_points: vec![[0.0; 3], [0.0; 3]],
        ..PathExerciseConfig::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "via_points", "{e}");
    let e = PathExercise::new(PathExerciseConfig {
        speed: 0.2,
        ..PathExerciseConfig::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "speed", "{e}");
}
