//! End to end across processes: `rehab-device --sim planar` in its own process, a client over
//! zenoh on loopback. State arrives at the control rate with no sequence gaps; the virtual patient
//! moves the handle; the watchdog trips within its timeout when the controlling client goes away;
//! an emergency stop brings the handle to rest; every malformed command is rejected with a reason
//! and leaves the state unchanged; the profile is served by the queryable.

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::disallowed_methods)] // Wall-clock timeouts of a test harness.

use rehab_device::client::DeviceClient;
use rehab_device::control_loop::{SafetyCause, SafetyState};
use rehab_device::profile::MAX_DOF;
use rehab_device::protocol::{ControlAction, ProxyCommandMsg, encode_cdr};
use rehab_device::zenoh_config::ZenohArgs;
use rehab_tests::process::{
    DeviceProcess, arm_with_heartbeats, check_gaps, collect, drain, heartbeats, proxy_at, serial,
    wait_for,
};
use std::time::Duration;

#[test]
fn planar_device_over_zenoh_end_to_end() {
    let _turn = serial();
    let device = DeviceProcess::start("planar", &["--patient", "healthy"]);
    let (client, streams) = device.client();

    // The profile, from the queryable.
    let profile = client.profile(Duration::from_secs(5)).unwrap();
    assert_eq!(profile.name, "planar");

    // State at the control rate with no sequence gaps.
    drain(&streams);
    let samples = collect(&streams, 1.0);
    assert!(
        samples.len() > 500,
        "only {} state samples in 1 s",
        samples.len()
    );
    check_gaps(&samples, &streams);
    let span = samples.last().unwrap().time - samples[0].time;
    let ticks = samples.last().unwrap().sequence - samples[0].sequence;
    assert!((span - ticks as f64 * 0.001).abs() < 1e-6, "1 ms per tick");

    // The virtual patient reaches for a target.
    client.patient_target(&[0.1, 0.0, 0.0], Some(1.0)).unwrap();
    let reached = wait_for(&streams, 10.0, || {}, |s| s.position[0] > 0.05);
    assert!(reached.is_some(), "the patient did not move the handle");

    // Arm with a controlling client that then goes away: the watchdog trips within its timeout.
    {
        let (controller, _controller_streams) = device.client();
        let mut seq = 0;
        let mut alive = || {
            seq += 1;
            controller.heartbeat(seq).unwrap();
            controller
                .send_proxy(&proxy_at([0.1, 0.0, 0.0, 0.0, 0.0, 0.0], seq))
                .unwrap();
        };
        alive();
        controller.control(ControlAction::Arm).unwrap();
        let armed = wait_for(&streams, 5.0, &mut alive, |s| {
            s.safety_state == SafetyState::Armed as u8
        });
        assert!(armed.is_some(), "device did not arm");
        // Keep it alive a little, then the controller disappears (dropped with its session).
        let _ = wait_for(&streams, 0.2, &mut alive, |_| false);
    }
    let tripped = wait_for(
        &streams,
        5.0,
        || {},
        |s| s.safety_state == SafetyState::Idle as u8,
    )
    .expect("the watchdog tripped");
    assert_eq!(tripped.safety_cause, SafetyCause::Watchdog as u8);
    // Device time since the last command at the trip: the 20 ms timeout plus at most a tick.
    assert!(
        tripped.proxy_age > 0.020 && tripped.proxy_age <= 0.0221,
        "tripped at age {} s",
        tripped.proxy_age
    );

    // Emergency stop while the patient moves the armed handle (the admittance renders the
    // patient's push; heartbeats, no proxy): a powered, controlled stop to rest, latched.
    let mut heartbeat = heartbeats(&client);
    assert!(
        arm_with_heartbeats(&client, &streams, &mut heartbeat, 5.0),
        "armed with heartbeats"
    );
    client.patient_target(&[-0.1, 0.0, 0.0], Some(0.8)).unwrap();
    let moving =
        wait_for(&streams, 5.0, &mut heartbeat, |s| s.velocity[0] < -0.05).expect("moving");
    client
        .emergency_stop("e2e test", "stop while moving")
        .unwrap();
    let stopping = wait_for(&streams, 5.0, &mut heartbeat, |s| {
        s.safety_state != SafetyState::Armed as u8
    })
    .expect("e-stop seen");
    assert_eq!(stopping.safety_state, SafetyState::Stopping as u8);
    assert_eq!(stopping.safety_cause, SafetyCause::StopMessage as u8);
    let stopped = wait_for(&streams, 5.0, &mut heartbeat, |s| {
        s.safety_state == SafetyState::Stopped as u8
    })
    .expect("came to rest");
    let time_to_rest = stopped.time - stopping.time;
    eprintln!(
        "e-stop: {:.3} m/s → rest in {:.3} s (device time)",
        moving.velocity[0], time_to_rest
    );
    assert!(stopped.velocity[0].abs() < 0.02);
    assert!(time_to_rest < 1.0);
    // Latched: an arm does nothing until reset.
    client.heartbeat(1000).unwrap();
    client.control(ControlAction::Arm).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(
        drain(&streams).last().unwrap().safety_state,
        SafetyState::Stopped as u8
    );
    client.control(ControlAction::Reset).unwrap();
    assert!(
        wait_for(
            &streams,
            5.0,
            || {},
            |s| s.safety_state == SafetyState::Idle as u8
        )
        .is_some()
    );

    // Malformed commands: each rejected with its reason; the loop keeps its last good state.
    let before = drain(&streams)
        .last()
        .copied()
        .or_else(|| streams.state.recv_timeout(Duration::from_secs(1)).ok())
        .unwrap();
    let keys = client.keys().clone();
    let mut nan = proxy_at([0.0; MAX_DOF], 77);
    nan.position[1] = f64::NAN;
    let cases: Vec<(String, Vec<u8>, &str)> = vec![
        (keys.proxy.clone(), encode_cdr(&nan), "position[1] = NaN"),
        (
            keys.proxy.clone(),
            encode_cdr(&ProxyCommandMsg {
                version: 9,
                ..proxy_at([0.0; MAX_DOF], 78)
            }),
            "version 9",
        ),
        (
            keys.proxy.clone(),
            encode_cdr(&ProxyCommandMsg {
                coupling_stiffness: 1e9,
                ..proxy_at([0.0; MAX_DOF], 79)
            }),
            "coupling_stiffness",
        ),
        (
            keys.proxy.clone(),
            encode_cdr(&proxy_at([0.0; MAX_DOF], 80))[..40].to_vec(),
            "cannot decode",
        ),
        (
            keys.control.clone(),
            br#"{"version":2,"action":"fly"}"#.to_vec(),
            "unknown action",
        ),
        (keys.control.clone(), b"{".to_vec(), "cannot decode control"),
        (
            keys.heartbeat.clone(),
            vec![1, 2, 3],
            "cannot decode heartbeat",
        ),
        (
            keys.patient.clone(),
            br#"{"version":2,"target":[9.0,0.0,0.0]}"#.to_vec(),
            "outside the travel",
        ),
    ];
    for (key, bytes, expect) in &cases {
        client.send_raw(key, bytes.clone()).unwrap();
        let r = streams
            .rejected
            .recv_timeout(Duration::from_secs(5))
            .expect("a rejection");
        assert!(
            r.reason.contains(expect),
            "{key}: {} (expected {expect})",
            r.reason
        );
        assert_eq!(&r.key, key);
    }
    let after = wait_for(&streams, 1.0, || {}, |_| true).unwrap();
    assert_eq!(
        after.proxy_sequence, before.proxy_sequence,
        "no malformed proxy was applied"
    );
    assert_eq!(after.safety_state, before.safety_state);
}

