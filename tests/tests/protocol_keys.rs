//! Every key docs/protocol.md documents has a round trip through a real `rehab-device` process:
//! the test reads the key table of the document and fails when a documented key has no check
//! here (or a check here names a key the document does not have). Each command key is sent by a
//! client in this process and its effect read back from the device's own published keys.

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::disallowed_methods)] // Wall-clock timeouts of a test harness.

use rehab_device::control_loop::{SafetyCause, SafetyState};
use rehab_device::profile::MAX_DOF;
use rehab_device::protocol::{
    AssistanceMsg, ControlAction, GLOBAL_ESTOP_KEY, PROTOCOL_VERSION, SessionAction,
    SessionSummaryMsg, StationSummaryMsg,
};
use rehab_tests::process::{
    DeviceProcess, arm_with_heartbeats, collect, drain, heartbeats, proxy_at, serial, wait_for,
};
use std::time::Duration;
use zenoh::Wait as _;

/// The keys of the table in docs/protocol.md, as written there (`rehab/device/<id>/state`, …).
fn documented_keys() -> Vec<String> {
    let doc = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/protocol.md");
    let text = std::fs::read_to_string(doc).unwrap();
    text.lines()
        .filter_map(|line| line.strip_prefix("| `"))
        .filter_map(|rest| rest.split_once('`').map(|(key, _)| key.to_owned()))
        .filter(|key| key.starts_with("rehab/"))
        .collect()
}

/// The next refusal of a command on the key ending in `suffix` (others are skipped).
fn refusal_on(
    streams: &rehab_device::client::DeviceStreams,
    suffix: &str,
    timeout: Duration,
) -> rehab_device::protocol::RejectedMsg {
    loop {
        let r = streams.rejected.recv_timeout(timeout).expect("a rejection");
        if r.key.ends_with(suffix) {
            return r;
        }
    }
}

/// The keys this test checks, in the order it checks them.
const CHECKED: &[&str] = &[
    "rehab/device/<id>/alive",
    "rehab/device/<id>/profile",
    "rehab/device/<id>/emg/montage",
    "rehab/device/<id>/emg",
    "rehab/device/<id>/state",
    "rehab/device/<id>/sim/arm_truth",
    "rehab/device/<id>/status",
    "rehab/device/<id>/stats",
    "rehab/device/<id>/cmd/ping",
    "rehab/device/<id>/pong",
    "rehab/device/<id>/input",
    "rehab/device/<id>/cmd/patient",
    "rehab/device/<id>/cmd/heartbeat",
    "rehab/device/<id>/cmd/control",
    "rehab/device/<id>/cmd/proxy",
    "rehab/device/<id>/cmd/assistance",
    "rehab/device/<id>/rejected",
    "rehab/device/<id>/estop",
    "rehab/device/<id>/cmd/summary",
    "rehab/device/<id>/summary",
    "rehab/device/<id>/cmd/session",
    "rehab/device/<id>/session",
    "rehab/estop",
];

#[test]
fn the_test_covers_exactly_the_documented_keys() {
    let documented = documented_keys();
    assert!(documented.len() >= 10, "no key table found: {documented:?}");
    for key in &documented {
        assert!(
            CHECKED.contains(&key.as_str()),
            "docs/protocol.md documents {key}, but it has no round trip through the device process"
        );
    }
    for key in CHECKED {
        assert!(
            documented.iter().any(|k| k == key),
            "{key} is checked here but not documented in docs/protocol.md"
        );
    }
}

