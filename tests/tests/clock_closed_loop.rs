//! The clock game in closed loop with the virtual patient on the simulated planar robot, in one
//! process (no zenoh): the game steps on the device's measured hand; the device renders the game's
//! dead-band assistance from its own fresh position (`cmd/assistance`); the patient reaches for
//! each target the game shows.
//!
//! A healthy patient reaches every target. A severe patient without assistance fails reaches;
//! with the levels adaptation, a failed direction gets level-1 assistance (1000 N/m, 10 s) and
//! the second round of that direction succeeds.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::control_loop::{ControlLoop, LoopCommand};
use rehab_device::driver::Device;
use rehab_device::patient::{PatientPreset, VirtualPatient};
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::sim::SimulatedRobot;
use rehab_games::clock::{AdaptationMode, ClockConfig, ClockGame, HandState};
use rehab_games::event::{EventKind, GameEvent};

const DT: f64 = 0.001;

fn six(v: [f64; 3]) -> [f64; MAX_DOF] {
    [v[0], v[1], v[2], 0.0, 0.0, 0.0]
}

/// Plays the whole game; returns the events.
fn play(preset: PatientPreset, config: ClockConfig) -> (ClockGame, Vec<GameEvent>) {
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    let patient = VirtualPatient::new(preset.params(), &profile, 21);
    let mut robot = SimulatedRobot::new(profile.clone(), DT, 21)
        .unwrap()
        .with_patient(patient);
    let mut control = ControlLoop::new(profile, DT).unwrap();
    let mut game = ClockGame::new(config).unwrap();
    let mut events = Vec::new();
    let mut all = Vec::new();
    let mut hand = HandState::default();
    control.apply(&LoopCommand::Heartbeat);
    control.apply(&LoopCommand::Arm);
    for _ in 0..2_000_000 {
        if game.is_done() {
            break;
        }
        events.clear();
        game.step(&hand, &mut events);
        for e in &events {
            if matches!(e.kind, EventKind::TargetShown { .. })
                && let Some(spec) = game.assistance_spec()
            {
                robot.set_patient_target(&six(spec.target), None);
            }
        }
        all.extend(events.iter().cloned());
        match game.assistance_spec() {
            // The app's conversion of the game's assistance into the device's command.
            Some(spec) => control.apply(&LoopCommand::Assistance(
                rehab_app::live::game::assistance_command(&spec),
            )),
            None => control.apply(&LoopCommand::ClearAssistance),
        }
        let reading = robot.read();
        let (command, sample) = control.tick(reading);
        robot.write(&command).unwrap();
        assert_eq!(
            sample.safety,
            rehab_device::control_loop::SafetyState::Armed,
            "safety tripped: {:?}",
            sample.cause
        );
        hand = HandState {
            position: [sample.position[0], sample.position[1], sample.position[2]],
            velocity: [sample.velocity[0], sample.velocity[1], sample.velocity[2]],
            force: [0.0; 3],
        };
    }
    assert!(game.is_done(), "the game did not finish");
    (game, all)
}

#[test]
fn healthy_patient_reaches_every_target() {
    let (game, events) = play(
        PatientPreset::Healthy,
        ClockConfig {
            initial_movement_time: 5.0,
            adaptation: AdaptationMode::Off,
            ..ClockConfig::default()
        },
    );
    assert_eq!(
        game.reached(),
        game.total_reaches(),
        "{:?}",
        events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::ReachTimedOut { .. }))
            .collect::<Vec<_>>()
    );
}

#[test]
fn severe_patient_fails_unassisted_and_adaptation_helps() {
    let unassisted = ClockConfig {
        initial_stiffness: 0.1,
        initial_movement_time: 5.0,
        timeout_factor: 1.5,
        adaptation: AdaptationMode::Off,
        ..ClockConfig::default()
    };
    let (game, _) = play(PatientPreset::Severe, unassisted.clone());
    let failed_unassisted = game.total_reaches() - game.reached();
    assert!(
        failed_unassisted > 0,
        "a severe patient should fail some reaches unassisted"
    );

    let adaptive = ClockConfig {
        rounds: 2,
        adaptation: AdaptationMode::Levels,
        ..unassisted
    };
    let (game, events) = play(PatientPreset::Severe, adaptive);
    let raised: Vec<&GameEvent> = events.iter().filter(|e| matches!(&e.kind, EventKind::AssistanceChanged { stiffness, .. } if *stiffness >= 1000.0)).collect();
    assert!(!raised.is_empty(), "assistance was never raised");
    // Second round: every outward reach succeeds.
    let half = game.total_reaches() / 2;
    let second_round_timeouts = events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::ReachTimedOut { reach } if reach >= half))
        .count();
    assert_eq!(
        second_round_timeouts, 0,
        "with assistance every reach of round 2 succeeds"
    );
}
