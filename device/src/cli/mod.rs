//! The device process's command line and main loop, shared by the `rehab-device` binary and the
//! app's `rehab device` subcommand (the app starts its embedded simulated device as a child
//! process running itself, so `cargo run` needs no second binary). This is a binary's edge, so
//! it reports with `anyhow`.

use crate::control_loop::ControlLoop;
use crate::network::{DeviceNode, EmgNode};
use crate::patient::{PatientPreset, VirtualPatient};
use crate::profile::{DeviceProfile, default_profile_dir};
use crate::protocol::DeviceKeys;
use crate::runner::{LoopChannels, RunnerConfig, spawn_control_loop};
use crate::sim::{SimFault, SimulatedRobot};
use crate::thread_priority::RealtimePolicy;
use crate::zenoh_config::{DEFAULT_DEVICE_ENDPOINT, ZenohArgs};

mod daq_tools;

use anyhow::Context as _;
pub use daq_tools::{CalibrateArgs, EmulateArgs};
use daq_tools::{calibrate, emulate_daq};
use std::sync::atomic::Ordering;
use zenoh::Wait;

/// Help text after the options.
pub const AFTER_HELP: &str = "Profiles: assets/devices/*.toml (bedside, planar, endpoint3d, elise3r, wrist).\nPatients: healthy, mild, moderate, severe, passive.\nKeys: rehab/device/<id>/… (docs/protocol.md).";

/// Runs a rehabilitation robot (simulated, or a real one behind its DAQ) and serves it over zenoh.
#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct DeviceArgs {
    /// Tools: the DAQ emulator.
    #[command(subcommand)]
    pub tool: Option<DeviceTool>,
    /// Simulated device profile: a name in assets/devices or a path to a .toml file.
    #[arg(long, conflicts_with_all = ["driver", "profile"], required_unless_present_any = ["driver"])]
    pub sim: Option<String>,
    /// A real robot behind a LabJack T7: modbus-tcp://HOST[:PORT] (port 502 by default); needs
    /// --profile and --io.
    #[arg(long, requires_all = ["profile", "io"])]
    pub driver: Option<String>,
    /// The real robot's device profile (with --driver).
    #[arg(long)]
    pub profile: Option<String>,
    /// The IO map: how the robot is wired to the DAQ (with --driver; assets/io/*.toml).
    #[arg(long)]
    pub io: Option<std::path::PathBuf>,
    /// Virtual patient on the handle (healthy, mild, moderate, severe, passive).
    #[arg(long)]
    pub patient: Option<String>,
    /// Surface EMG electrodes on a simulated device's patient: a montage file
    /// (assets/emg/*.toml); the virtual patient's muscles make the signal, published on
    /// `rehab/device/<id>/emg`. (A real DAQ's EMG is in its IO map's `[emg]`.)
    #[arg(long, conflicts_with = "driver")]
    pub emg: Option<std::path::PathBuf>,
    /// Device id in the key expressions (default: the profile name).
    #[arg(long)]
    pub id: Option<String>,
    /// Control rate, Hz (default: the profile's, 1000).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Seed for sensor noise and the virtual patient.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Sleep until this many µs before each deadline, then spin (0: sleep only). Spinning costs
    /// that fraction of a core per period and buys a timely wake-up. Default: 200 on a machine
    /// with 4 or more cores, 0 on a smaller one (where the spin takes what the app's threads need).
    #[arg(long = "spin-us")]
    pub spin_us: Option<f64>,
    /// The control loop's scheduling class: `fifo` asks for SCHED_FIFO at a low real-time
    /// priority (granted to root, CAP_SYS_NICE or an RLIMIT_RTPRIO; refused otherwise, with a
    /// warning, and the loop runs at its normal priority), `normal` leaves it as it started.
    #[arg(long = "loop-priority", value_enum, default_value_t = RealtimePolicy::Fifo)]
    pub loop_priority: RealtimePolicy,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Inject a fault at a device time, KIND@SECONDS, KIND one of nan, stuck, dropout, spike,
    /// detach, button (axis 0), or press/release the therapist's button (mark, release).
    /// Repeatable. For tests of the safety layer and the device input.
    #[arg(long = "inject-fault")]
    pub inject_fault: Vec<String>,
    /// Exit when the parent process dies, even if it is killed (the app's embedded device uses
    /// this, so a crashed app never leaves a robot process behind). Linux only.
    #[arg(long = "exit-with-parent")]
    pub exit_with_parent: bool,
    /// Join a ward: the station's zenoh configuration made by `rehab ward config`
    /// (`station-<id>.json5`; client of the ward's router over TLS with this station's
    /// certificate). Its status and control go through the router; the state stream and the haptic
    /// commands stay on this machine's own session (docs/ward.md).
    #[arg(long)]
    pub ward: Option<std::path::PathBuf>,
    /// Serve the device live over Foxglove's WebSocket protocol while it runs (its state, the
    /// hand's pose and transforms, its safety changes: docs/recording.md) on ADDR (`HOST:PORT`
    /// or a port; default 127.0.0.1:8765; port 0: any free port, printed). Loopback unless an
    /// address is given; a ward's station (`--ward`, `--zenoh-config`) keeps it on loopback.
    #[arg(long = "foxglove-live", value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::foxglove_live::DEFAULT_LIVE_ADDR)]
    pub foxglove_live: Option<String>,
    /// zenoh transport options.
    #[command(flatten)]
    pub zenoh: ZenohArgs,
}

