//! The exercise types and teach-and-replay in closed loop with the virtual patient on the
//! simulated planar robot (one process, no zenoh): the exercise's hybrid impedance law sends its
//! setpoint as the proxy; the device's coupling tracks it from its own fresh position.
//!
//! - Isometric: the patient pushes against the held handle; it moves less than 5 mm while the
//!   patient's force reaches the target.
//! - Isokinetic: while the handle moves its speed along the line is the set speed (±20 %, the law's
//!   and the device's transients at the ramp's starts and stops aside).
//! - Teach and replay: the patient's arm is moved to three via points, which are
//!   marked; the path is replayed passively with a passive (no effort) patient, and the hand stays
//!   within the exercise's tracking tolerance of the spline (10 mm) and passes each via point.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::PatientPreset;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::therapy::{
    IsokineticConfig, IsokineticExercise, IsokineticPhase, IsometricConfig, IsometricExercise,
    IsometricPhase, PathExercise, PathExerciseConfig, PathMode, TeachConfig, TeachSession,
};
use rehab_tests::ClosedLoopRig;

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn isometric_holds_the_handle_while_the_patient_pushes() {
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Healthy.params(), 11);
    let mut hand = rig.settle_at([0.0, 0.0, 0.0], 2.0);
    let mut ex = IsometricExercise::new(IsometricConfig {
        repetitions: 2,
        hold_time: 2.0,
        rest_time: 1.0,
        ..IsometricConfig::default()
    })
    .unwrap();
    let mut events: Vec<GameEvent> = Vec::new();
    let mut aim = None;
    let mut max_displacement: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for _ in 0..60_000 {
        if ex.is_done() {
            break;
        }
        let frame = ex.step(&hand, &mut events);
        let a = ex.patient_aim();
        if aim != Some(a) {
            aim = Some(a);
            rig.aim(a, Some(0.5));
        }
        hand = rig.tick(Some(&frame));
        if ex.phase() == IsometricPhase::Contract {
            max_displacement = max_displacement.max(distance(hand.position, ex.anchor()));
            peak = peak.max(ex.force());
        }
    }
    eprintln!("isometric: peak {peak:.2} N, handle moved at most {max_displacement:.5} m");
    assert!(ex.is_done(), "not finished");
    assert_eq!(ex.held_repetitions(), 2, "{events:?}");
    assert!(peak >= 5.0, "peak force {peak} N");
    assert!(
        max_displacement < 5e-3,
        "the handle moved {max_displacement} m during contractions"
    );
}

#[test]
fn isokinetic_moves_at_the_set_speed_only_while_pushed() {
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Healthy.params(), 12);
    let mut hand = rig.settle_at([0.0, 0.0, 0.0], 2.0);
    let config = IsokineticConfig {
        repetitions: 2,
        distance: 0.08,
        speed: 0.04,
        rest_time: 1.0,
        ..IsokineticConfig::default()
    };
    let mut ex = IsokineticExercise::new(config).unwrap();
    let mut events: Vec<GameEvent> = Vec::new();
    let mut aim = None;
    let mut speeds = Vec::new();
    let mut moving_for = 0u32;
    for _ in 0..60_000 {
        if ex.is_done() {
            break;
        }
        let frame = ex.step(&hand, &mut events);
        let a = ex.patient_aim();
        if aim != Some(a) {
            aim = Some(a);
            rig.aim(a, Some(0.8));
        }
        hand = rig.tick(Some(&frame));
        // Steady motion: 0.3 s after the ramp started moving, on the way out.
        if ex.phase() == IsokineticPhase::Out && ex.ramp().1 > 0.0 {
            moving_for += 1;
            if moving_for > 300 && ex.ramp().0 < config.distance - 0.005 {
                speeds.push(hand.velocity[1]);
            }
        } else {
            moving_for = 0;
        }
    }
    assert!(ex.is_done(), "not finished");
    assert_eq!(ex.completed(), 2, "{events:?}");
    assert!(speeds.len() > 500, "{} steady samples", speeds.len());
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    eprintln!(
        "isokinetic: mean steady speed {mean:.4} m/s over {} samples",
        speeds.len()
    );
    assert!(
        (mean - config.speed).abs() < 0.2 * config.speed,
        "mean speed {mean} m/s for {} m/s",
        config.speed
    );
}

/// Teaching on `rig`: the virtual patient's arm is moved to each place for `ticks` ticks (as a
/// therapist would take the limb there) and a via point is marked once it is there; the marked
/// points must lie within 1 cm of the places.
fn teach_by_moving_the_arm(
    rig: &mut ClosedLoopRig,
    config: TeachConfig,
    places: &[[f64; 3]],
    ticks: usize,
    events: &mut Vec<GameEvent>,
) -> Vec<[f64; 3]> {
    let mut teach = TeachSession::new(config).unwrap();
    for place in places {
        rig.aim(*place, Some(1.0));
        for _ in 0..ticks {
            let hand = rig.tick(None);
            teach.step(&hand, events);
        }
        teach.mark(events).unwrap();
    }
    teach.finish(events).unwrap();
    let points = teach.points().to_vec();
    assert_eq!(points.len(), places.len());
    for (p, place) in points.iter().zip(places) {
        assert!(distance(*p, *place) < 0.01, "marked {p:?} for {place:?}");
    }
    points
}

