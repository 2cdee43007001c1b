//! `rehab-bench`: the device's hand-run benchmarks (never run in CI), each against a baseline
//! measured in the same command. Results go to BENCHMARKS.md with the command line.
//!
//! - `loop-jitter`: the control loop (simulated planar robot, full tick) at a rate, against two
//!   bare timing loops: plain sleep, and sleep-then-spin with 1 ns timer slack.
//! - `rtt`: round trip client → device → client over zenoh on loopback (the device's ping echo),
//!   against a raw UDP ping-pong on loopback.
//! - `wall`: the rendered stiffness and stability of a virtual wall held by the app-side proxy,
//!   with the proxy delayed by the measured network latency, against zero delay.
//! - `ward`: a ward under load seen from a console through its router (`scripts/bench_ward.sh`
//!   starts the router and the stations).
//! - `emg`: the T7's EMG stream through the driver beside its control loop to a zenoh client
//!   (scans lost, latency from a scan to its block at the client).

#![allow(clippy::disallowed_methods)] // A benchmark reads the wall clock.

mod emg;
mod ward;

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use rehab_device::client::DeviceClient;
use rehab_device::control_loop::{ConstraintPlane, ControlLoop, LoopCommand, ProxyCommand};
use rehab_device::driver::Device;
use rehab_device::network::DeviceNode;
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::protocol::DeviceKeys;
use rehab_device::runner::{LoopChannels, RunnerConfig, spawn_control_loop};
use rehab_device::sim::SimulatedRobot;
use rehab_device::stats::LoopStatistics;
use rehab_device::thread_priority::RealtimePolicy;
use rehab_device::timekeeping::{MonotonicClock, set_timer_slack};
use rehab_device::zenoh_config::ZenohArgs;
use std::time::{Duration, Instant};
use zenoh::Wait;

#[derive(Debug, Parser)]
#[command(about = "Device benchmarks (hand-run; see BENCHMARKS.md)")]
struct Args {
    #[command(subcommand)]
    bench: Bench,
}

#[derive(Debug, Subcommand)]
enum Bench {
    /// Control-loop period jitter against bare sleep and sleep-then-spin loops.
    LoopJitter {
        /// Rate, Hz.
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Seconds per loop.
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
    },
    /// zenoh round trip on loopback against raw UDP.
    Rtt {
        /// Round trips per transport.
        #[arg(long, default_value_t = 10_000)]
        samples: usize,
        /// Interval between pings, s.
        #[arg(long, default_value_t = 0.001)]
        interval: f64,
        /// zenoh's low-latency transport (QoS off).
        #[arg(long)]
        low_latency: bool,
    },
    /// The DAQ driver against the emulator on loopback: one Modbus request and one tick's I/O
    /// against a raw TCP ping-pong of the same size, then the control loop's achieved rate.
    Daq {
        /// Round trips per measurement.
        #[arg(long, default_value_t = 5000)]
        samples: usize,
        /// Seconds of control loop on the driver, per request mode.
        #[arg(long, default_value_t = 20.0)]
        seconds: f64,
        /// The emulated T7's command-response time, ms (LabJack's datasheet, appendix A-1: 1.0
        /// over Ethernet, 0.6 over USB; 0: as fast as loopback answers).
        #[arg(long, default_value_t = 0.0)]
        t7_latency_ms: f64,
    },
    /// Virtual wall rendered with a delayed proxy against zero delay.
    Wall {
        /// Proxy delay, s (use the measured zenoh p99).
        #[arg(long, default_value_t = 0.0007)]
        delay: f64,
    },
    /// The T7's EMG stream (emulated) through the DAQ driver beside its 1 kHz control loop, and
    /// the device's EMG publisher, to a zenoh client: scans lost and latency.
    Emg {
        /// Seconds of streaming.
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
    },
    /// A ward under load, from a console through its router: the probe station stopped and
    /// reset over and over (request → its card says so), summaries/s, the stations' loop
    /// statistics, the router's CPU.
    Ward {
        /// The console's zenoh configuration (`rehab ward config`).
        #[arg(long)]
        config: std::path::PathBuf,
        /// The probe station (a device with no app).
        #[arg(long)]
        probe: String,
        /// Every station to watch, comma-separated (the probe among them).
        #[arg(long, value_delimiter = ',')]
        stations: Vec<String>,
        /// Seconds of probing.
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// The router's process id, for its CPU time.
        #[arg(long = "router-pid")]
        router_pid: Option<u32>,
    },
}

