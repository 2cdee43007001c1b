//! The scene renderer draws offscreen on whatever adapter the machine has (lavapipe in CI): a
//! clock game's scene comes out with its background, its targets and its hand where the camera
//! puts them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::render::{BACKGROUND, Camera, OffscreenRenderer};
use rehab_games::clock::{ClockConfig, ClockGame, HandState};
use rehab_games::scene::CameraPreset;

fn srgb(linear: f64) -> f64 {
    if linear <= 0.0031308 {
        linear * 12.92 * 255.0
    } else {
        (1.055 * linear.powf(1.0 / 2.4) - 0.055) * 255.0
    }
}

#[test]
fn clock_scene_renders_offscreen() {
    let mut renderer = OffscreenRenderer::new().expect("an adapter (install mesa-vulkan-drivers)");
    let mut game = ClockGame::new(ClockConfig::default()).unwrap();
    let hand = HandState::default();
    let mut events = Vec::new();
    game.step(&hand, &mut events);
    let scene = game.scene(&hand);
    let camera = Camera::for_scene(CameraPreset::Top, &scene);
    let image = renderer.render(&scene, &camera, [320, 240]).unwrap();
    assert_eq!(image.dimensions(), (320, 240));
    if let Some(dir) = std::env::var_os("REHAB_TEST_IMAGES") {
        image
            .save(std::path::Path::new(&dir).join("clock_top.png"))
            .unwrap();
    }
    // The corner is background.
    let corner = image.get_pixel(2, 2).0;
    for i in 0..3 {
        assert!(
            (f64::from(corner[i]) - srgb(BACKGROUND[i])).abs() < 3.0,
            "corner {corner:?} on {}",
            renderer.adapter_name
        );
    }
    // Something is drawn: many pixels differ from the background.
    let drawn = image
        .pixels()
        .filter(|p| (0..3).any(|i| (f64::from(p.0[i]) - srgb(BACKGROUND[i])).abs() > 20.0))
        .count();
    assert!(
        drawn > 600,
        "only {drawn} pixels drawn on {}",
        renderer.adapter_name
    );
    // The active target (N, yellow) is above the centre in a top view: yellow-ish pixels there.
    let yellow = image
        .enumerate_pixels()
        .filter(|(_, y, p)| *y < 120 && p.0[0] > 150 && p.0[1] > 110 && p.0[2] < 90)
        .count();
    assert!(yellow > 8, "no yellow target in the upper half ({yellow})");
}
