//! The render rate never changes the haptics: the app's haptic core (`rehab_app::live::haptic`) plays
//! the maze with the virtual patient on the simulated planar robot (in process) while the "window"
//! takes snapshots at 60 Hz, at 10 Hz, or never (minimised); the haptic trajectory (every proxy
//! frame sent to the device) is bit-identical in the three runs.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::live::haptic::{HapticCommand, HapticCore};
use rehab_device::patient::PatientPreset;
use rehab_device::protocol::DeviceStateMsg;
use rehab_games::activity::Activity;
use rehab_games::exercise::Exercise;
use rehab_games::maze::MazeConfig;
use rehab_tests::ClosedLoopRig;

/// Runs 8 s; `snapshot_every`: ticks between snapshots (`None`: never). Returns the proxy bits.
fn run(snapshot_every: Option<u64>) -> (Vec<[u64; 6]>, usize) {
    let mut rig = ClosedLoopRig::new("planar", PatientPreset::Mild.params(), 2);
    let game = Exercise::Activity(Activity::Maze(MazeConfig {
        guidance_stiffness: 300.0,
        ..MazeConfig::default()
    }))
    .start()
    .unwrap();
    let mut core = HapticCore::default();
    core.apply(HapticCommand::Start(game));
    core.apply(HapticCommand::AutoPlay(true));
    let mut trace = Vec::new();
    let mut snapshots = 0;
    let mut state = DeviceStateMsg::from_sample(&rig.sample, 3);
    for tick in 0..8000_u64 {
        let out = core.tick(Some(&state), 0.001);
        if let Some(aim) = out.patient_aim {
            rig.aim(aim, Some(1.5));
        }
        let frame = out
            .output
            .frame
            .expect("the maze renders through its proxy");
        rig.tick(Some(&frame));
        state = DeviceStateMsg::from_sample(&rig.sample, 3);
        let mut row = [0_u64; 6];
        for i in 0..3 {
            row[i] = frame.proxy_position[i].to_bits();
            row[3 + i] = frame.proxy_velocity[i].to_bits();
        }
        trace.push(row);
        core.take_events().for_each(drop);
        if let Some(n) = snapshot_every
            && tick % n == 0
        {
            let s = core.snapshot();
            assert!(!s.scene.items.is_empty());
            snapshots += 1;
        }
    }
    (trace, snapshots)
}

#[test]
fn haptic_trajectory_is_the_same_at_60_hz_10_hz_and_minimised() {
    let (at_60, n60) = run(Some(16));
    let (at_10, n10) = run(Some(100));
    let (never, n0) = run(None);
    assert!(n60 > 400 && n10 == 80 && n0 == 0);
    let moved = at_60
        .iter()
        .any(|r| f64::from_bits(r[3]).abs() > 0.01 || f64::from_bits(r[4]).abs() > 0.01);
    assert!(moved, "the proxy moved");
    assert_eq!(at_60, at_10);
    assert_eq!(at_60, never);
}