fn percentiles(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        v.get(((p * v.len() as f64) as usize).min(v.len().saturating_sub(1)))
            .copied()
            .unwrap_or(f64::NAN)
            * 1e6
    };
    format!(
        "n={} p50={:.1} µs p99={:.1} µs p99.9={:.1} µs max={:.1} µs",
        v.len(),
        q(0.5),
        q(0.99),
        q(0.999),
        v.last().copied().unwrap_or(f64::NAN) * 1e6
    )
}

fn report(name: &str, s: &LoopStatistics) {
    let m = s.summary();
    println!(
        "{name:<28} ticks={} overruns={} lateness p50={:.0} µs p99={:.0} µs p99.9={:.0} µs max={:.0} µs work mean={:.1} µs max={:.1} µs",
        m.ticks,
        m.overruns,
        m.p50 * 1e6,
        m.p99 * 1e6,
        m.p999 * 1e6,
        m.max * 1e6,
        m.mean_work * 1e6,
        m.max_work * 1e6
    );
}

fn bare_loop(rate: f64, seconds: f64, spin: Option<f64>) -> LoopStatistics {
    std::thread::Builder::new()
        .name("bare-loop".into())
        .spawn(move || {
            let clock = MonotonicClock::new();
            if spin.is_some() {
                set_timer_slack(1);
            }
            let period = 1.0 / rate;
            let mut s = LoopStatistics::default();
            let mut deadline = clock.now() + period;
            let end = clock.now() + seconds;
            while clock.now() < end {
                let woke = match spin {
                    Some(spin) => clock.wait_until(deadline, spin),
                    None => {
                        let d = deadline - clock.now();
                        if d > 0.0 {
                            std::thread::sleep(Duration::from_secs_f64(d));
                        }
                        clock.now()
                    }
                };
                s.record(woke - deadline, clock.now() - woke, period);
                deadline += period;
            }
            s
        })
        .map(|h| h.join().unwrap_or_default())
        .unwrap_or_default()
}

fn loop_jitter(rate: f64, seconds: f64) -> anyhow::Result<()> {
    println!("loop jitter at {rate} Hz, {seconds} s each");
    report("plain sleep", &bare_loop(rate, seconds, None));
    report(
        "sleep+spin, 1 ns slack",
        &bare_loop(rate, seconds, Some(200e-6)),
    );
    let profile = DeviceProfile::find("planar", &default_profile_dir())?;
    let dt = 1.0 / rate;
    let robot = SimulatedRobot::new(profile.clone(), dt, 1)?;
    let control = ControlLoop::new(profile, dt)?;
    let channels = LoopChannels::new(rate);
    // A consumer that drains the samples, as the publisher would.
    let drain = channels.clone();
    let consumer = std::thread::Builder::new()
        .name("drain".into())
        .spawn(move || {
            while !drain.stop.load(std::sync::atomic::Ordering::Relaxed) {
                while drain.outbound.pop().is_some() {}
                std::thread::park_timeout(Duration::from_millis(5));
            }
        })?;
    let handle = spawn_control_loop(
        Box::new(robot),
        control,
        RunnerConfig {
            rate_hz: rate,
            spin: 200e-6,
            duration: Some(seconds),
            faults: vec![],
            priority: RealtimePolicy::Fifo,
        },
        channels.clone(),
        Some(consumer.thread().clone()),
    )?;
    let r = handle
        .join()
        .map_err(|_| anyhow::anyhow!("loop panicked"))?;
    channels
        .stop
        .store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = consumer.join();
    report("control loop (planar sim)", &r.statistics);
    println!("samples dropped: {}", r.samples_dropped);
    Ok(())
}

fn udp_rtt(samples: usize, interval: f64) -> anyhow::Result<Vec<f64>> {
    let server = std::net::UdpSocket::bind("127.0.0.1:0")?;
    let addr = server.local_addr()?;
    std::thread::Builder::new()
        .name("udp-echo".into())
        .spawn(move || {
            let mut buf = [0_u8; 64];
            while let Ok((n, from)) = server.recv_from(&mut buf) {
                let _ = server.send_to(&buf[..n], from);
            }
        })?;
    let client = std::net::UdpSocket::bind("127.0.0.1:0")?;
    client.connect(addr)?;
    client.set_read_timeout(Some(Duration::from_secs(1)))?;
    let mut out = Vec::with_capacity(samples);
    let mut buf = [0_u8; 64];
    for i in 0..samples + 100 {
        let t0 = Instant::now();
        client.send(&[7_u8; 64])?;
        client.recv(&mut buf)?;
        if i >= 100 {
            out.push(t0.elapsed().as_secs_f64());
        }
        std::thread::sleep(Duration::from_secs_f64(interval));
    }
    Ok(out)
}