/// Starts the Foxglove live server `--foxglove-live` asks for, and says where it listens.
fn start_live(args: &DeviceArgs) -> anyhow::Result<Option<crate::foxglove_live::LiveServer>> {
    use crate::foxglove_live::{LiveServer, device_channels, live_address};
    let Some(addr) = args.foxglove_live.as_deref() else {
        return Ok(None);
    };
    let in_ward = args.ward.is_some() || args.zenoh.config_file.is_some();
    let addr = live_address(addr, in_ward)?;
    let name = concat!("rehab-device ", env!("CARGO_PKG_VERSION"));
    let server = LiveServer::start(addr, name, &device_channels())?;
    println!("foxglove live: ws://{}", server.addr());
    Ok(Some(server))
}

/// Tools of the device process.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum DeviceTool {
    /// A Modbus TCP server that behaves like a LabJack T7 wired to a simulated robot (the IO map
    /// gives the wiring and the true gains). Prints `listening on HOST:PORT`; reads fault
    /// commands on stdin: `drop`, `delay MS`, `freeze REGISTER`, `spike REGISTER VALUE`,
    /// `force N [N …]`, `level DIOn high|low`, `clear`, `quit`.
    EmulateDaq(EmulateArgs),
    /// Guided calibration of a robot behind its DAQ: zero and scale the load cells, find the
    /// encoders' direction and travel between the limit switches, check the amplifiers' sign
    /// with a small, slow, force-limited move; writes the results into the IO map with the date.
    Calibrate(CalibrateArgs),
}

fn parse_fault(text: &str) -> anyhow::Result<(f64, SimFault)> {
    let (kind, at) = text
        .split_once('@')
        .with_context(|| format!("--inject-fault {text:?}: expected KIND@SECONDS"))?;
    let at: f64 = at
        .parse()
        .with_context(|| format!("--inject-fault {text:?}: {at:?} is not a time in s"))?;
    let fault = match kind {
        "nan" => SimFault::NanPosition { axis: 0 },
        "stuck" => SimFault::StuckEncoder { axis: 0 },
        "dropout" => SimFault::Dropout,
        "spike" => SimFault::Spike { axis: 0, jump: 1.0 },
        "detach" => SimFault::Detach,
        "button" => SimFault::StopButton,
        "mark" => SimFault::UserButton(true),
        "release" => SimFault::UserButton(false),
        other => anyhow::bail!(
            "--inject-fault: unknown fault {other:?} (nan, stuck, dropout, spike, detach, button, \
             mark, release)"
        ),
    };
    Ok((at, fault))
}