#[test]
fn global_emergency_stop_stops_every_device_and_two_devices_share_a_machine() {
    let _turn = serial();
    let a = DeviceProcess::start("bedside", &["--spin-us", "0"]);
    let b = DeviceProcess::start("wrist", &["--spin-us", "0"]);
    let (client_a, streams_a) = a.client();
    let (_client_b, streams_b) = b.client();
    // One client publishes on rehab/estop through device a's peer; b hears it via its own client?
    // Each device only hears what reaches its peer, so send the global stop to both endpoints.
    let mut args = ZenohArgs::client_of(&a.endpoint);
    args.connect.push(b.endpoint.clone());
    let (stopper, _s) = DeviceClient::connect(args.config().unwrap(), &a.id).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    stopper
        .send_raw(rehab_device::protocol::GLOBAL_ESTOP_KEY, b"stop".to_vec())
        .unwrap();
    for streams in [&streams_a, &streams_b] {
        let s = wait_for(
            streams,
            5.0,
            || {},
            |s| s.safety_state >= SafetyState::Stopping as u8,
        )
        .expect("stopped");
        assert_eq!(s.safety_cause, SafetyCause::StopMessage as u8);
    }
    drop(client_a);
}

/// 2 kHz works: samples 0.5 ms apart in device time, no gaps.
#[test]
fn device_runs_at_2_khz() {
    let _turn = serial();
    // No spinning: on a 2-core machine a 40 % spin competes with this test's own client.
    let device = DeviceProcess::start(
        "bedside",
        &["--rate", "2000", "--patient", "mild", "--spin-us", "0"],
    );
    let (_client, streams) = device.client();
    // The first milliseconds of a new subscription are not the steady stream: while zenoh sets
    // up the route to the new subscriber it lost 1–3 samples in about one run in ten, always
    // within the first 5 ms it delivered (sequences 200–207 here, right after the device came
    // up), never later. The check below is of the stream once established.
    let _ = collect(&streams, 0.25);
    drain(&streams);
    let samples = collect(&streams, 1.0);
    assert!(
        samples.len() > 1000,
        "only {} samples in 1 s at 2 kHz",
        samples.len()
    );
    let missing = check_gaps(&samples, &streams);
    let dt = (samples.last().unwrap().time - samples[0].time)
        / (samples.len() - 1 + missing as usize) as f64;
    assert!((dt - 0.0005).abs() < 1e-9, "period {dt} s");
}

