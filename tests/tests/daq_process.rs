//! The amplifier is off on every way out of a `rehab-device --driver …` process: the DAQ
//! emulator runs in this test (a T7 wired to the simulated planar_xy robot), the device process
//! drives it over Modbus TCP, a zenoh client arms it so the enable line (DIO12) is on, and then
//! the process ends — by its `--duration`, by SIGTERM, by `kill -9`, or stays up through a DAQ
//! request-timeout fault. Each time the emulator's registers are read back: the enable line must
//! be off and every DAC at its centre voltage (zero force). `kill -9` leaves nobody to switch off:
//! there the T7's own hardware watchdog, configured by the driver at start, must do it.

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::disallowed_methods)] // Wall-clock timeouts of a test harness.

use rehab_device::client::{DeviceClient, DeviceStreams};
use rehab_device::control_loop::SafetyState;
use rehab_device::daq::emulator::{DaqEmulator, EmulatorConfig, EmulatorFault};
use rehab_device::daq::io_map::IoMap;
use rehab_device::profile::{DeviceProfile, default_profile_dir};
use rehab_device::protocol::ControlAction;
use rehab_device::zenoh_config::ZenohArgs;
use rehab_tests::process::{device_binary, free_port, kill_and_reap, serial};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Rig {
    emulator: DaqEmulator,
    map: IoMap,
    device: Child,
    client: std::sync::Arc<DeviceClient>,
    streams: DeviceStreams,
}

/// Keeps the device armed from a thread (heartbeats and a proxy pulling the handle off centre,
/// so the DAC is away from its centre) until dropped.
struct Keeper {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Keeper {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        kill_and_reap(&mut self.device);
    }
}

/// The emulator, the device process driving it (with `extra` arguments) and a client.
fn rig(name: &str, extra: &[&str]) -> Rig {
    let profile = DeviceProfile::find("planar_xy", &default_profile_dir()).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/io/t7_planar_xy.toml");
    let map = IoMap::from_file(&shipped).unwrap();
    let emulator = DaqEmulator::start(EmulatorConfig {
        profile,
        map: map.clone(),
        patient: None,
        seed: 9,
        listen: "127.0.0.1:0".parse().unwrap(),
    })
    .unwrap();
    // A request timeout for a loaded 2-core CI machine (the shipped 5 ms is for a T7 on its own
    // Ethernet link); the fault test delays answers well past it.
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("daq_process");
    std::fs::create_dir_all(&dir).unwrap();
    let io = dir.join(format!("{name}.toml"));
    let mut ci_map = map.clone();
    ci_map.daq.request_timeout = 0.05;
    ci_map.write(&io).unwrap();
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let id = format!("daq-{name}-{port}");
    let device = Command::new(device_binary())
        .arg("--driver")
        .arg(format!("modbus-tcp://{}", emulator.addr()))
        .args(["--profile", "planar_xy", "--io"])
        .arg(&io)
        .args(["--id", &id, "--listen", &endpoint])
        .args(extra)
        .env("RUST_LOG", "info")
        .env(
            "REHAB_ASSETS",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../assets"),
        )
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let (client, streams) =
        DeviceClient::connect(ZenohArgs::client_of(&endpoint).config().unwrap(), &id).unwrap();
    client.wait_alive(Duration::from_secs(30)).unwrap();
    Rig {
        emulator,
        map,
        device,
        client: std::sync::Arc::new(client),
        streams,
    }
}

impl Rig {
    /// (enable line on, every DAC in use at its centre voltage)
    fn outputs(&self) -> (bool, bool) {
        let (enabled, dacs) = self.emulator.outputs(&self.map);
        let centred = self.map.axis.iter().all(|a| {
            let v = dacs[usize::from(a.amplifier.dac)];
            (f64::from(v) - a.amplifier.centre_volts).abs() < 1e-3
        });
        (enabled, centred)
    }