/// Runs the device until `--duration` or until the process is terminated.
pub fn run(args: &DeviceArgs) -> anyhow::Result<()> {
    if args.exit_with_parent {
        nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM)
            .context("--exit-with-parent: prctl(PR_SET_PDEATHSIG)")?;
    }
    match &args.tool {
        Some(DeviceTool::EmulateDaq(e)) => return emulate_daq(e),
        Some(DeviceTool::Calibrate(c)) => return calibrate(c),
        None => {}
    }
    let profile_name = match (&args.sim, &args.profile) {
        (Some(p), _) | (None, Some(p)) => p,
        (None, None) => anyhow::bail!("give --sim PROFILE, or --driver … --profile … --io …"),
    };
    let profile = DeviceProfile::find(profile_name, &default_profile_dir())?;
    let mut rate = args.rate.unwrap_or(profile.rate_hz);
    if !(rate.is_finite() && (100.0..=10_000.0).contains(&rate)) {
        anyhow::bail!("--rate {rate} Hz is out of range: expected 100 to 10000 Hz");
    }
    // The PD rule at the rate the loop will run (checked again below if the DAQ is slower).
    profile
        .check_rate(rate)
        .map_err(|e| anyhow::anyhow!("--rate {rate} Hz with profile {}: {e}", profile.name))?;
    let spin_us = args
        .spin_us
        .unwrap_or(crate::timekeeping::default_spin() * 1e6);
    if !(spin_us.is_finite() && (0.0..=1e6 / rate).contains(&spin_us)) {
        anyhow::bail!(
            "--spin-us {spin_us} is out of range: expected 0 to one period ({} µs)",
            1e6 / rate
        );
    }
    if let Some(d) = args.duration
        && !(d.is_finite() && d > 0.0)
    {
        anyhow::bail!("--duration {d} s must be a positive number of seconds");
    }
    let mut faults = args
        .inject_fault
        .iter()
        .map(|f| parse_fault(f))
        .collect::<anyhow::Result<Vec<_>>>()?;
    faults.sort_by(|a, b| a.0.total_cmp(&b.0));
    let id = args.id.clone().unwrap_or_else(|| profile.name.clone());
    let keys = DeviceKeys::new(&id).map_err(anyhow::Error::msg)?;
    // Kept until the loop and its publisher have ended.
    let live = start_live(args)?;
    let dt = 1.0 / rate;

    let device: Box<dyn crate::driver::Device> = match &args.driver {
        Some(driver) => {
            if args.patient.is_some() || !faults.is_empty() {
                anyhow::bail!(
                    "--patient and --inject-fault are for simulated devices (the DAQ emulator has its own)"
                );
            }
            let (mut daq, sustainable) = connect_daq(driver, args, &profile, dt)?;
            if sustainable < rate {
                // Never silently slower: say so, and run at what the link sustains, if the
                // profile's PD is stable there; refuse otherwise.
                let slower = sustainable.floor().max(100.0);
                if let Err(e) = profile.check_rate(slower) {
                    anyhow::bail!(
                        "the DAQ's round trip sustains only {sustainable:.0} Hz, and the profile \
                         {} cannot run slower than it was set for: {e}",
                        profile.name
                    );
                }
                tracing::warn!(
                    configured_hz = rate,
                    running_hz = slower,
                    "the DAQ's round trip cannot sustain the configured rate; running slower"
                );
                eprintln!(
                    "warning: the DAQ's round trip sustains {sustainable:.0} Hz, not the configured \
                     {rate:.0} Hz: running the control loop at {slower:.0} Hz"
                );
                rate = slower;
                daq.set_period(1.0 / rate);
            }
            Box::new(daq)
        }
        None => {
            let mut robot = SimulatedRobot::new(profile.clone(), dt, args.seed)
                .context("building the simulated robot")?;
            if let Some(name) = &args.patient {
                let preset = PatientPreset::from_name(name).with_context(|| {
                    format!(
                        "--patient {name:?}: expected one of healthy, mild, moderate, severe, passive"
                    )
                })?;
                robot =
                    robot.with_patient(VirtualPatient::new(preset.params(), &profile, args.seed));
            }
            if let Some(path) = &args.emg {
                let montage = crate::emg::EmgMontage::from_file(path)?;
                robot = robot
                    .with_emg(montage, args.seed)
                    .with_context(|| format!("--emg {}", path.display()))?;
            }
            Box::new(robot)
        }
    };
    let dt = 1.0 / rate;
    let control = ControlLoop::new(profile.clone(), dt).context("control gains of the profile")?;

    let mut zenoh_args = args.zenoh.clone();
    if zenoh_args.listen.is_empty() && zenoh_args.connect.is_empty() {
        zenoh_args.listen.push(DEFAULT_DEVICE_ENDPOINT.to_owned());
    }
    let config = zenoh_args.config()?;
    let insecure_listen = zenoh_args.insecure_listen(&config);
    let session = zenoh::open(config)
        .wait()
        .map_err(|e| anyhow::anyhow!("opening the zenoh session: {e}"))?;
    let channels = LoopChannels::new(rate);
    // SIGINT, SIGTERM and SIGHUP end the loop through its stop flag (it then switches the
    // actuators off).
    stop_on_signals(&channels.stop)?;
    switch_off_on_panic(&channels);
    let ward = args
        .ward
        .as_deref()
        .map(|path| ward_config(path, &keys.id))
        .transpose()?;
    // The montage is answered before the liveliness token says the device is there.
    let mut emg = EmgNode::start(&session, &keys, device.emg_montage())?;
    let node = DeviceNode::start(
        &session,
        &keys,
        &profile,
        &channels,
        insecure_listen,
        ward,
        live.as_ref()
            .map(crate::foxglove_live::LiveServer::channels),
    )?;
    let mut device = device;
    if let Some(source) = device
        .start_emg()
        .map_err(|e| anyhow::anyhow!("starting the EMG acquisition: {e}"))?
    {
        emg.publish(source, channels.stop.clone())?;
    }
    let handle = spawn_control_loop(
        device,
        control,
        RunnerConfig {
            rate_hz: rate,
            spin: spin_us * 1e-6,
            duration: args.duration,
            faults,
            priority: args.loop_priority,
        },
        channels.clone(),
        node.publisher(),
    )?;
    tracing::info!(id = %id, profile = %profile.name, rate_hz = rate, listen = ?zenoh_args.listen, "device running");

    // The loop runs until --duration (or until the process is terminated: SIGTERM/SIGINT end it,
    // the OS closes the zenoh sockets and clients see the liveliness token go).
    let stop = channels.stop.clone();
    let joined = handle.join();
    stop.store(true, Ordering::Relaxed);
    node.join();
    emg.join();
    drop(live);
    let report = joined.map_err(|_| {
        anyhow::anyhow!(
            "the control-loop thread panicked (the actuators were switched off; see the log)"
        )
    })?;
    if let Err(e) = &report.switched_off {
        anyhow::bail!("switching the actuators off at the end FAILED: {e}");
    }
    let s = report.statistics.summary();
    tracing::info!(
        ticks = s.ticks,
        overruns = s.overruns,
        p50_us = s.p50 * 1e6,
        p99_us = s.p99 * 1e6,
        p999_us = s.p999 * 1e6,
        max_us = s.max * 1e6,
        state = ?report.safety,
        "device stopped"
    );
    drop(session);
    Ok(())
}

