//! The window under Xvfb on lavapipe: `rehab` starts its embedded simulated device, the virtual
//! patient plays a short 3D clock game to the end, and the screenshots of the patient view and
//! the therapist console show what they should (not blank; the target, the path, the plots, the
//! neglect arrow of `--neglect right` towards a target on the right).
//! And the same window on OpenGL (`WGPU_BACKEND=gl`, wgpu's fallback where there is no Vulkan),
//! whose textures have no second view format: the scene's colours come out the same.
//! Needs `xvfb-run`, Mesa's Vulkan drivers and its EGL/OpenGL (`scripts/test` installs them).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

fn count(
    image: &image::RgbaImage,
    x: std::ops::Range<u32>,
    test: impl Fn([u8; 4]) -> bool,
) -> usize {
    image
        .enumerate_pixels()
        .filter(|(px, _, p)| x.contains(px) && test(p.0))
        .count()
}

/// The patient view's yellow target (the clock's waiting target; sRGB-encoded as the screen shows
/// it: an image left in linear values would be darker and fail this).
fn is_target_yellow(p: [u8; 4]) -> bool {
    p[0] > 200 && p[1] > 160 && p[2] < 120
}

/// `rehab` under Xvfb at 1280 × 720 playing the test's clock on the 3D profile, its screenshots
/// and data in a fresh folder `name` of the target's temporary directory (returned), quitting
/// after `quit_after` s; the caller adds its own flags and environment.
fn window_in_xvfb(name: &str, quit_after: &str) -> (Command, std::path::PathBuf) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let exercise = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_window_test.toml");
    let mut command = Command::new("xvfb-run");
    command
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_rehab"))
        .args([
            "--profile",
            "endpoint3d",
            "--autostart",
            "--quit-after",
            quit_after,
        ])
        .arg("--exercise")
        .arg(&exercise)
        .arg("--screenshot-dir")
        .arg(&out)
        .arg("--data-dir")
        .arg(out.join("data"));
    (command, out)
}

#[test]
fn the_window_draws_the_scene_on_opengl_too() {
    let (mut command, out) = window_in_xvfb("window_gl_xvfb", "8");
    let output = command
        .args(["--no-record"])
        .env("WGPU_BACKEND", "gl")
        .env("RUST_LOG", "warn,egui_wgpu=info")
        .output()
        .expect("xvfb-run is needed for the window test (Debian package xvfb; scripts/test installs it)");
    let log = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "rehab on OpenGL exited with {}: {log}",
        output.status
    );
    assert!(!log.contains("panicked"), "{log}");
    let playing = image::open(out.join("playing.png"))
        .expect("no playing.png")
        .to_rgba8();
    let (w, h) = playing.dimensions();
    let yellow = count(&playing, 0..(w * 6 / 10), is_target_yellow);
    assert!(yellow > 100, "target: {yellow} yellow pixels on OpenGL");
    let panel = egui::Visuals::dark().panel_fill.to_array();
    let console = (w * 65 / 100)..w;
    let background = count(&playing, console.clone(), |p| p == panel);
    let area = ((console.end - console.start) * h) as usize;
    assert!(
        background * 2 > area,
        "console background on OpenGL: {background} of {area} pixels are {panel:?}"
    );
}