    /// Arms the device and keeps it armed until the keeper is dropped; checks the amplifier is
    /// on and the DAC off centre.
    fn arm(&self) -> Keeper {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let client = self.client.clone();
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("keeper".into())
            .spawn(move || {
                let mut proxy = rehab_device::protocol::ProxyCommandMsg {
                    version: rehab_device::protocol::PROTOCOL_VERSION,
                    plane_count: 0,
                    sequence: 1,
                    position: [0.05, 0.0, 0.0, 0.0, 0.0, 0.0],
                    velocity: [0.0; 6],
                    coupling_stiffness: 300.0,
                    coupling_damping: 5.0,
                    planes: [rehab_device::protocol::PlaneMsg::default(); 4],
                };
                while !flag.load(std::sync::atomic::Ordering::Relaxed) {
                    proxy.sequence += 1;
                    let _ = client.heartbeat(proxy.sequence);
                    let _ = client.send_proxy(&proxy);
                    std::thread::sleep(Duration::from_millis(2));
                }
            })
            .unwrap();
        let keeper = Keeper {
            stop,
            thread: Some(thread),
        };
        std::thread::sleep(Duration::from_millis(50));
        self.client.control(ControlAction::Arm).unwrap();
        assert!(
            self.saw_state(SafetyState::Armed, 10.0),
            "the device did not arm"
        );
        // The DAC leaves its centre once the coupling pulls; on a loaded machine a late heartbeat
        // can drop the device to idle for a moment (the keeper re-arms it), so wait for it.
        let deadline = Instant::now() + Duration::from_secs(5);
        let mut outputs = self.outputs();
        while outputs != (true, false) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
            if !self.saw_state(SafetyState::Armed, 0.05) {
                let _ = self.client.control(ControlAction::Arm);
            }
            outputs = self.outputs();
        }
        assert_eq!(outputs, (true, false), "armed: enable on, DAC off centre");
        keeper
    }

    /// Whether the device published `state` within `seconds`.
    fn saw_state(&self, state: SafetyState, seconds: f64) -> bool {
        let end = Instant::now() + Duration::from_secs_f64(seconds);
        while Instant::now() < end {
            if self
                .streams
                .state
                .try_iter()
                .any(|s| s.safety_state == state as u8)
            {
                return true;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        false
    }

    /// Waits up to `seconds` for the amplifier to be off with every DAC at centre.
    fn switched_off_within(&self, seconds: f64) -> bool {
        let end = Instant::now() + Duration::from_secs_f64(seconds);
        while Instant::now() < end {
            if self.outputs() == (false, true) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        false
    }
}

#[test]
fn a_clean_exit_switches_the_amplifier_off() {
    let _turn = serial();
    let mut rig = rig("duration", &["--duration", "5"]);
    let _keeper = rig.arm();
    // Still armed and commanded when the duration ends.
    let status = rig.device.wait().unwrap();
    assert!(status.success(), "{status}");
    assert_eq!(rig.outputs(), (false, true), "after a clean exit");
    assert_eq!(
        rig.emulator.watchdog_trips(),
        0,
        "the driver did it, not the watchdog"
    );
}

#[test]
fn sigterm_switches_the_amplifier_off() {
    let _turn = serial();
    for signal in [
        nix::sys::signal::Signal::SIGTERM,
        nix::sys::signal::Signal::SIGINT,
    ] {
        let mut rig = rig("sigterm", &["--duration", "60"]);
        let _keeper = rig.arm();
        let pid = nix::unistd::Pid::from_raw(rig.device.id() as i32);
        nix::sys::signal::kill(pid, signal).unwrap();
        let status = rig.device.wait().unwrap();
        assert!(status.success(), "{signal}: {status}");
        assert_eq!(rig.outputs(), (false, true), "after {signal}");
    }
}

#[test]
fn kill_9_is_covered_by_the_t7s_hardware_watchdog() {
    let _turn = serial();
    let mut rig = rig("kill9", &["--duration", "60"]);
    let keeper = rig.arm();
    rig.device.kill().unwrap();
    drop(keeper);
    rig.device.wait().unwrap();
    // Nobody is left to switch off: the T7's watchdog (1 s, whole seconds) must.
    assert!(
        rig.switched_off_within(3.0),
        "the enable line stayed on after kill -9: {:?}",
        rig.outputs()
    );
    assert!(rig.emulator.watchdog_trips() >= 1);
}

#[test]
fn a_request_timeout_fault_switches_the_amplifier_off() {
    let _turn = serial();
    let rig = rig("timeout", &["--duration", "60"]);
    let _keeper = rig.arm();
    // Every answer 200 ms late: past the 50 ms request timeout, well within the switch-off's own.
    rig.emulator.inject(EmulatorFault::Delay(0.2));
    assert!(
        rig.saw_state(SafetyState::Fault, 5.0),
        "no fault on a timed-out request"
    );
    assert!(
        rig.switched_off_within(1.0),
        "after the timeout fault the amplifier stayed on: {:?}",
        rig.outputs()
    );
}