/// A device-side zenoh session in peer mode listening on a free loopback port, and that
/// endpoint.
fn device_session(low_latency: bool) -> anyhow::Result<(zenoh::Session, String)> {
    let port = rehab_device::zenoh_config::free_loopback_port()?;
    device_session_at(low_latency, format!("tcp/127.0.0.1:{port}"))
}

/// A device-side zenoh session in peer mode listening on `endpoint`.
fn device_session_at(
    low_latency: bool,
    endpoint: String,
) -> anyhow::Result<(zenoh::Session, String)> {
    let device_args = ZenohArgs {
        listen: vec![endpoint.clone()],
        mode: "peer".into(),
        low_latency,
        ..Default::default()
    };
    let session = zenoh::open(device_args.config()?)
        .wait()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok((session, endpoint))
}

/// The device's ping → pong echo over zenoh, the device listening on `endpoint` (None: a free
/// loopback TCP port).
fn zenoh_rtt(
    samples: usize,
    interval: f64,
    low_latency: bool,
    endpoint: Option<&str>,
) -> anyhow::Result<Vec<f64>> {
    let profile = DeviceProfile::find("planar", &default_profile_dir())?;
    let keys = DeviceKeys::new("bench").map_err(anyhow::Error::msg)?;
    let (session, endpoint) = match endpoint {
        Some(e) => device_session_at(low_latency, e.to_owned())?,
        None => device_session(low_latency)?,
    };
    let channels = LoopChannels::new(1000.0);
    let node = DeviceNode::start(&session, &keys, &profile, &channels, None, None, None)?;
    let mut client_args = ZenohArgs::client_of(&endpoint);
    client_args.low_latency = low_latency;
    let (client, streams) = DeviceClient::connect(client_args.config()?, "bench")?;
    std::thread::sleep(Duration::from_millis(500));
    let mut out = Vec::with_capacity(samples);
    for i in 0..samples + 100 {
        let t0 = Instant::now();
        client.ping(i as u64, 0.0)?;
        let pong = streams
            .pong
            .recv_timeout(Duration::from_secs(1))
            .context("no pong")?;
        if pong.sequence == i as u64 && i >= 100 {
            out.push(t0.elapsed().as_secs_f64());
        }
        std::thread::sleep(Duration::from_secs_f64(interval));
    }
    channels
        .stop
        .store(true, std::sync::atomic::Ordering::Relaxed);
    node.join();
    Ok(out)
}