/// Replays `config` on `rig` to its end (at most `ticks`), calling `each_tick` after every tick;
/// returns the exercise and the hand's closest approach to each via point.
fn replay(
    rig: &mut ClosedLoopRig,
    config: PathExerciseConfig,
    ticks: usize,
    events: &mut Vec<GameEvent>,
    mut each_tick: impl FnMut(&ClosedLoopRig),
) -> (PathExercise, Vec<f64>) {
    let points = config.via_points.clone();
    let mut hand = rig.hand();
    let mut ex = PathExercise::new(config).unwrap();
    let mut closest = vec![f64::INFINITY; points.len()];
    for _ in 0..ticks {
        if ex.is_done() {
            break;
        }
        let frame = ex.step(&hand, events);
        hand = rig.tick(Some(&frame));
        each_tick(rig);
        for (c, p) in closest.iter_mut().zip(&points) {
            *c = c.min(distance(hand.position, *p));
        }
    }
    (ex, closest)
}

#[test]
fn a_taught_path_of_three_via_points_replays_within_the_tracking_tolerance() {
    // Teaching: the therapist (here the virtual patient's own arm, moved to each place) takes the
    // limb to the rest position and two more points; each is marked once the arm is there.
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Healthy.params(), 13);
    let mut events: Vec<GameEvent> = Vec::new();
    let places = [[0.0, 0.0, 0.0], [0.05, 0.06, 0.0], [0.0, 0.11, 0.0]];
    let points =
        teach_by_moving_the_arm(&mut rig, TeachConfig::default(), &places, 3000, &mut events);

    // Replay: passive, with a limb that makes no effort (the passive preset).
    let config = PathExerciseConfig {
        via_points: points.clone(),
        repetitions: 2,
        rest_time: 0.5,
        first_repetition: PathMode::Passive,
        mode: PathMode::Passive,
        ..PathExerciseConfig::default()
    };
    let tolerance = config.tracking_tolerance;
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Passive.params(), 14);
    let (ex, closest) = replay(&mut rig, config, 120_000, &mut events, |_| {});
    eprintln!(
        "replay: worst tracking error {:.4} m, closest approach to the via points {closest:?} m",
        ex.worst_tracking_error()
    );
    assert!(ex.is_done(), "the replay did not finish");
    assert!(
        ex.worst_tracking_error() < tolerance,
        "tracking error {} m over the {} m tolerance",
        ex.worst_tracking_error(),
        tolerance
    );
    for (c, p) in closest.iter().zip(&points) {
        assert!(*c < tolerance, "the hand passed {c} m from via point {p:?}");
    }
    // The resistance of a passive limb was measured each repetition.
    let resistances = events
        .iter()
        .filter(
            |e| matches!(&e.kind, EventKind::Measurement { what, .. } if what == "resistance_mean"),
        )
        .count();
    assert_eq!(resistances, 2);
}

/// Teach-and-replay on the wire-driven NeReBot profile (001: 2 kHz, via points taught by hand,
/// replayed through the cubic spline; wire-length error under 5 mm, the profile's tracking
/// tolerance): three points in 3-D taught by moving the arm, replayed passively with a limb that
/// makes no effort; the hand stays within the profile's tolerance and the wires only pull, within
/// 0–100 N.
#[test]
fn teach_and_replay_on_the_wire_driven_profile_within_its_tolerance() {
    let profile = rehab_device::profile::DeviceProfile::find(
        "nerebot",
        &rehab_device::profile::default_profile_dir(),
    )
    .unwrap();
    let dt = 1.0 / profile.rate_hz;
    assert_eq!(profile.rate_hz, 2000.0);
    let tolerance = profile.control.tracking_tolerance;
    assert_eq!(tolerance, 0.005);
    let mut rig = ClosedLoopRig::new("nerebot", PatientPreset::Healthy.params(), 21);
    let mut events: Vec<GameEvent> = Vec::new();
    let places = [[0.0, 0.0, 0.0], [0.05, 0.05, 0.03], [0.0, 0.1, 0.05]];
    let points = teach_by_moving_the_arm(
        &mut rig,
        TeachConfig {
            dt,
            ..TeachConfig::default()
        },
        &places,
        6000,
        &mut events,
    );
    let config = PathExerciseConfig {
        via_points: points.clone(),
        repetitions: 1,
        speed: 0.03,
        tracking_tolerance: tolerance,
        dt,
        ..PathExerciseConfig::default()
    };
    let mut rig = ClosedLoopRig::new("nerebot", PatientPreset::Passive.params(), 22);
    let mut tensions: (f64, f64) = (f64::INFINITY, 0.0);
    let (ex, closest) = replay(&mut rig, config, 200_000, &mut events, |rig| {
        for &t in rig.robot().wire_tensions() {
            tensions = (tensions.0.min(t), tensions.1.max(t));
        }
    });
    eprintln!(
        "nerebot replay: worst tracking error {:.4} m, tensions {:.1}–{:.1} N",
        ex.worst_tracking_error(),
        tensions.0,
        tensions.1
    );
    assert!(ex.is_done(), "the replay did not finish");
    assert!(
        ex.worst_tracking_error() < tolerance,
        "tracking error {} m over the profile's {} m",
        ex.worst_tracking_error(),
        tolerance
    );
    for (c, p) in closest.iter().zip(&points) {
        assert!(*c < tolerance, "the hand passed {c} m from via point {p:?}");
    }
    assert!(tensions.0 >= 2.0 && tensions.1 <= 100.0, "{tensions:?}");
}
