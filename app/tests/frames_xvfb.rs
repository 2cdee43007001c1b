//! The window on a PC without a GPU (issue 22), through the real `rehab` binary under Xvfb: Mesa's
//! llvmpipe threads, which draw the frames, are put under `SCHED_IDLE` when the window opens (and
//! left alone with `--rasteriser-priority normal`), the real-time haptic thread is not, and
//! `--frame-profile` logs where the window thread's time went, phase by phase.
//! Needs `xvfb-run` and Mesa's Vulkan drivers (`scripts/test` installs them); Linux only.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The test waits for the window's threads by the wall clock.
#![allow(clippy::disallowed_methods)]

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "support/procfs.rs"]
mod procfs;

/// `SCHED_IDLE` in Linux's `sched.h`.
const SCHED_IDLE: u32 = 5;

/// The scheduling policy of each thread of process `pid`, by thread name.
fn thread_policies(pid: u32) -> Vec<(String, u32)> {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for task in tasks.flatten() {
        let Ok(stat) = std::fs::read_to_string(task.path().join("stat")) else {
            continue;
        };
        // "tid (comm) state ppid …": the fields after the name's closing parenthesis, from the
        // state (field 3); the policy is field 41.
        let Some((head, rest)) = stat.rsplit_once(')') else {
            continue;
        };
        let name = head.split_once('(').map_or("", |(_, n)| n).to_owned();
        if let Some(policy) = rest
            .split_whitespace()
            .nth(41 - 3)
            .and_then(|p| p.parse().ok())
        {
            out.push((name, policy));
        }
    }
    out
}

/// The `rehab` process whose command line names `data_dir` (xvfb-run's child).
fn rehab_pid(data_dir: &Path) -> Option<u32> {
    let want = data_dir.to_string_lossy().into_owned();
    procfs::pids().into_iter().find(|&pid| {
        let args = procfs::cmdline(pid);
        let is_rehab = args.first().is_some_and(|a| a.ends_with("/rehab"));
        is_rehab && args.contains(&want) && !args.iter().any(|a| a == "device")
    })
}

/// Runs the window for `seconds` with `extra` arguments; returns the policies of its llvmpipe and
/// haptic threads once both exist (None: no llvmpipe thread appeared: a GPU) and the log.
fn run_window(extra: &[&str], seconds: f64) -> (Option<Vec<(String, u32)>>, String) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("frames_xvfb")
        .join(extra.join("_").replace('-', ""));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("data");
    let log = std::fs::File::create(dir.join("log")).unwrap();
    let mut child = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_rehab"))
        .args(["--autostart", "--exercise", "maze_large", "--no-record"])
        .args(["--quit-after", &seconds.to_string()])
        .arg("--data-dir")
        .arg(&data)
        .args(extra)
        .env("REHAB_AUDIO", "off")
        .env("RUST_LOG", "info")
        .stdout(log.try_clone().unwrap())
        .stderr(log)
        .stdin(Stdio::null())
        .spawn()
        .expect("xvfb-run is needed for the window test (Debian package xvfb; scripts/test installs it)");
    let started = Instant::now();
    let mut seen = None;
    // The rasteriser's threads exist once the window's adapter is open; the priority is set
    // right after, before the first frame: look until the haptic thread runs (a session started).
    while started.elapsed() < Duration::from_secs_f64(seconds) && seen.is_none() {
        std::thread::sleep(Duration::from_millis(200));
        let Some(pid) = rehab_pid(&data) else {
            continue;
        };
        let threads = thread_policies(pid);
        let wanted: Vec<_> = threads
            .into_iter()
            .filter(|(n, _)| n.starts_with("llvmpipe-") || n == "haptic")
            .collect();
        if wanted.iter().any(|(n, _)| n == "haptic") {
            seen = Some(wanted);
        }
    }
    let status = child.wait().unwrap();
    let log = std::fs::read_to_string(dir.join("log")).unwrap_or_default();
    assert!(status.success(), "rehab failed: {status}\n{log}");
    let seen = seen.filter(|t| t.iter().any(|(n, _)| n.starts_with("llvmpipe-")));
    (seen, log)
}

#[test]
fn the_rasteriser_yields_to_the_haptic_thread_and_the_frames_are_profiled() {
    let (threads, log) = run_window(&["--frame-profile"], 8.0);
    let Some(threads) = threads else {
        eprintln!("skipped: no llvmpipe thread (the window has a GPU); log:\n{log}");
        return;
    };
    for (name, policy) in &threads {
        if name == "haptic" {
            assert_ne!(
                *policy, SCHED_IDLE,
                "the haptic thread must not be idle: {threads:?}"
            );
        } else {
            assert_eq!(
                *policy, SCHED_IDLE,
                "{name} is not SCHED_IDLE: {threads:?}\n{log}"
            );
        }
    }
    assert!(
        log.contains("the CPU rasteriser's threads yield to the haptics"),
        "{log}"
    );
    // The frame profile: the app's own phases, timed on the window's thread (the report leaves
    // out a phase under 0.2 ms a frame; the console, with its plots, is always above that).
    let profile = log
        .split("frame profile:")
        .nth(1)
        .unwrap_or_else(|| panic!("no frame profile in the log:\n{log}"));
    for phase in [
        "frames, mean interval",
        "frame.console:",
        "frame.plots:",
        "outside any span:",
    ] {
        assert!(
            profile.contains(phase),
            "{phase} missing from the profile:\n{profile}"
        );
    }

    // Left as they are when asked.
    let (threads, log) = run_window(&["--rasteriser-priority", "normal"], 6.0);
    let threads = threads.unwrap_or_else(|| panic!("no llvmpipe thread the second time:\n{log}"));
    assert!(
        threads.iter().all(|(_, p)| *p != SCHED_IDLE),
        "--rasteriser-priority normal: {threads:?}"
    );
    assert!(
        !log.contains("frame profile:"),
        "profiled without --frame-profile"
    );
}
