//! A recorded session in Foxglove's well-known schemas, read by the tools a lab already uses, and
//! a running session watched live over Foxglove's WebSocket protocol (issue 20), all through the
//! real `rehab` binary:
//!
//! - `scripts/check_foxglove.py` decodes every Foxglove channel with the standard Python readers
//!   (`mcap`, `mcap-protobuf-support`, `foxglove-schemas-protobuf`) and checks the hand's pose and
//!   the handle's transform against the device states (1e-9 m) and the scene entities against
//!   the game's scenes;
//! - `scripts/check_rerun.py` converts the file with rerun's own MCAP loader (`rerun mcap
//!   convert`) and finds the handle's transform and the hand's pose with one sample per message;
//! - a clock session's file is at most 3.5 MB a minute and verifies (the high-rate streams in
//!   column blocks, the protocol's grids);
//! - `scripts/watch_foxglove_live.py`, a client of the documented protocol (`websockets`),
//!   subscribes to the hand's pose of a running headless session, and to the hand's pose and the
//!   state stream of a device process (`rehab-device --foxglove-live`) running on its own.
//!
//! The Python packages are in the venv `scripts/test` makes (`REHAB_PYTHON`); without it the
//! tests say so and skip, since a clinic's PC need not reach PyPI.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
#![allow(clippy::disallowed_methods)] // Wall-clock timeouts of a test harness.

use rehab_tests::process::{KillOnDrop, device_binary, rehab_binary, serial};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rehab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn python() -> Option<PathBuf> {
    let p = std::env::var_os("REHAB_PYTHON").map(PathBuf::from);
    if p.is_none() {
        eprintln!(
            "REHAB_PYTHON is not set: skipping the Foxglove/rerun reader checks (scripts/test sets it)"
        );
    }
    p
}

fn session(d: &Path, seconds: &str, extra: &[&str]) -> Command {
    let mut cmd = Command::new(rehab_binary());
    cmd.args(["--data-dir", d.to_str().unwrap(), "session", "--headless"])
        .args(["--device", "sim:planar", "--exercise", "clock_planar"])
        .args(["--duration", seconds, "--out"])
        .arg(d.join("session.mcap"))
        .args(extra);
    cmd
}

/// One recorded clock session for the readers' tests.
fn recorded(name: &str) -> PathBuf {
    let d = dir(name);
    let out = session(&d, "6", &[]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    d.join("session.mcap")
}

fn run_python(python: &Path, script: &str, args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(python)
        .arg(repo(script))
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{script}: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn every_foxglove_channel_decodes_with_the_standard_readers_and_matches_the_session() {
    let _turn = serial();
    let Some(python) = python() else { return };
    let file = recorded("foxglove-readers");
    let layout = repo("docs/foxglove/session_layout.json");
    let report = run_python(
        &python,
        "scripts/check_foxglove.py",
        &[file.as_os_str(), "--layout".as_ref(), layout.as_os_str()],
    );
    // About 6 s of poses at 100 Hz, each equal to its device state; the script checks the 10 ms
    // rule exactly against the states' log times, so a loaded machine (states in bursts) gives
    // fewer, never more.
    let poses: usize = report
        .lines()
        .find_map(|l| l.strip_prefix("/foxglove/hand: "))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!((300..=700).contains(&poses), "{report}");
    assert!(report.contains("arm/forearm"), "{report}");
    assert!(report.contains("/foxglove/log: "), "{report}");
    assert!(report.contains("session_layout.json: "), "{report}");
    // And the whole file, every channel, with the generic check.
    let all = run_python(&python, "scripts/check_mcap.py", &[file.as_os_str()]);
    for topic in [
        "/foxglove/scene",
        "/foxglove/transforms",
        "/foxglove/reference",
        "/haptic/tick",
    ] {
        assert!(all.contains(&format!("{topic}: ")), "{topic}: {all}");
    }
}

#[test]
fn rerun_loads_the_handles_transform_and_the_hands_pose_with_every_sample() {
    let _turn = serial();
    let Some(python) = python() else { return };
    let rerun = python.with_file_name("rerun");
    if !rerun.exists() {
        eprintln!(
            "{} is missing: skipping the rerun check (rerun-sdk ships it; scripts/test installs it)",
            rerun.display()
        );
        return;
    }
    let file = recorded("foxglove-rerun");
    let rrd = file.with_extension("rrd");
    let report = run_python(
        &python,
        "scripts/check_rerun.py",
        &[file.as_os_str(), rrd.as_os_str()],
    );
    assert!(report.contains("handle transform: "), "{report}");
    assert!(report.contains("hand pose: "), "{report}");
}

/// Starts `cmd` with `--foxglove-live` among its arguments; the process (killed when dropped)
/// and the address it printed for its live view (`foxglove live: ws://…`).
fn spawn_live(cmd: &mut Command) -> (KillOnDrop, String) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let child = KillOnDrop(child);
    (child, live_url(stdout))
}

/// The address a process printed for its live view (`foxglove live: ws://…`).
fn live_url(stdout: std::process::ChildStdout) -> String {
    let url = BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .find_map(|line| line.strip_prefix("foxglove live: ").map(str::to_owned))
        .expect("the process said where its live view listens");
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}: not on loopback");
    url
}