/// Every shipped profile runs as a process (each with a different patient preset; every
/// combination runs in-process in `device/tests/safety_layer.rs`) and answers with its profile.
#[test]
fn every_profile_runs_as_a_process() {
    let _turn = serial();
    let presets = ["healthy", "mild", "moderate", "severe", "passive"];
    let profiles = ["bedside", "planar", "endpoint3d", "elise3r", "wrist"];
    let devices: Vec<DeviceProcess> = profiles
        .iter()
        .zip(presets.iter())
        .map(|(profile, preset)| {
            DeviceProcess::start(profile, &["--patient", preset, "--spin-us", "0"])
        })
        .collect();
    for (device, profile) in devices.iter().zip(profiles) {
        let (client, streams) = device.client();
        assert_eq!(
            client.profile(Duration::from_secs(5)).unwrap().name,
            profile
        );
        let s = streams
            .state
            .recv_timeout(Duration::from_secs(5))
            .expect("state");
        assert_eq!(
            s.dof as usize,
            client.profile(Duration::from_secs(5)).unwrap().axes.len()
        );
        assert_eq!(
            s.safety_state,
            SafetyState::Idle as u8,
            "{profile}: cause {}",
            s.safety_cause
        );
    }
}

/// The therapist's button on the device (not a safety input) is published on `input` when it
/// changes: pressed, then released, at the device times it happened, and the loop keeps running.
#[test]
fn the_devices_button_is_published_on_change() {
    let _turn = serial();
    let device = DeviceProcess::start(
        "planar",
        &[
            "--patient",
            "healthy",
            "--spin-us",
            "0",
            "--inject-fault",
            "mark@5",
            "--inject-fault",
            "release@5.5",
        ],
    );
    let (_client, streams) = device.client();
    let first = streams
        .input
        .recv_timeout(Duration::from_secs(15))
        .expect("no press on the input key");
    let second = streams
        .input
        .recv_timeout(Duration::from_secs(5))
        .expect("no release on the input key");
    assert!(first.pressed && !second.pressed, "{first:?} {second:?}");
    assert_eq!(first.input, "user_button");
    assert!((first.time - 5.0).abs() < 0.01, "{first:?}");
    assert!((second.time - 5.5).abs() < 0.01, "{second:?}");
    // Not a stop: the device is still idle and running.
    let s = streams
        .state
        .recv_timeout(Duration::from_secs(5))
        .expect("state");
    assert_eq!(
        s.safety_state,
        SafetyState::Idle as u8,
        "cause {}",
        s.safety_cause
    );
}