/// The station's configuration for its ward's router, after checking it and its certificate
/// (station `id`'s, valid, from the ward's CA): a bad set-up is refused here, at start.
fn ward_config(path: &std::path::Path, id: &str) -> anyhow::Result<zenoh::Config> {
    use crate::ward::{Role, configs};
    let what = format!("--ward {}", path.display());
    let config = configs::read_config(path)?;
    configs::check_member(&config, &what, (Role::Station, Some(id)))?;
    tracing::info!(ward = %path.display(), station = id, "joining the ward (TLS, through its router)");
    Ok(config)
}

/// SIGINT, SIGTERM and SIGHUP set `flag` (whoever drives the hardware watches it and switches
/// off); a second one ends the process at once (the T7's watchdog then switches off).
fn stop_on_signals(flag: &std::sync::Arc<std::sync::atomic::AtomicBool>) -> anyhow::Result<()> {
    for signal in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register_conditional_shutdown(signal, 1, flag.clone())
            .and_then(|_| signal_hook::flag::register(signal, flag.clone()))
            .with_context(|| format!("installing the handler of signal {signal}"))?;
    }
    Ok(())
}

/// A panic anywhere in the process (not only in the loop, which catches its own) stops the loop and
/// waits up to a second for it to switch the actuators off before the process goes on to die.
fn switch_off_on_panic(channels: &LoopChannels) {
    let stop = channels.stop.clone();
    let off = channels.switched_off.clone();
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        previous(info);
        stop.store(true, Ordering::Release);
        let in_loop = std::thread::current().name() == Some("control-loop");
        if !in_loop {
            let clock = crate::timekeeping::MonotonicClock::new();
            while !off.load(Ordering::Acquire) && clock.now() < 1.0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
    }));
}

/// Connects the DAQ driver, measures its round trip, and returns it with the rate it sustains.
fn connect_daq(
    driver: &str,
    args: &DeviceArgs,
    profile: &DeviceProfile,
    dt: f64,
) -> anyhow::Result<(crate::daq::modbus::ModbusDaq, f64)> {
    use crate::daq::io_map::IoMap;
    use crate::daq::modbus::{ModbusDaq, parse_address};
    let Some(io) = &args.io else {
        anyhow::bail!("--driver needs --io MAP (assets/io/*.toml)");
    };
    let addr = parse_address(driver)?;
    let map = IoMap::from_file(io)?;
    let mut daq = ModbusDaq::connect(addr, profile.clone(), map, dt)?;
    let rt = daq
        // A second of ticks: its 99th percentile is the 10th slowest, not the 2nd (one stall of
        // a loaded machine must not decide the rate).
        .measure_round_trip(1000)
        .map_err(|e| anyhow::anyhow!("measuring the DAQ's round trip at {addr}: {e}"))?;
    tracing::info!(
        %addr,
        requests_per_tick = rt.requests_per_tick,
        tick_mean_us = rt.tick_mean * 1e6,
        tick_p99_us = rt.tick_p99 * 1e6,
        tick_max_us = rt.tick_max * 1e6,
        sustainable_hz = rt.sustainable_rate(),
        "DAQ round trip"
    );
    Ok((daq, rt.sustainable_rate()))
}
