//! The console on a second screen, under Xvfb through the real `rehab` binary: with
//! `--console-window` the patient's window shows only the game (the app's own screenshot) and the
//! console is a window of its own (moved to the right of the screen with xdotool and its picture
//! taken from the X server with xwd: eframe takes no screenshot of a second, immediate
//! viewport), the space bar pressed in either window (xdotool, as a key on the keyboard) stops
//! the device (the recording shows the emergency stop), and where the console went is
//! remembered in the data directory.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::recording::reader::Recording;
use rehab_app::ui::window::{CONSOLE_WINDOW_TITLE, WindowLayout};
use rehab_device::control_loop::{SafetyCause, SafetyState};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs a clock session with the console in its own window and presses space in the window
/// named `press_in` 7 s in; the output folder.
fn run(name: &str, press_in: &str) -> PathBuf {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let rehab = env!("CARGO_BIN_EXE_rehab");
    let script = format!(
        "'{rehab}' --profile planar --exercise clock_planar --autostart --console-window \
         --quit-after 16 --screenshot-dir '{out}' --data-dir '{out}/data' --patient-id P-2w & \
         app=$!; sleep 7; \
         c=$(xdotool search --name '^{CONSOLE_WINDOW_TITLE}$' | head -n 1); \
         xdotool windowmove --sync \"$c\" 1300 0; sleep 1; \
         xwd -silent -id \"$c\" -out '{out}/console.xwd'; \
         w=$(xdotool search --name '^{press_in}$' | head -n 1); \
         if [ -n \"$w\" ]; then xdotool windowfocus --sync \"$w\" key space; \
         else echo 'no window named {press_in}' >&2; fi; wait $app",
        out = out.display()
    );
    let status = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 2200x800x24", "sh", "-c", &script])
        .env("RUST_LOG", "warn")
        .status()
        .expect(
            "xvfb-run and xdotool are needed (Debian xvfb, xdotool; scripts/test installs them)",
        );
    assert!(status.success(), "{status}");
    out
}

/// A window's picture as `xwd` writes it (X Window Dump: a big-endian header, the colour map,
/// then ZPixmap rows of 32-bit pixels), as an RGBA image.
fn xwd(path: &Path) -> image::RgbaImage {
    let bytes = std::fs::read(path).expect("no picture of the console window (xwd)");
    let field = |i: usize| u32::from_be_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap());
    let (header, format, width, height) = (field(0), field(2), field(4), field(5));
    let (byte_order, bits, line, colours) = (field(7), field(11), field(12), field(19));
    let masks = (field(13), field(14), field(15));
    assert_eq!((format, bits), (2, 32), "a 24-bit ZPixmap");
    let start = header as usize + 12 * colours as usize;
    let mut img = image::RgbaImage::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let at = start + (y * line + 4 * x) as usize;
            let raw: [u8; 4] = bytes[at..at + 4].try_into().unwrap();
            let p = if byte_order == 0 {
                u32::from_le_bytes(raw)
            } else {
                u32::from_be_bytes(raw)
            };
            let c = |m: u32| ((p & m) >> m.trailing_zeros()) as u8;
            img.put_pixel(x, y, image::Rgba([c(masks.0), c(masks.1), c(masks.2), 255]));
        }
    }
    img
}

/// The session's recording in `out`.
fn recording(out: &Path) -> Recording {
    let day = std::fs::read_dir(out.join("data/recordings"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let file = std::fs::read_dir(day)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    Recording::read(&file).unwrap()
}

fn stopped_by_the_key(r: &Recording) -> bool {
    let armed = r
        .states
        .iter()
        .position(|(_, s)| s.safety_state == SafetyState::Armed as u8);
    armed.is_some_and(|i| {
        r.states[i..].iter().any(|(_, s)| {
            s.safety_state != SafetyState::Armed as u8
                && s.safety_cause == SafetyCause::StopMessage as u8
        })
    })
}

#[test]
fn the_console_has_its_own_window_and_the_stop_key_works_from_both() {
    let out = run("two_windows_console_key", CONSOLE_WINDOW_TITLE);
    let playing = image::open(out.join("playing.png")).unwrap().to_rgba8();
    let console = xwd(&out.join("console.xwd"));
    // The patient's window: the game across its whole width, no dark console panel at its right.
    let (w, h) = playing.dimensions();
    let dark = |img: &image::RgbaImage, x0: u32, x1: u32| {
        let mut n = 0_u64;
        for y in 0..img.height() {
            for x in x0..x1 {
                let p = img.get_pixel(x, y).0;
                n += u64::from(p[0] < 50 && p[1] < 50 && p[2] < 50);
            }
        }
        n as f64 / f64::from((x1 - x0) * img.height())
    };
    let right = dark(&playing, w * 70 / 100, w);
    assert!(
        right < 0.2,
        "the patient's window shows a console: {right:.2} dark at its right ({w}×{h})"
    );
    // The console's window: egui's dark panel with the console in it.
    let (cw, _) = console.dimensions();
    let console_dark = dark(&console, 0, cw);
    assert!(console_dark > 0.5, "console window: {console_dark:.2} dark");
    // The space bar in the console's window stopped the device.
    assert!(
        stopped_by_the_key(&recording(&out)),
        "no emergency stop from the console window"
    );
    // Where the windows went is remembered.
    let layout = WindowLayout::load(&out.join("data"));
    assert!(layout.console_window, "{layout:?}");
    let x = layout.console_position.map_or(0.0, |p| p[0]);
    assert!(
        (x - 1300.0).abs() < 60.0,
        "the console was moved to x = 1300: {layout:?}"
    );
    // And from the patient's window.
    let out = run("two_windows_patient_key", "rehab");
    assert!(
        stopped_by_the_key(&recording(&out)),
        "no emergency stop from the patient's window"
    );
}
