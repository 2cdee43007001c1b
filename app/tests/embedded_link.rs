//! The link between the app and the device it embeds (issue 22), through the real processes: a
//! headless session on `sim:planar` starts `rehab device`, which listens on a Unix-domain socket in
//! a directory of mode 0700, owns no listening TCP socket at all, and the directory is gone once
//! the session has ended; the app's haptic thread and the device's control loop run under
//! `SCHED_FIFO` where the system grants it. Linux only (it reads /proc).
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The test waits for the child process by the wall clock.
#![allow(clippy::disallowed_methods)]

use std::os::unix::fs::PermissionsExt as _;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[path = "support/procfs.rs"]
mod procfs;
use procfs::cmdline;

/// The children of process `parent` (from each process's stat: field 4 is the parent).
fn children(parent: u32) -> Vec<u32> {
    procfs::pids()
        .into_iter()
        .filter(|pid| {
            let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
                return false;
            };
            let ppid = stat
                .rsplit_once(')')
                .and_then(|(_, rest)| rest.split_whitespace().nth(1))
                .and_then(|p| p.parse::<u32>().ok());
            ppid == Some(parent)
        })
        .collect()
}

/// The socket inodes process `pid` holds open.
fn socket_inodes(pid: u32) -> Vec<String> {
    let Ok(fds) = std::fs::read_dir(format!("/proc/{pid}/fd")) else {
        return Vec::new();
    };
    fds.flatten()
        .filter_map(|fd| std::fs::read_link(fd.path()).ok())
        .filter_map(|l| {
            let l = l.to_string_lossy().into_owned();
            l.strip_prefix("socket:[")
                .and_then(|s| s.strip_suffix(']'))
                .map(str::to_owned)
        })
        .collect()
}

/// The inodes of the listening TCP sockets (IPv4 and IPv6) of this network namespace.
fn tcp_listen_inodes() -> Vec<String> {
    let mut out = Vec::new();
    for table in ["/proc/net/tcp", "/proc/net/tcp6"] {
        let Ok(text) = std::fs::read_to_string(table) else {
            continue;
        };
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split_whitespace().collect();
            // st 0A: LISTEN; the inode is the tenth field.
            if f.get(3) == Some(&"0A")
                && let Some(inode) = f.get(9)
            {
                out.push((*inode).to_owned());
            }
        }
    }
    out
}

/// Starts `rehab session --headless` on `sim:planar` (a healthy virtual patient, the planar
/// clock) for `seconds`, with `extra` arguments, recording under a folder `name` of its own.
fn start_session(name: &str, seconds: &str, extra: &[&str]) -> Child {
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["session", "--headless", "--device", "sim:planar"])
        .args(["--patient", "healthy", "--exercise", "clock_planar"])
        .args(["--duration", seconds])
        .args(extra)
        .arg("--out")
        .arg(tmp.join("session.mcap"))
        .arg("--data-dir")
        .arg(tmp.join("data"))
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for the session to end, checks it succeeded and returns what it printed.
fn finish(app: Child) -> String {
    let out = app.wait_with_output().unwrap();
    let log = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{log}");
    log
}

#[test]
fn the_embedded_device_listens_on_a_private_unix_socket_only() {
    let app = start_session("embedded_link", "6", &[]);
    let started = Instant::now();
    let mut checked: Option<PathBuf> = None;
    while started.elapsed() < Duration::from_secs(5) && checked.is_none() {
        std::thread::sleep(Duration::from_millis(200));
        let Some(device) = children(app.id())
            .into_iter()
            .find(|&c| cmdline(c).iter().any(|a| a == "device"))
        else {
            continue;
        };
        let args = cmdline(device);
        let listen = args
            .iter()
            .skip_while(|a| *a != "--listen")
            .nth(1)
            .cloned()
            .unwrap_or_default();
        let path = listen
            .strip_prefix("unixsock-stream/")
            .unwrap_or_else(|| panic!("the embedded device listens on {listen:?}: {args:?}"));
        let socket = PathBuf::from(path);
        // Its socket exists once it listens: then check what it holds.
        if !socket.exists() {
            continue;
        }
        let dir = socket.parent().unwrap().to_owned();
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700, "{}", dir.display());
        let listening = tcp_listen_inodes();
        let open: Vec<_> = socket_inodes(device)
            .into_iter()
            .filter(|i| listening.contains(i))
            .collect();
        assert!(
            open.is_empty(),
            "the embedded device listens on TCP: inodes {open:?}"
        );
        checked = Some(dir);
    }
    let log = finish(app);
    let dir = checked.unwrap_or_else(|| panic!("never saw the embedded device listening:\n{log}"));
    assert!(!dir.exists(), "{} left behind", dir.display());
}

/// A thread's scheduling policy and real-time priority.
type Policy = (u32, u32);

/// The threads of process `pid`: each one's name and its `/proc/<pid>/task/<tid>` directory.
fn tasks(pid: u32) -> Vec<(String, PathBuf)> {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    tasks
        .flatten()
        .filter_map(|task| {
            let comm = std::fs::read_to_string(task.path().join("comm")).ok()?;
            Some((comm.trim_end().to_owned(), task.path()))
        })
        .collect()
}

/// The names of `pid`'s threads.
fn thread_names(pid: u32) -> Vec<String> {
    tasks(pid).into_iter().map(|(name, _)| name).collect()
}

