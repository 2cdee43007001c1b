//! The arm reconstructed from what the robot and an upper-arm accelerometer give (004 ch. 4),
//! measured against the virtual patient's own arm: the clock game on the planar robot and the
//! drinking task on the 3D end-effector, healthy and moderate patients, sensor noise on (the
//! encoders' quantisation, the force sensor's noise, the accelerometer's 0.02 m/s²). The app's
//! tracker (`rehab_app::patient::arm::ArmTracker`) reads each tick's state message exactly as the
//! haptic thread does.
//!
//! 004 §4.5: RMSE 8.3·10⁻³ rad on average against an optoelectronic system; asserted here for
//! every joint.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::patient::arm::{ArmTracker, PlacedArm};
use rehab_device::control_loop::LoopCommand;
use rehab_device::driver::Device;
use rehab_device::patient::PatientPreset;
use rehab_device::profile::{DeviceProfile, default_profile_dir};
use rehab_device::protocol::DeviceStateMsg;
use rehab_device::sim::SimulatedRobot;
use rehab_games::body::ArmGeometry;
use rehab_games::clock::{ClockConfig, ClockGame, HandState};
use rehab_games::drinking::{DrinkingConfig, DrinkingTask};
use rehab_games::event::EventKind;
use rehab_games::game::Game;
use rehab_physics::human_arm::{JOINT_NAMES, wrapped};
use rehab_tests::ClosedLoopRig;

/// 004's reconstruction error against an optoelectronic system, rad.
const PAPER_RMSE: f64 = 8.3e-3;

/// Squared errors per joint and their count (after the first second: the hand settles on the
/// handle first).
#[derive(Default)]
struct Errors {
    sum: [f64; 7],
    n: f64,
    measured: bool,
}

impl Errors {
    fn add(&mut self, tracker: &mut ArmTracker, robot: &SimulatedRobot, s: &DeviceStateMsg) {
        let estimate = tracker.step(s);
        let truth = robot.arm_truth().expect("the virtual patient has an arm");
        if s.time < 1.0 {
            return;
        }
        self.measured = estimate.measured_swivel == 1;
        for i in 0..7 {
            self.sum[i] += wrapped(estimate.joints[i] - truth.joints[i]).powi(2);
        }
        self.n += 1.0;
    }

    fn check(&self, what: &str) {
        assert!(
            self.measured,
            "{what}: the swivel came from the accelerometer"
        );
        assert!(self.n > 5000.0, "{what}: {} samples", self.n);
        let rmse: Vec<f64> = self.sum.iter().map(|s| (s / self.n).sqrt()).collect();
        eprintln!(
            "{what}: RMSE per joint {rmse:.4?} rad over {} ticks",
            self.n
        );
        for (i, r) in rmse.iter().enumerate() {
            assert!(
                *r <= PAPER_RMSE,
                "{what}: {} RMSE {r:.4} rad > {PAPER_RMSE}",
                JOINT_NAMES[i]
            );
        }
    }
}

fn clock(preset: PatientPreset) -> Errors {
    let mut rig = ClosedLoopRig::new("planar", preset.params(), 5);
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    let mut tracker = ArmTracker::for_device(&profile, &ArmGeometry::default())
        .unwrap()
        .expect("the planar robot holds the hand at a point");
    let mut game = ClockGame::new(ClockConfig::default()).unwrap();
    let (mut events, mut hand, mut errors) = (Vec::new(), HandState::default(), Errors::default());
    // A minute of play at most.
    for _ in 0..60_000 {
        if game.is_done() {
            break;
        }
        events.clear();
        game.step(&hand, &mut events);
        if events
            .iter()
            .any(|e| matches!(e.kind, EventKind::TargetShown { .. }))
            && let Some(spec) = game.assistance_spec()
        {
            rig.aim(spec.target, None);
        }
        rig.apply(&match game.assistance_spec() {
            Some(spec) => LoopCommand::Assistance(rehab_app::live::game::assistance_command(&spec)),
            None => LoopCommand::ClearAssistance,
        });
        hand = rig.tick(None);
        let msg = DeviceStateMsg::from_sample(&rig.sample, 3);
        errors.add(&mut tracker, rig.robot(), &msg);
    }
    errors
}

fn drinking(preset: PatientPreset) -> Errors {
    let mut rig = ClosedLoopRig::new("endpoint3d", preset.params(), 3);
    let mut task = DrinkingTask::new(DrinkingConfig::default()).unwrap();
    let profile = DeviceProfile::find("endpoint3d", &default_profile_dir()).unwrap();
    let mut tracker = ArmTracker::for_device(&profile, Game::arm(&task).unwrap())
        .unwrap()
        .unwrap();
    let mut errors = Errors::default();
    let rest = task.config().rest_position();
    rig.aim(rest, Some(1.0));
    let mut hand = HandState::default();
    let mut phase = None;
    let mut events = Vec::new();
    for k in 0..90_000 {
        if task.is_done() {
            break;
        }
        let frame = if k < 2000 {
            None
        } else {
            if phase != Some(task.phase()) {
                phase = Some(task.phase());
                rig.aim(task.hand_target(), Some(1.5));
            }
            Some(task.step(&hand, &mut events))
        };
        hand = rig.tick(frame.as_ref());
        let msg = DeviceStateMsg::from_sample(&rig.sample, 3);
        errors.add(&mut tracker, rig.robot(), &msg);
    }
    errors
}

#[test]
fn the_clock_game_healthy_and_moderate_within_004s_error() {
    clock(PatientPreset::Healthy).check("clock, healthy");
    clock(PatientPreset::Moderate).check("clock, moderate");
}