#[test]
fn every_documented_key_round_trips_through_the_device_process() {
    let _turn = serial();
    let device = DeviceProcess::start(
        "planar",
        &[
            "--patient",
            "healthy",
            "--inject-fault",
            "mark@2.0",
            "--inject-fault",
            "release@2.2",
            "--emg",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/emg/planar_arm.toml"),
        ],
    );
    // alive: the liveliness token (the client waits for it).
    let (client, streams) = device.client();
    let timeout = Duration::from_secs(5);

    // profile: the queryable.
    assert_eq!(client.profile(timeout).unwrap().name, "planar");
    // emg/montage: the queryable; emg: blocks of whole scans of its channels.
    let montage = client.emg_montage(timeout).unwrap().expect("a montage");
    assert_eq!(montage.channel.len(), 4);
    let block = streams.emg.recv_timeout(timeout).expect("an EMG block");
    assert_eq!(block.channels, 4);
    assert_eq!(block.scans(), montage.block_scans());
    // state: at the control rate.
    drain(&streams);
    let states = collect(&streams, 0.5);
    assert!(states.len() > 200, "state stream");
    // The virtual patient wears an upper-arm accelerometer: in the state (protocol version 2)…
    let last = states.last().expect("a state");
    assert_eq!(last.version, PROTOCOL_VERSION);
    let radial = last
        .upper_arm_acceleration()
        .expect("an accelerometer reading");
    assert!(
        (3.0..12.0).contains(&radial),
        "radial acceleration {radial} m/s²"
    );
    // …and its true arm on sim/arm_truth, tick by tick beside the state.
    while streams.arm_truth.try_recv().is_ok() {}
    let a = streams
        .arm_truth
        .recv_timeout(timeout)
        .expect("the true arm");
    let b = streams
        .arm_truth
        .recv_timeout(timeout)
        .expect("the true arm");
    assert_eq!(b.sequence, a.sequence + 1, "every tick");
    assert!(
        a.joints.iter().all(|q| q.is_finite()) && a.joints[3] > 0.1,
        "{a:?}"
    );
    // status and stats: published on their own.
    let status = streams.status.recv_timeout(timeout).expect("status");
    assert_eq!(status.version, PROTOCOL_VERSION);
    // (The first report, at device time 0, may precede any tick.)
    let ticking = (0..5).any(|_| streams.stats.recv_timeout(timeout).expect("stats").ticks > 0);
    assert!(ticking, "stats never counted a tick");
    // cmd/ping → pong: the same sequence back.
    client.ping(4242, 1.5).unwrap();
    let pong = streams.pong.recv_timeout(timeout).expect("pong");
    assert_eq!((pong.sequence, pong.sender_time), (4242, 1.5));
    // input: the device's button (injected at 2 s), pressed then released.
    let pressed = streams.input.recv_timeout(timeout).expect("input");
    assert!(pressed.pressed && pressed.input == "user_button");
    // cmd/patient: the virtual patient moves the handle there.
    client.patient_target(&[0.05, 0.0, 0.0], Some(0.8)).unwrap();
    assert!(
        wait_for(&streams, 10.0, || {}, |s| s.position[0] > 0.03).is_some(),
        "cmd/patient did not move the handle"
    );
    client.patient_target(&[0.0, 0.0, 0.0], Some(0.8)).unwrap();
    // cmd/heartbeat + cmd/control: arm with heartbeats only, and stay armed past the watchdog.
    let mut heartbeat = heartbeats(&client);
    assert!(
        arm_with_heartbeats(&client, &streams, &mut heartbeat, 5.0),
        "cmd/control arm with cmd/heartbeat did not arm"
    );
    drain(&streams);
    let still = wait_for(&streams, 0.5, &mut heartbeat, |s| {
        s.safety_state != SafetyState::Armed as u8
    });
    assert!(
        still.is_none(),
        "heartbeats alone did not keep the device armed"
    );
    // cmd/proxy: the sequence applied comes back in the state, and the coupling renders a force
    // toward the proxy.
    let mut proxy = proxy_at([0.03, 0.0, 0.0, 0.0, 0.0, 0.0], 777);
    proxy.coupling_stiffness = 300.0;
    proxy.coupling_damping = 5.0;
    let pulled = wait_for(
        &streams,
        3.0,
        || client.send_proxy(&proxy).unwrap(),
        |s| s.proxy_sequence == 777 && s.rendered_force[0] > 1.0,
    );
    assert!(pulled.is_some(), "cmd/proxy was not rendered");
    // cmd/assistance: the dead-band law about a reference ahead of the hand pushes toward it.
    let mut assist = AssistanceMsg::from_command(None, 1);
    assist.enabled = 1;
    assist.reference_position[0] = 0.06;
    assist.target[0] = 0.1;
    assist.stiffness = 100.0;
    assist.damping = 2.0;
    let mut proxy = proxy_at([0.0; MAX_DOF], 778);
    proxy.coupling_stiffness = 0.0;
    let assisted = wait_for(
        &streams,
        3.0,
        || {
            client.send_proxy(&proxy).unwrap();
            client.send_assistance(&assist).unwrap();
        },
        |s| s.proxy_sequence == 778 && s.rendered_force[0] > 1.0,
    );
    assert!(
        assisted.is_some(),
        "cmd/assistance was not rendered by the device"
    );
    // rejected: a malformed assistance (NaN) is refused with its key and reason.
    let mut bad = assist;
    bad.stiffness = f64::NAN;
    client.send_assistance(&bad).unwrap();
    let refusal = refusal_on(&streams, "/cmd/assistance", timeout);
    assert!(refusal.reason.contains("stiffness"), "{}", refusal.reason);
    // estop: a controlled stop, latched.
    client.emergency_stop("protocol test", "estop key").unwrap();
    let stopped = wait_for(
        &streams,
        5.0,
        || {},
        |s| s.safety_state == SafetyState::Stopped as u8,
    )
    .expect("estop stopped the device");
    assert_eq!(stopped.safety_cause, SafetyCause::StopMessage as u8);
    // cmd/summary → summary: the app's session summary comes back in the station's, with the
    // device's own state (stopped, just above); a malformed one is refused.
    let watcher = zenoh::open(
        rehab_device::zenoh_config::ZenohArgs::client_of(&device.endpoint)
            .config()
            .unwrap(),
    )
    .wait()
    .unwrap();
    let summaries = watcher
        .declare_subscriber(client.keys().summary.clone())
        .wait()
        .unwrap();
    let session = SessionSummaryMsg {
        version: PROTOCOL_VERSION,
        patient: "p-17".into(),
        exercise: "clock_planar".into(),
        activity: "playing".into(),
        done: 3,
        total: 8,
        elapsed: 42.0,
        idle_alert: true,
    };
    client.send_session_summary(&session).unwrap();
    let end = std::time::Instant::now() + timeout;
    let station = loop {
        assert!(
            std::time::Instant::now() < end,
            "no station summary with the session"
        );
        let Ok(Some(sample)) = summaries.recv_timeout(Duration::from_millis(500)) else {
            continue;
        };
        let m: StationSummaryMsg = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
        if m.session.is_some() {
            break m;
        }
    };
    assert_eq!(station.session.as_ref(), Some(&session));
    assert_eq!(station.state, SafetyState::Stopped);
    client
        .send_raw(
            &client.keys().session_summary,
            br#"{"version":2,"patient":"p","exercise":"e","activity":"dancing","done":0,"total":0,"elapsed":0,"idle_alert":false}"#.to_vec(),
        )
        .unwrap();
    let refusal = refusal_on(&streams, "/cmd/summary", timeout);
    assert!(refusal.reason.contains("dancing"), "{}", refusal.reason);
    // cmd/session → session: a console's request, handed to the station's app; a bad one refused.
    client
        .request_session(SessionAction::Pause, "console:protocol-test")
        .unwrap();
    let request = streams
        .session_requests
        .recv_timeout(timeout)
        .expect("the session request was not handed on");
    assert_eq!(
        (request.action, request.source.as_str()),
        (SessionAction::Pause, "console:protocol-test")
    );
    client
        .send_raw(
            &client.keys().session_request,
            br#"{"version":2,"action":"dance","source":"x"}"#.to_vec(),
        )
        .unwrap();
    let refusal = refusal_on(&streams, "/cmd/session", timeout);
    assert!(refusal.reason.contains("dance"), "{}", refusal.reason);
    // rehab/estop: the global stop, after a reset back to idle.
    client.control(ControlAction::Reset).unwrap();
    assert!(
        wait_for(
            &streams,
            5.0,
            || {},
            |s| s.safety_state == SafetyState::Idle as u8
        )
        .is_some(),
        "reset"
    );
    client
        .send_raw(
            GLOBAL_ESTOP_KEY,
            b"{\"version\":1,\"source\":\"test\"}".to_vec(),
        )
        .unwrap();
    let stopped = wait_for(
        &streams,
        5.0,
        || {},
        |s| s.safety_state == SafetyState::Stopped as u8,
    )
    .expect("the global estop stopped the device");
    assert_eq!(stopped.safety_cause, SafetyCause::StopMessage as u8);
}