/// The scheduling policy (0 normal, 1 `SCHED_FIFO`, 5 `SCHED_IDLE`) and real-time priority of
/// the threads of process `pid` named `name` (from each task's stat: fields 41 and 40).
fn thread_policies(pid: u32, name: &str) -> Vec<Policy> {
    tasks(pid)
        .into_iter()
        .filter(|(comm, _)| comm == name)
        .filter_map(|(_, task)| {
            let stat = std::fs::read_to_string(task.join("stat")).ok()?;
            let (_, rest) = stat.rsplit_once(')')?;
            let fields: Vec<&str> = rest.split_whitespace().collect();
            // `rest` starts at field 3.
            Some((fields.get(38)?.parse().ok()?, fields.get(37)?.parse().ok()?))
        })
        .collect()
}

/// Whether this process may ask for `SCHED_FIFO` at priority 10, as its children inherit: it
/// holds `CAP_SYS_NICE` (root, as CI runs) or its `RLIMIT_RTPRIO` is at least 10.
fn may_run_fifo() -> bool {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let cap_eff = status
        .lines()
        .find_map(|l| l.strip_prefix("CapEff:"))
        .and_then(|v| u64::from_str_radix(v.trim(), 16).ok())
        .unwrap_or(0);
    let limits = std::fs::read_to_string("/proc/self/limits").unwrap();
    let rtprio = limits
        .lines()
        .find(|l| l.starts_with("Max realtime priority"))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|v| v.parse::<u64>().ok())
        .unwrap_or(0);
    cap_eff & (1 << 23) != 0 || rtprio >= 10
}

/// A headless session with `extra` arguments; returns the (policy, priority) seen of the app's
/// haptic thread and of the embedded device's control loop while it ran, and its output.
fn session_threads(name: &str, extra: &[&str]) -> (Vec<Policy>, Vec<Policy>, String) {
    let app = start_session(name, "5", extra);
    let started = Instant::now();
    let (mut haptic, mut control) = (Vec::new(), Vec::new());
    while started.elapsed() < Duration::from_secs(4) && (haptic.is_empty() || control.is_empty()) {
        std::thread::sleep(Duration::from_millis(200));
        haptic = thread_policies(app.id(), "haptic");
        control = children(app.id())
            .into_iter()
            .flat_map(|c| thread_policies(c, "control-loop"))
            .collect();
    }
    (haptic, control, finish(app))
}

#[test]
fn the_haptic_thread_and_the_device_loop_run_sched_fifo_where_the_system_grants_it() {
    let (haptic, control, log) = session_threads("realtime_default", &[]);
    assert_eq!(haptic.len(), 1, "the haptic thread: {haptic:?}\n{log}");
    assert_eq!(control.len(), 1, "the control loop: {control:?}\n{log}");
    // The summary puts the device loop's late ticks beside the haptic thread's, as the device
    // process published them (a 5 s session: thousands of its 1 kHz ticks).
    let device_ticks: u64 = log
        .lines()
        .find_map(|l| l.strip_prefix("device loop: "))
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(device_ticks > 2000, "{log}");
    if may_run_fifo() {
        assert_eq!(haptic, [(1, 10)], "{log}");
        assert_eq!(control, [(1, 10)], "{log}");
        assert!(
            log.contains("overruns") && log.contains("SCHED_FIFO"),
            "{log}"
        );
    } else {
        // Refused: both run on at their normal priority, and the log says so.
        assert_eq!(haptic, [(0, 0)], "{log}");
        assert_eq!(control, [(0, 0)], "{log}");
        assert!(log.contains("refused SCHED_FIFO"), "{log}");
        assert!(log.contains("normal priority"), "{log}");
    }
    // Asked not to: the haptic thread stays in the normal class whatever the system allows.
    let (haptic, _, log) = session_threads("realtime_normal", &["--haptic-priority", "normal"]);
    assert_eq!(haptic, [(0, 0)], "{log}");
    assert!(log.contains("normal priority"), "{log}");
}

#[test]
fn the_app_and_its_device_run_zenoh_with_no_separate_receive_and_transmit_threads() {
    // `zenoh_config::STATION_ZENOH_RUNTIME`: the links' rx and tx tasks on the network runtime,
    // so neither process has zenoh's `rx-N` / `tx-N` worker threads (zenoh's own layout has both).
    let app = start_session("zenoh_runtime", "4", &[]);
    let started = Instant::now();
    let running = |own: &[String], device: &[String]| {
        own.iter().any(|n| n == "haptic") && device.iter().any(|n| n == "control-loop")
    };
    let (mut own, mut device) = (Vec::new(), Vec::new());
    while started.elapsed() < Duration::from_secs(3) && !running(&own, &device) {
        std::thread::sleep(Duration::from_millis(200));
        own = thread_names(app.id());
        device = children(app.id())
            .into_iter()
            .flat_map(thread_names)
            .collect();
    }
    let log = finish(app);
    assert!(running(&own, &device), "{own:?} {device:?}\n{log}");
    for (who, names) in [("the app", &own), ("the device", &device)] {
        assert!(
            names.iter().any(|n| n.starts_with("net-")),
            "{who}: {names:?}\n{log}"
        );
        assert!(
            !names
                .iter()
                .any(|n| n.starts_with("rx-") || n.starts_with("tx-")),
            "{who}: {names:?}\n{log}"
        );
    }
}