/// `watch_foxglove_live.py`'s report of `topic` for `seconds`, and its rate (messages/s).
fn watch(python: &Path, url: &str, topic: &str, seconds: &str) -> (String, f64) {
    let report = run_python(
        python,
        "scripts/watch_foxglove_live.py",
        &[url.as_ref(), topic.as_ref(), seconds.as_ref()],
    );
    let rate = report
        .split('(')
        .nth(1)
        .and_then(|r| r.split('/').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or(0.0);
    (report, rate)
}

#[test]
fn a_running_session_is_watched_live_over_foxglove_websocket() {
    let _turn = serial();
    let Some(python) = python() else { return };
    let d = dir("foxglove-live");
    let (_child, url) = spawn_live(&mut session(&d, "12", &["--foxglove-live", "0"]));
    let (report, rate) = watch(&python, &url, "/foxglove/hand", "3");
    assert!(rate >= 50.0, "{report}");
    assert!(report.contains("frame device_base"), "{report}");
}

#[test]
fn a_running_device_process_is_watched_live_over_foxglove_websocket() {
    let _turn = serial();
    let Some(python) = python() else { return };
    // The device process alone, no app: its state, the hand's pose.
    let (_child, url) = spawn_live(
        Command::new(device_binary())
            .args(["--sim", "planar", "--id", "fox-live", "--duration", "20"])
            .args(["--listen", "tcp/127.0.0.1:0", "--foxglove-live", "0"]),
    );
    let (report, rate) = watch(&python, &url, "/foxglove/hand", "2");
    assert!(rate >= 50.0, "{report}");
    assert!(report.contains("frame device_base"), "{report}");
    // Every state sample the loop publishes (1 kHz), decoded with the advertised ROS 2 definition.
    let (report, rate) = watch(&python, &url, "/device/state", "2");
    assert!(rate >= 500.0, "{report}");
    assert!(report.contains("version 2, dof 3"), "{report}");
}

#[test]
fn a_ward_station_device_keeps_the_live_view_on_loopback() {
    let d = dir("foxglove-ward-device");
    let config = d.join("ward.json5");
    std::fs::write(&config, "{}").unwrap();
    let out = Command::new(device_binary())
        .args(["--sim", "planar", "--duration", "2", "--zenoh-config"])
        .arg(&config)
        .args(["--foxglove-live", "0.0.0.0:0"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("loopback only"), "{stderr}");
}

#[test]
fn a_ward_station_keeps_the_live_view_on_loopback() {
    let d = dir("foxglove-ward");
    let config = d.join("ward.json5");
    std::fs::write(&config, "{}").unwrap();
    // The zenoh options are the window's (before the subcommand).
    let out = Command::new(rehab_binary())
        .arg("--zenoh-config")
        .arg(&config)
        .args(["--data-dir", d.to_str().unwrap(), "session", "--headless"])
        .args(["--device", "sim:planar", "--exercise", "clock_planar"])
        .args(["--duration", "2", "--out"])
        .arg(d.join("session.mcap"))
        .args(["--foxglove-live", "0.0.0.0:0"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("loopback only"), "{stderr}");
    assert!(
        !d.join("session.mcap").exists(),
        "refused before the session"
    );
}

#[test]
fn the_live_address_is_checked_before_the_session() {
    let d = dir("foxglove-bad-addr");
    let out = session(&d, "2", &["--foxglove-live", "here:there"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("--foxglove-live here:there"), "{stderr}");
}

/// The goal of issue 20: a clock session's recording, with every channel `--verify` needs (every
/// state, tick and command, in column blocks) and the Foxglove channels, takes at most 3.5 MB a
/// minute (11–12 MB before the blocks and the grids), and still verifies bit for bit.
#[test]
fn a_clock_sessions_recording_is_at_most_3_5_mb_a_minute_and_verifies() {
    let _turn = serial();
    let d = dir("recording-size");
    let seconds = 20.0;
    let out = session(&d, "20", &[]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = d.join("session.mcap");
    let bytes = std::fs::metadata(&file).unwrap().len() as f64;
    let per_minute = bytes / seconds * 60.0 / 1e6;
    assert!(
        per_minute <= 3.5,
        "{per_minute:.2} MB a minute ({bytes} bytes in {seconds} s)"
    );
    let verify = Command::new(rehab_binary())
        .args(["replay", "--verify"])
        .arg(&file)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&verify.stdout).into_owned();
    assert!(
        verify.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&verify.stderr)
    );
    // Every tick of the 20 s came back from the blocks (the per-message previews hold a tenth).
    let ticks: u64 = said
        .split_whitespace()
        .skip_while(|w| *w != "verified")
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(ticks >= 15_000, "{said}");
    assert!(said.contains("bit for bit"), "{said}");
}
