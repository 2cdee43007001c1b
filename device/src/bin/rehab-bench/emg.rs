//! `rehab-bench emg`: the T7's EMG stream end to end on loopback, beside the control loop. The
//! DAQ emulator (the planar robot with the arm's EMG, a moderate virtual patient reaching back and
//! forth) streams; the DAQ driver runs the real control loop on it at 1 kHz (`spawn_control_loop`,
//! the same thread as the device process) while its `daq-emg` thread reads the stream; the
//! device's `EmgNode` publishes the blocks on zenoh; a client receives them as the app's recorder
//! does. Reported: scans received against the scans due, scans lost (gaps, and the counts the
//! blocks carry), and the latency from a block's last scan being taken (the stream's start plus
//! its index over the rate) to the block's arrival at the client.

use super::percentiles;
use rehab_device::client::DeviceClient;
use rehab_device::control_loop::ControlLoop;
use rehab_device::daq::emulator::{DaqEmulator, EmulatorConfig};
use rehab_device::daq::io_map::IoMap;
use rehab_device::daq::modbus::ModbusDaq;
use rehab_device::driver::Device as _;
use rehab_device::network::EmgNode;
use rehab_device::patient::PatientPreset;
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::protocol::DeviceKeys;
use rehab_device::runner::{LoopChannels, RunnerConfig, spawn_control_loop};
use rehab_device::thread_priority::RealtimePolicy;
use rehab_device::timekeeping::MonotonicClock;
use rehab_device::zenoh_config::ZenohArgs;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn config(seconds: f64) -> RunnerConfig {
    RunnerConfig {
        rate_hz: 1000.0,
        spin: 200e-6,
        duration: Some(seconds),
        faults: Vec::new(),
        priority: RealtimePolicy::Fifo,
    }
}

pub fn run(seconds: f64) -> anyhow::Result<()> {
    let profile = DeviceProfile::find("planar_xy", &default_profile_dir())?;
    let mut map = IoMap::from_file(&default_profile_dir().join("../io/t7_planar_xy_emg.toml"))?;
    map.daq.request_timeout = 0.05;
    let emulator = DaqEmulator::start(EmulatorConfig {
        profile: profile.clone(),
        map: map.clone(),
        patient: Some(PatientPreset::Moderate.params()),
        seed: 9,
        listen: "127.0.0.1:0".parse()?,
    })?;
    let mut daq = ModbusDaq::connect(emulator.addr(), profile.clone(), map.clone(), 1e-3)?;
    let montage = daq
        .emg_montage()
        .cloned()
        .ok_or_else(|| anyhow::anyhow!("the map has no EMG"))?;
    let keys = DeviceKeys::new("emg-bench").map_err(anyhow::Error::msg)?;
    let (session, endpoint) = super::device_session(false)?;
    let mut node = EmgNode::start(&session, &keys, Some(&montage))?;
    let (client, streams) =
        DeviceClient::connect(ZenohArgs::client_of(&endpoint).config()?, "emg-bench")?;
    anyhow::ensure!(
        client.emg_montage(Duration::from_secs(5))?.is_some(),
        "no montage"
    );

    // Baseline, same process: the control loop on the driver with no stream running.
    let baseline = {
        let channels = LoopChannels::new(1000.0);
        let handle = spawn_control_loop(
            Box::new(ModbusDaq::connect(
                emulator.addr(),
                profile.clone(),
                map.clone(),
                1e-3,
            )?),
            ControlLoop::new(profile.clone(), 1e-3)?,
            config(seconds),
            channels.clone(),
            None,
        )?;
        while !handle.is_finished() {
            while channels.outbound.pop().is_some() {}
            std::thread::sleep(Duration::from_millis(5));
        }
        handle
            .join()
            .map_err(|_| anyhow::anyhow!("the control loop panicked"))?
            .statistics
            .summary()
    };
    let channels = LoopChannels::new(1000.0);
    let stop = Arc::new(AtomicBool::new(false));
    let clock = MonotonicClock::new();
    let t0 = clock.now();
    let source = daq
        .start_emg()?
        .ok_or_else(|| anyhow::anyhow!("the stream did not start"))?;
    node.publish(source, stop.clone())?;
    let control = ControlLoop::new(profile.clone(), 1e-3)?;
    let handle = spawn_control_loop(
        Box::new(daq),
        control,
        config(seconds),
        channels.clone(),
        None,
    )?;
    let rate = montage.rate_hz;
    let (mut latencies, mut next, mut gaps, mut lost, mut scans) = (Vec::new(), None, 0, 0, 0);
    let mut reach = 0_u32;
    let mut next_target = 0.0;
    while !handle.is_finished() {
        while channels.outbound.pop().is_some() {}
        let now = clock.now() - t0;
        if now >= next_target {
            // Forward and back every 3 s (the triceps and the biceps in turn).
            let mut target = [0.0; MAX_DOF];
            target[1] = if reach.is_multiple_of(2) { 0.1 } else { 0.0 };
            emulator.set_patient_target(target, Some(1.5));
            reach += 1;
            next_target += 3.0;
        }
        let Ok(b) = streams.emg.recv_timeout(Duration::from_millis(50)) else {
            continue;
        };
        let arrived = clock.now() - t0;
        if let Some(n) = next
            && b.first_scan != n
        {
            gaps += b.first_scan.saturating_sub(n);
        }
        next = Some(b.first_scan + b.scans() as u64);
        lost = b.lost_scans;
        scans += b.scans() as u64;
        let taken = (b.first_scan + b.scans() as u64) as f64 / rate;
        latencies.push(arrived - taken);
    }
    stop.store(true, Ordering::Relaxed);
    let report = handle
        .join()
        .map_err(|_| anyhow::anyhow!("the control loop panicked"))?;
    node.join();
    let s = report.statistics.summary();
    let due = (seconds * rate) as u64;
    println!(
        "EMG: {} channels at {rate} Hz for {seconds} s: {scans} scans received of ~{due} due; \
         {gaps} scans missing between blocks, {lost} lost at the device",
        montage.channel.len()
    );
    println!(
        "scan taken → block at the client: {}",
        percentiles(latencies)
    );
    for (what, s) in [
        ("without the stream (baseline)", baseline),
        ("beside the stream", s),
    ] {
        println!(
            "control loop {what}: {} ticks, {} overruns, lateness p99 {:.1} µs, max {:.1} µs",
            s.ticks,
            s.overruns,
            s.p99 * 1e6,
            s.max * 1e6
        );
    }
    drop((client, streams, session));
    Ok(())
}
