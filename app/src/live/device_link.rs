//! The app's link to its device: either the **embedded** simulated device (the default: this very
//! program started again as `rehab device --sim <profile> --patient <preset>`, a child process
//! listening on a free loopback port, stopped when the app exits) or a device that is already
//! running, reached by id through zenoh (locally, or through a router).

use rehab_device::client::{DeviceClient, DeviceStreams};
use rehab_device::profile::DeviceProfile;
use rehab_device::zenoh_config::ZenohArgs;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// How long to wait for a device to appear.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(15);

/// Errors of the link.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The child process could not start.
    #[error("starting the embedded device ({command}): {source}")]
    Spawn {
        /// The command line.
        command: String,
        /// Cause.
        source: std::io::Error,
    },
    /// No free port, or no directory for the socket.
    #[error("finding a free loopback port or a socket directory for the embedded device: {0}")]
    Port(std::io::Error),
    /// zenoh or the device did not answer.
    #[error("device {id:?}: {message}")]
    Device {
        /// Device id.
        id: String,
        /// What failed.
        message: String,
    },
}

/// A device process this app started; killed and reaped when dropped.
#[derive(Debug)]
pub struct EmbeddedDevice {
    child: Child,
    /// The Unix-domain socket it listens on, in a private directory removed after the child
    /// (fields drop after `Drop::drop` has killed it); None where it listens on loopback TCP.
    _socket: Option<rehab_device::zenoh_config::LocalSocket>,
    /// Its id.
    pub id: String,
    /// Where it listens.
    pub endpoint: String,
}

impl EmbeddedDevice {
    /// Starts `rehab device --sim <profile>` (this executable) with a virtual patient, joined to
    /// the ward of the station configuration `ward` if given, with the EMG montage `emg` on the
    /// patient if given.
    pub fn start(
        profile: &str,
        patient: Option<&str>,
        id: &str,
        ward: Option<&std::path::Path>,
        emg: Option<&std::path::Path>,
    ) -> Result<Self, LinkError> {
        // A Unix-domain socket where there are any: the lower round trip of the two on one
        // machine (BENCHMARKS.md, issue 22), and reachable only by this user.
        let (socket, endpoint) = if cfg!(unix) {
            let socket =
                rehab_device::zenoh_config::LocalSocket::new("device").map_err(LinkError::Port)?;
            let endpoint = socket.endpoint.clone();
            (Some(socket), endpoint)
        } else {
            let port = rehab_device::zenoh_config::free_loopback_port().map_err(LinkError::Port)?;
            (None, format!("tcp/127.0.0.1:{port}"))
        };
        let exe = std::env::current_exe().map_err(|source| LinkError::Spawn {
            command: "rehab device".into(),
            source,
        })?;
        let mut command = Command::new(&exe);
        command
            .args([
                "device", "--sim", profile, "--id", id, "--listen", &endpoint,
            ])
            .arg("--exit-with-parent")
            .stdin(Stdio::null())
            .stdout(Stdio::null());
        if let Some(p) = patient {
            command.args(["--patient", p]);
        }
        if let Some(w) = ward {
            command.arg("--ward").arg(w);
        }
        if let Some(m) = emg {
            command.arg("--emg").arg(m);
        }
        let child = command.spawn().map_err(|source| LinkError::Spawn {
            command: format!("{} device --sim {profile}", exe.display()),
            source,
        })?;
        Ok(Self {
            child,
            _socket: socket,
            id: id.to_owned(),
            endpoint,
        })
    }
}

impl Drop for EmbeddedDevice {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A connected device.
pub struct DeviceLink {
    /// The client (shared with the haptic thread).
    pub client: std::sync::Arc<DeviceClient>,
    /// The device's profile.
    pub profile: DeviceProfile,
    /// The embedded device, if this app started it.
    pub embedded: Option<EmbeddedDevice>,
    /// The device's EMG montage, if it acquires EMG.
    pub emg_montage: Option<rehab_device::emg::EmgMontage>,
}

impl std::fmt::Debug for DeviceLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DeviceLink")
            .field("id", &self.client.keys().id)
            .field("profile", &self.profile.name)
            .field("embedded", &self.embedded)
            .finish()
    }
}

/// Where the device is.
#[derive(Debug, Clone)]
pub enum DeviceChoice {
    /// Start a simulated device with this profile and virtual patient.
    Embedded {
        /// Profile name or file.
        profile: String,
        /// Patient preset.
        patient: Option<String>,
        /// The station's ward configuration (`station-ID.json5`): the device joins the ward
        /// through its router, with the station's name as its id.
        ward: Option<std::path::PathBuf>,
        /// Surface EMG electrodes on the simulated patient: a montage file (`--emg`).
        emg: Option<std::path::PathBuf>,
    },
    /// Connect to a running device with this id through these zenoh options.
    Remote {
        /// Device id.
        id: String,
        /// zenoh options (endpoints, mode).
        zenoh: ZenohArgs,
    },
}

/// The station a ward configuration is for (its certificate's name), checked as the device
/// will check it.
fn station_of(path: &std::path::Path) -> Result<String, LinkError> {
    use rehab_device::ward::{Role, configs};
    let what = format!("--ward {}", path.display());
    let fail = |message: String| LinkError::Device {
        id: "embedded".into(),
        message,
    };
    let config = configs::read_config(path).map_err(|e| fail(e.to_string()))?;
    configs::check_member(&config, &what, (Role::Station, None)).map_err(|e| fail(e.to_string()))
}

/// Connects (starting the embedded device first if asked).
pub fn connect(choice: &DeviceChoice) -> Result<(DeviceLink, DeviceStreams), LinkError> {
    let (embedded, id, zenoh) = match choice {
        DeviceChoice::Embedded {
            profile,
            patient,
            ward,
            emg,
        } => {
            let id = match ward {
                Some(path) => station_of(path)?,
                None => format!("embedded-{}", std::process::id()),
            };
            let device = EmbeddedDevice::start(
                profile,
                patient.as_deref(),
                &id,
                ward.as_deref(),
                emg.as_deref(),
            )?;
            let zenoh = ZenohArgs::client_of(&device.endpoint);
            (Some(device), id, zenoh)
        }
        DeviceChoice::Remote { id, zenoh } => (None, id.clone(), zenoh.clone()),
    };
    let fail = |message: String| LinkError::Device {
        id: id.clone(),
        message,
    };
    let config = zenoh.config().map_err(|e| fail(e.to_string()))?;
    let (client, streams) = DeviceClient::connect(config, &id).map_err(|e| fail(e.to_string()))?;
    client.wait_alive(CONNECT_TIMEOUT).map_err(|e| {
        fail(format!(
            "{e} (is it running? an embedded device is started by `rehab` itself)"
        ))
    })?;
    let profile = client
        .profile(CONNECT_TIMEOUT)
        .map_err(|e| fail(e.to_string()))?;
    // A device that answers no montage (an older one) is taken as one without EMG, and said.
    let emg_montage = client.emg_montage(CONNECT_TIMEOUT).unwrap_or_else(|e| {
        tracing::warn!(device = %id, "no EMG montage from the device ({e}): recording no EMG");
        None
    });
    Ok((
        DeviceLink {
            client: std::sync::Arc::new(client),
            profile,
            embedded,
            emg_montage,
        },
        streams,
    ))
}
