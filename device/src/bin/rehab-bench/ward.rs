//! `rehab-bench ward`: a ward under load, seen from a console through the router. A probe
//! station (a device with no app) is stopped and reset over and over through the router; each
//! time, how long from the console's request to the station's summary saying so back at the
//! console (a round trip through the router both ways: an upper bound of "event at the device →
//! card"). Meanwhile it counts the summaries of every station, collects the stations' own loop
//! statistics (their `stats`, through the router) and the router process's CPU.

use rehab_device::control_loop::SafetyState;
use rehab_device::protocol::{
    ControlAction, ControlMsg, DeviceKeys, EmergencyStopMsg, PROTOCOL_VERSION, StationSummaryMsg,
    StatsMsg,
};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// What the subscribers saw.
#[derive(Default)]
struct Seen {
    summaries: u64,
    probe_state: Option<SafetyState>,
    /// Per station: the worst lateness p99 (s) and the overruns, from its 1 Hz stats.
    stats: BTreeMap<String, (f64, u64, u64)>,
}

/// The router's CPU time so far (user + system), s, from /proc.
fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which may hold spaces) start after the last ')'.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    // Linux reports these in clock ticks of USER_HZ, 100 a second on every Linux we run on.
    const USER_HZ: f64 = 100.0;
    Some((utime + stime) / USER_HZ)
}

/// Runs the ward benchmark; `stations`: every station to watch (the probe among them).
pub fn run(
    config: &std::path::Path,
    probe: &str,
    stations: &[String],
    seconds: f64,
    router_pid: Option<u32>,
) -> anyhow::Result<()> {
    let config = zenoh::Config::from_file(config).map_err(|e| anyhow::anyhow!("{e}"))?;
    let session = zenoh::open(config)
        .wait()
        .map_err(|e| anyhow::anyhow!("joining the ward: {e}"))?;
    let seen = Arc::new(Mutex::new(Seen::default()));
    let mut subscribers = Vec::new();
    for id in stations {
        let keys = DeviceKeys::new(id).map_err(anyhow::Error::msg)?;
        let (s, is_probe) = (seen.clone(), id == probe);
        subscribers.push(
            session
                .declare_subscriber(keys.summary.clone())
                .callback(move |sample| {
                    let m: Option<StationSummaryMsg> =
                        serde_json::from_slice(&sample.payload().to_bytes()).ok();
                    if let (Ok(mut s), Some(m)) = (s.lock(), m) {
                        s.summaries += 1;
                        if is_probe {
                            s.probe_state = Some(m.state);
                        }
                    }
                })
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?,
        );
        let (s, id) = (seen.clone(), id.clone());
        subscribers.push(
            session
                .declare_subscriber(keys.stats.clone())
                .callback(move |sample| {
                    let m: Option<StatsMsg> =
                        serde_json::from_slice(&sample.payload().to_bytes()).ok();
                    if let (Ok(mut s), Some(m)) = (s.lock(), m) {
                        let e = s.stats.entry(id.clone()).or_insert((0.0, 0, 0));
                        e.0 = e.0.max(m.lateness_p99);
                        e.1 = m.overruns;
                        e.2 = m.ticks;
                    }
                })
                .wait()
                .map_err(|e| anyhow::anyhow!("{e}"))?,
        );
    }
    let probe_keys = DeviceKeys::new(probe).map_err(anyhow::Error::msg)?;
    let state = || seen.lock().ok().and_then(|s| s.probe_state);
    let wait_state = |want: &[SafetyState], timeout: f64| -> Option<f64> {
        let start = Instant::now();
        while start.elapsed().as_secs_f64() < timeout {
            if state().is_some_and(|s| want.contains(&s)) {
                return Some(start.elapsed().as_secs_f64());
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        None
    };
    anyhow::ensure!(
        wait_state(&[SafetyState::Idle], 20.0).is_some(),
        "the probe station {probe} never showed idle through the router"
    );
    let cpu0 = router_pid.and_then(cpu_seconds);
    let count0 = seen.lock().map(|s| s.summaries).unwrap_or(0);
    let start = Instant::now();
    let (mut stop_rtt, mut reset_rtt, mut lost) = (Vec::new(), Vec::new(), 0);
    let estop = serde_json::to_string(&EmergencyStopMsg {
        version: PROTOCOL_VERSION,
        source: "rehab-bench ward".into(),
        reason: "latency probe".into(),
    })?;
    let reset = serde_json::to_string(&ControlMsg {
        version: PROTOCOL_VERSION,
        action: ControlAction::Reset,
    })?;
    while start.elapsed().as_secs_f64() < seconds {
        // As the ward view sends it (`WardWatch`): express, blocking.
        session
            .put(&probe_keys.estop, estop.clone())
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        match wait_state(&[SafetyState::Stopping, SafetyState::Stopped], 5.0) {
            Some(t) => stop_rtt.push(t),
            None => lost += 1,
        }
        // A stop decelerates, then latches: reset once it has.
        let _ = wait_state(&[SafetyState::Stopped], 5.0);
        session
            .put(&probe_keys.control, reset.clone())
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        match wait_state(&[SafetyState::Idle], 5.0) {
            Some(t) => reset_rtt.push(t),
            None => lost += 1,
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    let elapsed = start.elapsed().as_secs_f64();
    let count = seen.lock().map(|s| s.summaries).unwrap_or(0) - count0;
    println!(
        "ward: {} stations watched for {elapsed:.0} s through the router",
        stations.len()
    );
    println!(
        "  estop → card shows stopped:  {}",
        super::percentiles(stop_rtt)
    );
    println!(
        "  reset → card shows idle:     {}",
        super::percentiles(reset_rtt)
    );
    println!("  probes lost (no answer in 5 s): {lost}");
    println!(
        "  summaries received: {count} ({:.1}/s)",
        count as f64 / elapsed
    );
    if let (Some(pid), Some(c0)) = (router_pid, cpu0)
        && let Some(c1) = cpu_seconds(pid)
    {
        println!(
            "  router CPU: {:.1} % of one core",
            100.0 * (c1 - c0) / elapsed
        );
    }
    if let Ok(s) = seen.lock() {
        for (id, (p99, overruns, ticks)) in &s.stats {
            println!(
                "  station {id}: loop lateness p99 (worst second) {:.0} µs, overruns {overruns} of {ticks} ticks",
                p99 * 1e6
            );
        }
    }
    drop(subscribers);
    let _ = session.close().wait();
    Ok(())
}
