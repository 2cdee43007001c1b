//! The Unix-domain socket of a station's embedded device: a directory of its own, made fresh.

use super::UNIXSOCK;
use std::path::PathBuf;

/// A Unix-domain socket endpoint in a directory of its own that only this user may enter (mode
/// 0700, under `$XDG_RUNTIME_DIR` where set, else the temporary directory): the link between a
/// station's app and the device it embeds. The directory, and the socket in it, go when this is
/// dropped.
#[derive(Debug)]
pub struct LocalSocket {
    dir: PathBuf,
    /// The endpoint, `unixsock-stream//DIR/device.sock`.
    pub endpoint: String,
}

/// The counter in [`LocalSocket`]'s directory names.
static LOCAL_SOCKET_COUNTER: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

/// How many names [`LocalSocket::new`] tries before it gives up.
const LOCAL_SOCKET_ATTEMPTS: u32 = 64;

impl LocalSocket {
    /// Creates the directory for a socket named after `name` (and this process and a counter),
    /// a new one of its own (0700): a name already taken — a directory a killed process left
    /// behind under the same process id, or anyone's — is passed over for the next, never
    /// reused.
    #[cfg(unix)]
    pub fn new(name: &str) -> std::io::Result<Self> {
        use std::os::unix::fs::DirBuilderExt as _;
        use std::sync::atomic::Ordering;
        let base = base_directory();
        for _ in 0..LOCAL_SOCKET_ATTEMPTS {
            let dir = base.join(format!(
                "rehab-{name}-{}-{}",
                std::process::id(),
                LOCAL_SOCKET_COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
                Ok(()) => {
                    let endpoint = format!("{UNIXSOCK}/{}", dir.join("device.sock").display());
                    return Ok(Self { dir, endpoint });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => {
                    return Err(std::io::Error::new(
                        e.kind(),
                        format!("{}: {e}", dir.display()),
                    ));
                }
            }
        }
        Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            format!(
                "{LOCAL_SOCKET_ATTEMPTS} socket directory names taken in {} (rehab-{name}-{}-N)",
                base.display(),
                std::process::id()
            ),
        ))
    }

    /// Unix-domain sockets are not available here.
    #[cfg(not(unix))]
    pub fn new(_name: &str) -> std::io::Result<Self> {
        Err(std::io::Error::other(
            "no Unix-domain sockets on this system",
        ))
    }
}

/// Where the socket directories go: `$XDG_RUNTIME_DIR` where it is a directory, else the
/// temporary directory.
#[cfg(unix)]
fn base_directory() -> PathBuf {
    std::env::var_os("XDG_RUNTIME_DIR")
        .map(PathBuf::from)
        .filter(|p| p.is_dir())
        .unwrap_or_else(std::env::temp_dir)
}

impl Drop for LocalSocket {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directories that a killed process with this process id left behind, under the names the
    /// next sockets would take, are passed over, neither reused nor in the way.
    #[cfg(unix)]
    #[test]
    fn a_socket_directory_left_behind_under_the_same_name_is_passed_over() {
        use std::sync::atomic::Ordering;
        let base = base_directory();
        let next = LOCAL_SOCKET_COUNTER.load(Ordering::Relaxed);
        let stale: Vec<PathBuf> = (next..next + 8)
            .map(|n| base.join(format!("rehab-stale-{}-{n}", std::process::id())))
            .collect();
        for dir in &stale {
            std::fs::create_dir_all(dir).unwrap();
        }
        let socket = LocalSocket::new("stale");
        for dir in &stale {
            std::fs::remove_dir_all(dir).unwrap();
        }
        let socket = socket.unwrap();
        assert!(!stale.contains(&socket.dir), "{}", socket.dir.display());
        assert!(socket.dir.is_dir());
    }
}