#[test]
fn a_flood_of_invalid_commands_and_heartbeats_leaves_the_state_and_commands_flowing() {
    let _turn = serial();
    let device = DeviceProcess::start("planar", &[]);
    let (client, streams) = device.client();
    // A stranger floods invalid proxies (NaN) and heartbeats from its own session.
    let (flooder, _flood_streams) = device.client();
    let flooder = std::sync::Arc::new(flooder);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (f, s) = (flooder.clone(), stop.clone());
    let flood = std::thread::Builder::new()
        .name("flood".into())
        .spawn(move || {
            let mut bad = proxy_at([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], 1);
            let mut sent = 0_u64;
            while !s.load(std::sync::atomic::Ordering::Relaxed) {
                bad.sequence += 1;
                let _ = f.send_raw(&f.keys().proxy, encode_cdr(&bad));
                let _ = f.heartbeat(bad.sequence);
                sent += 2;
            }
            sent
        })
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // Meanwhile the app's commands get through: arm with heartbeats, then disarm.
    drain(&streams);
    let mut heartbeat = heartbeats(&client);
    assert!(
        arm_with_heartbeats(&client, &streams, &mut heartbeat, 3.0),
        "the app's arm did not get through the flood"
    );
    client.control(ControlAction::Disarm).unwrap();
    let disarmed = wait_for(&streams, 3.0, &mut heartbeat, |s| {
        s.safety_state == SafetyState::Idle as u8 && s.safety_cause == SafetyCause::Commanded as u8
    });
    assert!(
        disarmed.is_some(),
        "the app's disarm did not get through the flood"
    );
    // The state stream keeps its rate during the flood: no long silence, no silent loss.
    drain(&streams);
    let mut arrivals = Vec::new();
    let end = std::time::Instant::now() + Duration::from_secs(1);
    let mut samples = Vec::new();
    while std::time::Instant::now() < end {
        if let Ok(s) = streams.state.recv_timeout(Duration::from_millis(50)) {
            arrivals.push(std::time::Instant::now());
            samples.push(s);
        }
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let sent = flood.join().unwrap();
    let longest = arrivals
        .windows(2)
        .map(|w| w[1] - w[0])
        .max()
        .unwrap_or(Duration::from_secs(1));
    eprintln!(
        "flood of {sent} messages: {} state samples in 1 s, longest silence {longest:?}",
        samples.len()
    );
    assert!(samples.len() > 500, "only {} samples in 1 s", samples.len());
    assert!(
        longest < Duration::from_millis(250),
        "the state stopped for {longest:?}"
    );
    check_gaps(&samples, &streams);
}

#[test]
fn listening_off_loopback_needs_insecure_network_and_the_status_says_so() {
    let _turn = serial();
    // Refused without the flag, with the reason and the way out.
    let out = std::process::Command::new(rehab_tests::process::device_binary())
        .args([
            "--sim",
            "planar",
            "--listen",
            "tcp/0.0.0.0:0",
            "--duration",
            "1",
        ])
        .env(
            "REHAB_ASSETS",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../assets"),
        )
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "listened on every interface: {stderr}"
    );
    assert!(
        stderr.contains("refusing to listen on") && stderr.contains("--insecure-network"),
        "{stderr}"
    );
    // With the flag it runs, and every status message names the open endpoint (the console
    // shows it); the client reaches it on loopback.
    let port = rehab_tests::process::free_port();
    let device = DeviceProcess::start_at(
        "planar",
        &format!("tcp/0.0.0.0:{port}"),
        &format!("tcp/127.0.0.1:{port}"),
        &["--insecure-network"],
    );
    let (_client, streams) = device.client();
    let status = streams
        .status
        .recv_timeout(Duration::from_secs(5))
        .expect("status");
    assert_eq!(
        status.insecure_listen.as_deref(),
        Some(format!("tcp/0.0.0.0:{port}").as_str())
    );
}

#[test]
fn a_malformed_zenoh_runtime_is_refused_at_start_with_the_reason_not_a_panic() {
    // The device process and the app (whose embedded device inherits the variable).
    for binary in [
        rehab_tests::process::device_binary(),
        rehab_tests::process::rehab_binary(),
    ] {
        let out = std::process::Command::new(&binary)
            .arg("--help")
            .env("ZENOH_RUNTIME", "(rx: handover)")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "{} started: {stderr}",
            binary.display()
        );
        assert!(
            stderr.contains("ZENOH_RUNTIME=\"(rx: handover)\" is not a layout of zenoh's runtimes")
                && !stderr.contains("panicked"),
            "{}: {stderr}",
            binary.display()
        );
    }
}
