//! The device process's command line and main loop, shared by the `rehab-device` binary and the
//! app's `rehab device` subcommand (the app starts its embedded simulated device as a child
//! process running itself, so `cargo run` needs no second binary). This is a binary's edge, so
//! it reports with `anyhow`.

use crate::control_loop::ControlLoop;
use crate::network::DeviceNode;
use crate::patient::{PatientPreset, VirtualPatient};
use crate::profile::{DeviceProfile, default_profile_dir};
use crate::protocol::DeviceKeys;
use crate::runner::{LoopChannels, RunnerConfig, spawn_control_loop};
use crate::sim::{SimFault, SimulatedRobot};
use crate::zenoh_config::{DEFAULT_DEVICE_ENDPOINT, ZenohArgs};
use anyhow::Context as _;
use std::sync::atomic::Ordering;
use zenoh::Wait;

/// Help text after the options.
pub const AFTER_HELP: &str = "Profiles: assets/devices/*.toml (bedside, planar, endpoint3d, elise3r, wrist).\nPatients: healthy, mild, moderate, severe, passive.\nKeys: rehab/device/<id>/… (docs/protocol.md).";

/// Runs a rehabilitation robot (simulated) and serves it over zenoh.
#[derive(Debug, Clone, clap::Args)]
pub struct DeviceArgs {
    /// Simulated device profile: a name in assets/devices or a path to a .toml file.
    #[arg(long)]
    pub sim: String,
    /// Virtual patient on the handle (healthy, mild, moderate, severe, passive).
    #[arg(long)]
    pub patient: Option<String>,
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
    /// that fraction of a core per period and buys a timely wake-up.
    #[arg(long = "spin-us", default_value_t = 200.0)]
    pub spin_us: f64,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Inject a fault at a device time, KIND@SECONDS, KIND one of nan, stuck, dropout, spike,
    /// detach, button (axis 0). Repeatable. For tests of the safety layer.
    #[arg(long = "inject-fault")]
    pub inject_fault: Vec<String>,
    /// Exit when the parent process dies, even if it is killed (the app's embedded device uses
    /// this, so a crashed app never leaves a robot process behind). Linux only.
    #[arg(long = "exit-with-parent")]
    pub exit_with_parent: bool,
    /// zenoh transport options.
    #[command(flatten)]
    pub zenoh: ZenohArgs,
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
        other => anyhow::bail!(
            "--inject-fault: unknown fault {other:?} (nan, stuck, dropout, spike, detach, button)"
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
    let profile = DeviceProfile::find(&args.sim, &default_profile_dir())?;
    let rate = args.rate.unwrap_or(profile.rate_hz);
    if !(rate.is_finite() && (100.0..=10_000.0).contains(&rate)) {
        anyhow::bail!("--rate {rate} Hz is out of range: expected 100 to 10000 Hz");
    }
    if !(args.spin_us.is_finite() && (0.0..=1e6 / rate).contains(&args.spin_us)) {
        anyhow::bail!(
            "--spin-us {} is out of range: expected 0 to one period ({} µs)",
            args.spin_us,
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
    let dt = 1.0 / rate;

    let mut robot = SimulatedRobot::new(profile.clone(), dt, args.seed)
        .context("building the simulated robot")?;
    if let Some(name) = &args.patient {
        let preset = PatientPreset::from_name(name).with_context(|| {
            format!("--patient {name:?}: expected one of healthy, mild, moderate, severe, passive")
        })?;
        robot = robot.with_patient(VirtualPatient::new(preset.params(), &profile, args.seed));
    }
    let control = ControlLoop::new(profile.clone(), dt).context("control gains of the profile")?;

    let mut zenoh_args = args.zenoh.clone();
    if zenoh_args.listen.is_empty() && zenoh_args.connect.is_empty() {
        zenoh_args.listen.push(DEFAULT_DEVICE_ENDPOINT.to_owned());
    }
    let session = zenoh::open(zenoh_args.config()?)
        .wait()
        .map_err(|e| anyhow::anyhow!("opening the zenoh session: {e}"))?;
    let channels = LoopChannels::new(rate);
    let node = DeviceNode::start(&session, &keys, &profile, &channels)?;
    let handle = spawn_control_loop(
        Box::new(robot),
        control,
        RunnerConfig {
            rate_hz: rate,
            spin: args.spin_us * 1e-6,
            duration: args.duration,
            faults,
        },
        channels.clone(),
        node.publisher(),
    )?;
    tracing::info!(id = %id, profile = %profile.name, rate_hz = rate, listen = ?zenoh_args.listen, "device running");

    // The loop runs until --duration (or until the process is terminated: SIGTERM/SIGINT end it,
    // the OS closes the zenoh sockets and clients see the liveliness token go).
    let stop = channels.stop.clone();
    let report = handle
        .join()
        .map_err(|_| anyhow::anyhow!("the control-loop thread panicked"))?;
    stop.store(true, Ordering::Relaxed);
    node.join();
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