/// A wall at x = 0.05 m (5000 N/m) on the planar robot pushed by a steady 10 N hand.
/// (a) The project's design, through the real control loop: the app's proxy (a god-object held at
/// the surface) sends the wall as a plane constraint; its updates arrive `delay` late; the device
/// computes the wall force from its own fresh position. (b) The stiffness loop through the
/// network: the planar admittance (same M, B) with the wall force computed from a position
/// `delay` old. Each at the delay and at zero delay. After settling (last 2 s of 5 s): mean
/// penetration, apparent stiffness (10 N / penetration), and the oscillation (std of position).
fn wall(delay: f64) -> anyhow::Result<()> {
    let profile = DeviceProfile::find("planar", &default_profile_dir())?;
    let dt = 0.001;
    let settle = |positions: &[f64]| {
        let tail = &positions[3000..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let std =
            (tail.iter().map(|p| (p - mean) * (p - mean)).sum::<f64>() / tail.len() as f64).sqrt();
        let peak = positions.iter().fold(0.0_f64, |a, p| a.max(*p));
        (mean, std, peak)
    };
    let design = |delay_ticks: usize| -> anyhow::Result<Vec<f64>> {
        let mut robot = SimulatedRobot::new(profile.clone(), dt, 1)?;
        let mut control = ControlLoop::new(profile.clone(), dt)?;
        let mut history = vec![0.0_f64; delay_ticks + 1];
        let len = history.len();
        let mut normal = [0.0; MAX_DOF];
        normal[0] = -1.0;
        robot.external_force[0] = 10.0;
        let mut out = Vec::with_capacity(5000);
        for tick in 0..5000 {
            let x_old = history[tick % len];
            let mut cmd = ProxyCommand {
                sequence: tick as u64,
                coupling_stiffness: 200.0,
                coupling_damping: 2.0,
                plane_count: 1,
                ..Default::default()
            };
            cmd.position[0] = x_old.min(0.05);
            cmd.planes[0] = ConstraintPlane {
                normal,
                offset: -0.05,
                stiffness: 5000.0,
            };
            control.apply(&LoopCommand::Proxy(cmd));
            if tick == 0 {
                control.apply(&LoopCommand::Arm);
            }
            let reading = robot.read()?;
            let (c, _) = control.tick(Ok(reading));
            robot.write(&c)?;
            history[tick % len] = robot.state().position[0];
            out.push(robot.state().position[0] - 0.05);
        }
        Ok(out)
    };
    let remote = |delay_ticks: usize| -> anyhow::Result<Vec<f64>> {
        let model = rehab_physics::AdmittanceModel::new(profile.admittance(), dt)?;
        let mut state = rehab_physics::AdmittanceState::default();
        let mut history = vec![0.0_f64; delay_ticks + 1];
        let len = history.len();
        let mut out = Vec::with_capacity(5000);
        for tick in 0..5000 {
            let wall = -5000.0 * (history[tick % len] - 0.05).max(0.0);
            model.step(&mut state, 10.0 + wall, 0.0);
            history[tick % len] = state.position;
            out.push(state.position - 0.05);
        }
        Ok(out)
    };
    let delay_ticks = (delay / dt).ceil() as usize;
    for (name, is_design) in [
        ("plane at the device (design)", true),
        ("wall force over the network", false),
    ] {
        for d in [0, delay_ticks] {
            let positions = if is_design { design(d)? } else { remote(d)? };
            let (mean, std, peak) = settle(&positions);
            println!(
                "{name:<30} delay={:>4.1} ms  penetration mean={:.3} mm peak={:.3} mm  apparent stiffness={:.0} N/m  oscillation std={:.4} mm",
                d as f64 * dt * 1e3,
                mean * 1e3,
                peak * 1e3,
                10.0 / mean.max(1e-12),
                std * 1e3
            );
        }
    }
    Ok(())
}

/// A raw TCP ping-pong on loopback with Modbus-sized frames (a 12-byte read request, a 13-byte
/// answer with two registers), TCP_NODELAY on both ends.
fn tcp_rtt(samples: usize) -> anyhow::Result<Vec<f64>> {
    use std::io::{Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0")?;
    let addr = listener.local_addr()?;
    let server = std::thread::spawn(move || -> std::io::Result<()> {
        let (mut s, _) = listener.accept()?;
        s.set_nodelay(true)?;
        let mut req = [0_u8; 12];
        let answer = [0_u8; 13];
        while s.read_exact(&mut req).is_ok() {
            s.write_all(&answer)?;
        }
        Ok(())
    });
    let mut c = std::net::TcpStream::connect(addr)?;
    c.set_nodelay(true)?;
    let (req, mut answer) = ([0_u8; 12], [0_u8; 13]);
    let mut out = Vec::with_capacity(samples);
    for _ in 0..samples {
        let t0 = Instant::now();
        c.write_all(&req)?;
        c.read_exact(&mut answer)?;
        out.push(t0.elapsed().as_secs_f64());
    }
    drop(c);
    let _ = server.join();
    Ok(out)
}

fn daq(samples: usize, seconds: f64, t7_latency_ms: f64) -> anyhow::Result<()> {
    use rehab_device::daq::emulator::{DaqEmulator, EmulatorConfig, EmulatorFault};
    use rehab_device::daq::io_map::{DaqRequests, IoMap};
    use rehab_device::daq::modbus::ModbusDaq;
    use tokio_modbus::client::sync::Reader as _;
    let profile = DeviceProfile::find("planar_xy", &default_profile_dir())?;
    let map_path = default_profile_dir().join("../io/t7_planar_xy.toml");
    let mut map = IoMap::from_file(&map_path)?;
    // Measure, do not fault: a generous timeout.
    map.daq.request_timeout = 0.5;
    let emulator = DaqEmulator::start(EmulatorConfig {
        profile: profile.clone(),
        map: map.clone(),
        patient: None,
        seed: 1,
        listen: "127.0.0.1:0".parse()?,
    })?;
    if t7_latency_ms > 0.0 {
        emulator.inject(EmulatorFault::Delay(t7_latency_ms * 1e-3));
        println!("emulated T7 command-response time: {t7_latency_ms} ms");
    }
    println!(
        "raw TCP ping-pong (12 → 13 bytes)        {}",
        percentiles(tcp_rtt(samples)?)
    );
    // One 2-register read at a time, on a fresh connection with or without a request timeout.
    let reads = |timeout: Option<Duration>| -> anyhow::Result<Vec<f64>> {
        let mut ctx =
            tokio_modbus::client::sync::tcp::connect_with_timeout(emulator.addr(), timeout)?;
        let mut times = Vec::with_capacity(samples);
        for _ in 0..samples {
            let t0 = Instant::now();
            let _ = ctx.read_holding_registers(0, 2)?;
            times.push(t0.elapsed().as_secs_f64());
        }
        Ok(times)
    };
    println!(
        "one Modbus read (2 registers)            {}",
        percentiles(reads(None)?)
    );
    println!(
        "one Modbus read, with a timeout          {}",
        percentiles(reads(Some(Duration::from_millis(500)))?)
    );
    for (requests, pipelined, name) in [
        (DaqRequests::Registers, false, "registers"),
        (DaqRequests::Feedback, false, "feedback"),
        (DaqRequests::Feedback, true, "feedback, pipelined"),
    ] {
        let mut map = map.clone();
        map.daq.requests = requests;
        map.daq.pipelined = pipelined;
        let mut daq = ModbusDaq::connect(emulator.addr(), profile.clone(), map, 1e-3)?;
        let times = daq
            .tick_io_times(samples)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        println!(
            "one tick's I/O, {name} ({} requests){} {}",
            daq.requests_per_tick(),
            " ".repeat(18_usize.saturating_sub(name.len())),
            percentiles(times)
        );
        let control = ControlLoop::new(profile.clone(), 1e-3)?;
        let channels = LoopChannels::new(1000.0);
        let handle = spawn_control_loop(
            Box::new(daq),
            control,
            RunnerConfig {
                rate_hz: 1000.0,
                spin: 200e-6,
                duration: Some(seconds),
                faults: Vec::new(),
                priority: RealtimePolicy::Fifo,
            },
            channels.clone(),
            None,
        )?;
        // Drain what the loop publishes (no network here).
        while !handle.is_finished() {
            while channels.outbound.pop().is_some() {}
            std::thread::sleep(Duration::from_millis(5));
        }
        let report = handle
            .join()
            .map_err(|_| anyhow::anyhow!("the loop panicked"))?;
        let s = report.statistics.summary();
        println!(
            "  control loop on it at 1000 Hz for {seconds} s: {} ticks ({:.1} Hz achieved), \
             overruns {}, late p50 {:.0} µs p99 {:.0} µs max {:.0} µs, work mean {:.0} µs, final {:?}",
            s.ticks,
            s.ticks as f64 / seconds,
            s.overruns,
            s.p50 * 1e6,
            s.p99 * 1e6,
            s.max * 1e6,
            s.mean_work * 1e6,
            report.safety
        );
    }
    println!(
        "emulator answered {} requests ({} of them Modbus Feedback)",
        emulator.requests(),
        emulator.feedback_requests()
    );
    Ok(())
}

fn main() -> anyhow::Result<()> {
    // zenoh's runtimes as the stations run them (`ZENOH_RUNTIME='()'`: zenoh's own, to compare).
    let runtime = rehab_device::zenoh_config::use_station_zenoh_runtime()?;
    match Args::parse().bench {
        Bench::LoopJitter { rate, seconds } => loop_jitter(rate, seconds)?,
        Bench::Rtt {
            samples,
            interval,
            low_latency,
        } => {
            // The same run: the raw baseline, then zenoh over TCP on loopback and over a
            // Unix-domain socket (the embedded device's link).
            println!("zenoh runtimes: {runtime}");
            println!(
                "raw UDP          {}",
                percentiles(udp_rtt(samples, interval)?)
            );
            println!(
                "zenoh TCP        {} (low-latency: {low_latency})",
                percentiles(zenoh_rtt(samples, interval, low_latency, None)?)
            );
            let socket = rehab_device::zenoh_config::LocalSocket::new("bench")?;
            println!(
                "zenoh unixsock   {} (low-latency: {low_latency})",
                percentiles(zenoh_rtt(
                    samples,
                    interval,
                    low_latency,
                    Some(&socket.endpoint)
                )?)
            );
        }
        Bench::Daq {
            samples,
            seconds,
            t7_latency_ms,
        } => daq(samples, seconds, t7_latency_ms)?,
        Bench::Wall { delay } => wall(delay)?,
        Bench::Emg { seconds } => emg::run(seconds)?,
        Bench::Ward {
            config,
            probe,
            stations,
            seconds,
            router_pid,
        } => ward::run(&config, &probe, &stations, seconds, router_pid)?,
    }
    Ok(())
}
