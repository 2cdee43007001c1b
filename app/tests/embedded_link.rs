//! The link between the app and the device it embeds (issue 22), through the real processes: a
//! headless session on `sim:planar` starts `rehab device`, which listens on a Unix-domain socket in
//! a directory of mode 0700, owns no listening TCP socket at all, and the directory is gone once
//! the session has ended. Linux only (it reads /proc).
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The test waits for the child process by the wall clock.
#![allow(clippy::disallowed_methods)]

use std::os::unix::fs::PermissionsExt as _;
use std::path::PathBuf;
use std::process::{Command, Stdio};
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

#[test]
fn the_embedded_device_listens_on_a_private_unix_socket_only() {
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("embedded_link");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let app = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args([
            "session",
            "--headless",
            "--device",
            "sim:planar",
            "--patient",
            "healthy",
        ])
        .args(["--exercise", "clock_planar", "--duration", "6"])
        .arg("--out")
        .arg(tmp.join("session.mcap"))
        .arg("--data-dir")
        .arg(tmp.join("data"))
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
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
    let out = app.wait_with_output().unwrap();
    let log = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{log}");
    let dir = checked.unwrap_or_else(|| panic!("never saw the embedded device listening:\n{log}"));
    assert!(!dir.exists(), "{} left behind", dir.display());
}
