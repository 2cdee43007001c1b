//! The drinking task in closed loop with the virtual patient on the simulated 3D end-effector
//! robot (`endpoint3d`), in one process: the task's 3D haptic world (table, glass) sends its proxy
//! and contact planes to the device's control loop; the patient aims at each phase's target as
//! the task shows it. A healthy patient drinks without spilling; the same patient with a strong
//! tremor near the liquid's sloshing frequency spills.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::patient::{PatientParams, PatientPreset};
use rehab_games::drinking::{DrinkingConfig, DrinkingOutcome, DrinkingPhase, DrinkingTask};
use rehab_games::event::{EventKind, GameEvent};
use rehab_tests::ClosedLoopRig;

fn play(patient: PatientParams) -> (DrinkingOutcome, Vec<GameEvent>, Vec<f64>) {
    let mut rig = ClosedLoopRig::new("endpoint3d", patient, 3);
    let mut task = DrinkingTask::new(DrinkingConfig::default()).unwrap();
    let rest = task.config().rest_position();
    let mut hand = rig.settle_at(rest, 4.0);
    let mut events = Vec::new();
    let mut phase = None;
    // The force the hand feels downward while it holds the glass still at the mouth.
    let mut weight = Vec::new();
    for _ in 0..400_000 {
        if task.is_done() {
            break;
        }
        if phase != Some(task.phase()) {
            phase = Some(task.phase());
            rig.aim(task.hand_target(), Some(1.5));
        }
        let frame = task.step(&hand, &mut events);
        hand = rig.tick(Some(&frame));
        if task.phase() == DrinkingPhase::Drink {
            weight.push(rig.sample.rendered_force[2]);
        }
    }
    let outcome = task.outcome().cloned().unwrap_or_else(|| {
        panic!(
            "the task did not finish: {:?}, hand {:?}, target {:?}, frame {:?}",
            task.phase(),
            hand,
            task.hand_target(),
            task.frame()
        )
    });
    (outcome, events, weight)
}

#[test]
fn healthy_patient_drinks_without_spilling_and_feels_the_glass() {
    let (o, events, weight) = play(PatientPreset::Healthy.params());
    assert!(o.completed, "{o:?}");
    assert_eq!(o.spills, 0, "{o:?}");
    assert!(o.remaining > 0.999, "{o:?}");
    assert!(
        !events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Spill { .. }))
    );
    // The glass with its water weighs 0.05 + 0.28 kg: the robot pulls the hand down by ≈ 3.2 N.
    let mean = weight.iter().sum::<f64>() / weight.len().max(1) as f64;
    assert!(
        (-3.6..-2.8).contains(&mean),
        "mean vertical force at the mouth {mean} N"
    );
    // The hand touched the table (at rest and when putting the glass down).
    assert!(
        events
            .iter()
            .any(|e| matches!(&e.kind, EventKind::Collision { object } if object == "table"))
    );
}

#[test]
fn strong_tremor_spills() {
    let shaky = PatientParams {
        tremor_amplitude: 0.2,
        tremor_frequency: 3.9,
        ..PatientPreset::Healthy.params()
    };
    let (o, events, _) = play(shaky);
    assert!(o.spills > 0 && o.remaining < 0.99, "{o:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Spill { .. }))
    );
}