#[test]
fn the_drinking_task_healthy_and_moderate_within_004s_error() {
    drinking(PatientPreset::Healthy).check("drinking, healthy");
    drinking(PatientPreset::Moderate).check("drinking, moderate");
}

/// Through the processes: a headless clock session (`rehab session --headless`) on an embedded
/// simulated planar robot; the file holds the app's reconstruction on `/arm/joints` and the
/// device's truth on `/sim/arm_joints_true`, at the same device ticks (every tenth: 100 Hz, see
/// `recording::ARM_JOINTS_EVERY`), and they agree within 004's error.
#[test]
fn a_recorded_session_holds_the_reconstructed_and_the_true_arm() {
    use rehab_app::recording::reader::Recording;
    use rehab_tests::process::{rehab_binary, serial};
    use std::collections::HashMap;
    let _turn = serial();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("arm_session");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("clock.mcap");
    let exercise = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../app/tests/data/clock_planar_short.toml");
    let o = std::process::Command::new(rehab_binary())
        .args([
            "session",
            "--headless",
            "--device",
            "sim:planar",
            "--patient",
            "healthy",
        ])
        .args(["--duration", "8", "--exercise"])
        .arg(&exercise)
        .arg("--out")
        .arg(&out)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = Recording::read(&out).unwrap();
    // 8 s at 100 Hz.
    let every = rehab_app::recording::ARM_JOINTS_EVERY;
    assert!(
        r.arm_joints.len() > 500,
        "{} reconstructed",
        r.arm_joints.len()
    );
    assert!(r.arm_truth.len() > 500, "{} true", r.arm_truth.len());
    assert!(
        r.arm_joints
            .iter()
            .chain(&r.arm_truth)
            .all(|(_, j)| j.sequence % every == 0),
        "every {every}th device tick"
    );
    let truth: HashMap<u64, [f64; 7]> = r
        .arm_truth
        .iter()
        .map(|(_, j)| (j.sequence, j.joints))
        .collect();
    let (mut sum, mut n) = ([0.0; 7], 0.0);
    for (_, j) in &r.arm_joints {
        assert_eq!(
            j.measured_swivel, 1,
            "the simulated patient wears an accelerometer"
        );
        if j.time < 1.0 {
            continue;
        }
        let Some(t) = truth.get(&j.sequence) else {
            continue;
        };
        for i in 0..7 {
            sum[i] += wrapped(j.joints[i] - t[i]).powi(2);
        }
        n += 1.0;
    }
    // Nearly every reconstructed tick has its truth in the file (both come from the same ticks).
    assert!(n > 0.9 * (r.arm_joints.len() as f64 - 120.0), "{n} matched");
    for (i, s) in sum.iter().enumerate() {
        let rmse = (s / n).sqrt();
        assert!(
            rmse <= PAPER_RMSE,
            "{}: RMSE {rmse} rad from the file",
            JOINT_NAMES[i]
        );
    }
    // The avatar is drawn from these joints: its hand is within 1 mm of the device's hand at every
    // sample (the window's snapshot and the replay both draw the arm from the same joints).
    let avatar = PlacedArm::new(&ArmGeometry::default()).unwrap();
    let states: HashMap<u64, [f64; 3]> = r
        .states
        .iter()
        .map(|(_, s)| (s.sequence, [s.position[0], s.position[1], s.position[2]]))
        .collect();
    let mut worst: f64 = 0.0;
    for (_, j) in &r.arm_joints {
        let (_, _, hand) = avatar.segments_of(&j.joints);
        if let Some(p) = states.get(&j.sequence) {
            let d =
                ((hand[0] - p[0]).powi(2) + (hand[1] - p[1]).powi(2) + (hand[2] - p[2]).powi(2))
                    .sqrt();
            worst = worst.max(d);
        }
    }
    assert!(
        worst < 1e-3,
        "the avatar's hand {worst} m from the device's"
    );
    // The state channel carries the accelerometer (protocol version 2).
    let (_, s) = r.states.last().unwrap();
    assert_eq!(s.version, 2);
    let a = s.upper_arm_acceleration().unwrap();
    assert!((5.0..11.0).contains(&a), "radial acceleration {a} m/s²");
    // rehab analyze gives the joint-space indicators from the file.
    let joints = rehab_tests::process::analyze_json(&out)["joints"].clone();
    assert_eq!(joints["measured_swivel"], true, "{joints}");
    let ranges = joints["ranges"].as_array().unwrap();
    assert_eq!(ranges.len(), 7, "{joints}");
    let elbow = ranges
        .iter()
        .find(|r| r["joint"] == "elbow_flexion")
        .unwrap();
    let rom = elbow["rom"].as_f64().unwrap();
    assert!(
        rom > 0.05 && rom < 1.0,
        "the elbow moves in a clock game: {elbow}"
    );
    assert_eq!(
        joints["coordination"].as_array().unwrap().len(),
        3,
        "{joints}"
    );
    assert!(
        joints["manipulability_w1"].as_f64().unwrap() > 0.0,
        "{joints}"
    );
    // The session report shows them, a table and its CSV.
    let report = out.with_extension("report");
    let _ = std::fs::remove_dir_all(&report);
    let status = std::process::Command::new(rehab_binary())
        .args([
            "report",
            out.to_str().unwrap(),
            "--out",
            report.to_str().unwrap(),
        ])
        .env("RUST_LOG", "warn")
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(report.join("joints.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8, "a header and the 7 joints: {csv}");
    assert!(csv.contains("elbow flexion"), "{csv}");
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(html.contains("The arm&#39;s joints") || html.contains("The arm's joints"));
}
