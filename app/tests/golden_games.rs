//! Golden frames of each game as the patient sees it: the shipped preset played for a few seconds
//! by a kinematic hand that goes where the virtual patient would aim, the arm reconstructed from
//! that hand (as the haptic thread does) and drawn with the room, rendered offscreen (lavapipe's
//! Vulkan in CI; at full quality: shadows, MSAA) and compared with `tests/golden/game_<name>.png`;
//! the 3D clock also at fast quality (what a CPU rasteriser draws by default: still the room, the
//! arm and their shadows, without MSAA), `game_clock_3d_fast.png`.
//!
//! `REHAB_UPDATE_GOLDEN=1 cargo test -p rehab-app --test golden_games` rewrites them (on lavapipe
//! only); look at them before committing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::patient::arm::ArmTracker;
#[path = "support/golden.rs"]
mod golden;

use golden::assert_matches_golden;
use rehab_app::render::{Camera, OffscreenRenderer, RenderQuality};
use rehab_device::protocol::DeviceStateMsg;
use rehab_games::clock::HandState;
use rehab_games::exercise::Exercise;
use std::path::{Path, PathBuf};

/// This fraction of the pixels may differ from the golden image by more than the tolerance, on
/// lavapipe.
const PIXEL_FRACTION_LAVAPIPE: f64 = 0.003;
/// The frames' size: a bedside screen's 16:9 at a size CI renders quickly.
const SIZE: [u32; 2] = [480, 270];

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/game_{name}.png"))
}

/// The preset `name` played for `seconds` by a hand moving at 0.15 m/s towards the virtual
/// patient's aim; its scene with the room, and the arm where the game is played by the hand on an
/// end-effector robot (`arm`; the bedside robot's games are the foot's, the wrist's the wrist's).
fn scene_after(name: &str, seconds: f64, arm: bool) -> rehab_games::scene::Scene {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../assets/exercises/{name}.toml"));
    let exercise: Exercise = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut game = exercise.start().unwrap();
    let mut tracker = ArmTracker::new(&game.arm().cloned().unwrap_or_default()).unwrap();
    let dt = 0.001;
    let mut hand = HandState::default();
    let mut events = Vec::new();
    let mut state = DeviceStateMsg {
        dof: 3,
        ..DeviceStateMsg::default()
    };
    for k in 0..(seconds / dt) as u64 {
        let t = k as f64 * dt;
        if let Some(aim) = game.patient_aim(&hand, t) {
            let d: Vec<f64> = (0..3).map(|i| aim[i] - hand.position[i]).collect();
            let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let step = (0.15 * dt).min(n);
            for i in 0..3 {
                let u = if n > 1e-12 { d[i] / n } else { 0.0 };
                hand.position[i] += u * step;
                hand.velocity[i] = u * step / dt;
            }
        }
        game.step(&hand, &mut events);
        state.sequence = k + 1;
        state.time = t;
        state.position[..3].copy_from_slice(&hand.position);
        state.velocity[..3].copy_from_slice(&hand.velocity);
        tracker.step(&state);
    }
    let scene = game.scene(&hand);
    let preset = scene.camera;
    let (s, e, h) = tracker.segments();
    let scene = if arm { scene.with_arm(s, e, h) } else { scene };
    scene.with_room(preset)
}

fn check(name: &str, seconds: f64, arm: bool) {
    check_at(name, seconds, arm, RenderQuality::Full, &golden(name));
}

fn check_at(name: &str, seconds: f64, arm: bool, quality: RenderQuality, path: &Path) {
    let scene = scene_after(name, seconds, arm);
    let camera = Camera::for_scene(scene.camera, &scene);
    let mut renderer = OffscreenRenderer::with_quality(quality).unwrap();
    assert_eq!(renderer.quality(), quality);
    let got = renderer.render(&scene, &camera, SIZE).unwrap();
    assert_matches_golden(&got, path, &renderer.adapter_name, PIXEL_FRACTION_LAVAPIPE);
}

#[test]
fn the_3d_clock_with_the_arm_and_the_room() {
    check("clock_3d", 3.0, true);
}

#[test]
fn the_3d_clock_at_fast_quality_keeps_the_room_the_arm_and_the_shadows() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/game_clock_3d_fast.png");
    check_at("clock_3d", 3.0, true, RenderQuality::Fast, &path);
}

#[test]
fn the_planar_clock_from_above_with_the_arm() {
    check("clock_planar", 3.0, true);
}

#[test]
fn the_drinking_task_with_the_arm_and_the_room() {
    check("drinking", 6.0, true);
}

#[test]
fn wiping_the_table_with_the_arm_and_the_room() {
    check("wiping", 4.0, true);
}

#[test]
fn the_maze_with_the_arm() {
    check("maze_small", 4.0, true);
}

#[test]
fn pushing_the_block() {
    check("block_push", 3.0, false);
}

#[test]
fn the_brick_breaker() {
    check("bricks", 3.0, false);
}

#[test]
fn steering_through_the_gates() {
    check("wrist_gates", 3.0, false);
}