#[test]
fn a_clock_game_plays_to_the_end_in_the_window() {
    let (mut command, out) = window_in_xvfb("window_xvfb", "240");
    let status = command
        .args(["--patient-id", "P-window", "--neglect", "right"])
        .env("RUST_LOG", "warn")
        .status()
        .expect("xvfb-run is needed for the window test (Debian package xvfb; scripts/test installs it)");
    assert!(status.success(), "rehab exited with {status}");
    let playing = image::open(out.join("playing.png"))
        .expect("no playing.png")
        .to_rgba8();
    let done = image::open(out.join("done.png"))
        .expect("no done.png (the game did not finish)")
        .to_rgba8();
    let (w, _) = playing.dimensions();
    let view = 0..(w * 6 / 10);
    let console = (w * 65 / 100)..w;
    // Not blank: many distinct colours.
    let distinct: std::collections::HashSet<[u8; 4]> = playing.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 200, "only {} colours", distinct.len());
    // The patient view: the yellow target and the red desired path.
    let yellow = count(&playing, view.clone(), is_target_yellow);
    let red = count(&playing, view.clone(), |p| {
        p[0] > 180 && p[1] < 110 && p[2] < 110
    });
    // The waiting target pulses (±15 % of its radius): counted at its smallest too. The shot is
    // taken 0.5 s into the first reach, so the hand and the patient's arm (the avatar), still near
    // the centre, do not hide it (at 4 s they had covered all but 1 pixel of it in one CI run).
    assert!(yellow > 100, "target: {yellow} yellow pixels");
    assert!(red > 50, "path or stop button: {red} red pixels");
    // Neglect on the right (003 §1.3): the first target (north-east) waits on the right 0.5 s in,
    // so the orange arrow stands at the patient view's right edge and nowhere at its left. On a
    // loaded machine the screenshot can come after that reach (the target back at the centre or
    // beyond): then the waiting target is not on the right and no arrow may be drawn at all.
    let arrow = |p: [u8; 4]| p[0] >= 230 && (125..=155).contains(&p[1]) && p[2] <= 50;
    let right_edge = count(&playing, (w * 40 / 100)..(w * 65 / 100), arrow);
    let left_edge = count(&playing, 0..(w * 15 / 100), arrow);
    let yellow_x: Vec<u32> = playing
        .enumerate_pixels()
        .filter(|(x, _, p)| view.contains(x) && is_target_yellow(p.0))
        .map(|(x, _, _)| x)
        .collect();
    let target_x = yellow_x.iter().map(|&x| f64::from(x)).sum::<f64>() / yellow_x.len() as f64;
    // The view's middle is at 0.3 w; the north-east target stands about 100 px right of it. The
    // centre target (after the first reach) sits a few tens of px right of the middle in this
    // camera, and the app draws the arrow only beyond its side margin: "on the right" here is
    // clearly right, where the arrow must be.
    let on_the_right = target_x > f64::from(w) * 0.3 + 60.0;
    if on_the_right {
        eprintln!("the north-east target waits at x = {target_x:.0}");
        assert!(
            right_edge > 400 && left_edge == 0,
            "neglect arrow, target at x = {target_x:.0}: {right_edge} orange pixels at the right \
             edge, {left_edge} at the left"
        );
    } else {
        eprintln!("the screenshot came after the first reach (target at x = {target_x:.0})");
        assert!(
            left_edge == 0,
            "neglect arrow with the target at x = {target_x:.0}: {left_edge} orange pixels at \
             the left edge (the neglected side is the right)"
        );
    }
    // The console: plot lines in egui_plot's colours on the dark panel.
    let coloured = count(&playing, console.clone(), |p| {
        let (mx, mn) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
        mx > 120 && mx - mn > 80
    });
    assert!(
        coloured > 300,
        "plots: {coloured} coloured pixels in the console"
    );
    // The console's background is the theme's panel colour (drawn by the app's own opaque fill,
    // not egui's: the window's clear colour is the patient view's light background).
    let panel = egui::Visuals::dark().panel_fill.to_array();
    let (_, h) = playing.dimensions();
    let background = count(&playing, console.clone(), |p| p == panel);
    let area = ((console.end - console.start) * h) as usize;
    assert!(
        background * 2 > area,
        "console background: {background} of {area} pixels are the panel's colour {panel:?}"
    );
    // At the end every reach is done: the green progress bar is full-ish.
    let green = count(&done, view, |p| p[1] > 120 && p[0] < 110 && p[2] < 130);
    assert!(green > 2000, "progress bar: {green} green pixels");

    // The session was recorded, named by date, patient and game, and replays bit for bit.
    let day = std::fs::read_dir(out.join("data/recordings"))
        .expect("no recordings folder")
        .next()
        .expect("no day folder")
        .unwrap()
        .path();
    let files: Vec<_> = std::fs::read_dir(&day)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let name = files[0].file_name().unwrap().to_string_lossy().into_owned();
    assert!(name.ends_with("_P-window_clock.mcap"), "{name}");
    let recording = rehab_app::recording::reader::Recording::read(&files[0]).unwrap();
    assert!(recording.truncated.is_none());
    assert_eq!(recording.lost, 0);
    let v = rehab_app::replay::verify(&recording).unwrap();
    assert_eq!(v.divergence, None, "{v:?}");
    assert!(v.ticks > 10_000 && v.assistances > 10_000, "{v:?}");
    assert!(
        recording
            .events
            .iter()
            .any(|(_, e)| matches!(e.kind, rehab_games::event::EventKind::Completed { .. })),
        "the recording does not reach the end of the game"
    );
    // The targets on the right are heard from the right, the others from the middle.
    let pans: Vec<f32> = recording
        .cues
        .iter()
        .filter(|(_, c)| c.cue == rehab_games::cue::SoundCue::TargetShown)
        .map(|(_, c)| c.pan)
        .collect();
    assert!(
        pans.iter().any(|p| *p > 0.5) && pans.iter().all(|p| *p >= 0.0),
        "target cues' pan: {pans:?}"
    );
}
