//! Tests of the protocol: messages, their encoding and validation, against docs/protocol.md.

use super::*;
use crate::control_loop::{LoopCommand, MAX_PLANES, SafetyCause, SafetyState, StateSample};
use crate::profile::default_profile_dir;
use crate::profile::{DeviceProfile, MAX_DOF};

fn planar() -> DeviceProfile {
    DeviceProfile::find("planar", &default_profile_dir()).unwrap()
}

fn proxy_msg() -> ProxyCommandMsg {
    ProxyCommandMsg {
        version: PROTOCOL_VERSION,
        plane_count: 0,
        sequence: 7,
        position: [0.01, 0.02, 0.0, 0.0, 0.0, 0.0],
        velocity: [0.0; MAX_DOF],
        coupling_stiffness: 1000.0,
        coupling_damping: 10.0,
        planes: [PlaneMsg::default(); MAX_PLANES],
    }
}

/// The byte layout docs/protocol.md gives for the state message.
#[test]
fn state_layout_matches_the_documentation() {
    let mut s = StateSample {
        sequence: 42,
        time: 1.5,
        ..Default::default()
    };
    s.position[0] = 0.25;
    s.safety = SafetyState::Armed;
    s.cause = SafetyCause::Armed;
    s.upper_arm_acceleration = Some(9.5);
    let bytes = encode_cdr(&DeviceStateMsg::from_sample(&s, 2));
    assert_eq!(&bytes[..4], &[0, 1, 0, 0], "CDR little-endian header");
    let body = &bytes[4..];
    assert_eq!(body.len(), 304);
    let u32_at = |o: usize| u32::from_le_bytes(body[o..o + 4].try_into().unwrap());
    let u64_at = |o: usize| u64::from_le_bytes(body[o..o + 8].try_into().unwrap());
    let f64_at = |o: usize| f64::from_le_bytes(body[o..o + 8].try_into().unwrap());
    assert_eq!(u32_at(0), PROTOCOL_VERSION);
    assert_eq!(u32_at(4), 2);
    assert_eq!(u64_at(8), 42);
    assert_eq!(f64_at(16), 1.5);
    assert_eq!(f64_at(24), 0.25);
    assert_eq!(body[288], SafetyState::Armed as u8);
    assert_eq!(body[289], SafetyCause::Armed as u8);
    assert_eq!(body[290], 1, "accelerometer fitted");
    assert_eq!(f64_at(296), 9.5);
    let back = DeviceStateMsg::decode(&bytes).unwrap();
    assert_eq!(back.sequence, 42);
    assert_eq!(back.upper_arm_acceleration(), Some(9.5));
}

#[test]
fn a_version_1_state_is_refused_live_and_read_from_a_recording() {
    // Version 1's layout: the same fields up to the safety cause, nothing after.
    let mut s = StateSample {
        sequence: 7,
        ..Default::default()
    };
    s.position[1] = -0.1;
    let mut bytes = encode_cdr(&DeviceStateMsg::from_sample(&s, 2));
    bytes.truncate(4 + 290);
    bytes[4..8].copy_from_slice(&1u32.to_le_bytes());
    let e = DeviceStateMsg::decode(&bytes).unwrap_err().to_string();
    assert!(
        e.contains("protocol version 1") && e.contains("speaks 2"),
        "{e}"
    );
    let old = DeviceStateMsg::decode_recorded(&bytes).unwrap();
    assert_eq!((old.version, old.sequence, old.position[1]), (1, 7, -0.1));
    assert_eq!(old.upper_arm_acceleration(), None);
    // A newer device's state is refused by name too, and so is a truncated one.
    let mut newer = encode_cdr(&DeviceStateMsg::from_sample(&s, 2));
    newer[4..8].copy_from_slice(&3u32.to_le_bytes());
    let e = DeviceStateMsg::decode_recorded(&newer)
        .unwrap_err()
        .to_string();
    assert!(e.contains("protocol version 3"), "{e}");
    assert!(DeviceStateMsg::decode_recorded(&bytes[..100]).is_err());
}

#[test]
fn proxy_layout_is_fixed() {
    let bytes = encode_cdr(&proxy_msg());
    // header 4 + u32 + u32 + u64 + 12 f64 + 2 f64 + 4 planes × 8 f64
    assert_eq!(bytes.len(), 4 + 16 + 8 * (12 + 2 + 4 * 8));
}

#[test]
fn malformed_commands_are_rejected_with_the_reason() {
    let p = planar();
    assert!(validate_proxy(&encode_cdr(&proxy_msg()), &p).is_ok());
    let cases: Vec<(ProxyCommandMsg, &str)> = vec![
        (
            ProxyCommandMsg {
                version: 1,
                ..proxy_msg()
            },
            "protocol version 1",
        ),
        (
            {
                let mut m = proxy_msg();
                m.position[1] = f64::NAN;
                m
            },
            "position[1] = NaN",
        ),
        (
            {
                let mut m = proxy_msg();
                m.velocity[0] = f64::INFINITY;
                m
            },
            "velocity[0] = inf",
        ),
        (
            ProxyCommandMsg {
                coupling_stiffness: 1e6,
                ..proxy_msg()
            },
            "coupling_stiffness = 1000000",
        ),
        (
            {
                let mut m = proxy_msg();
                m.position[0] = 5.0;
                m
            },
            "position[0] = 5",
        ),
        (
            ProxyCommandMsg {
                plane_count: 9,
                ..proxy_msg()
            },
            "plane_count = 9",
        ),
        (
            {
                let mut m = proxy_msg();
                m.plane_count = 1;
                m.planes[0].normal = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                m
            },
            "unit vector",
        ),
        (
            {
                let mut m = proxy_msg();
                m.plane_count = 1;
                m.planes[0].normal = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                m.planes[0].offset = 1e308;
                m
            },
            "planes[0].offset = 100000000",
        ),
    ];
    for (msg, expect) in cases {
        let e = validate_proxy(&encode_cdr(&msg), &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "{e} (expected {expect})");
    }
    let bytes = encode_cdr(&proxy_msg());
    assert_eq!(bytes.len(), PROXY_BYTES);
    let e = validate_proxy(&bytes[..50], &p).unwrap_err().to_string();
    assert!(e.contains("cannot decode proxy command"), "{e}");
    // Trailing bytes: another layout, refused.
    let mut long = bytes.clone();
    long.extend_from_slice(&[0; 8]);
    let e = validate_proxy(&long, &p).unwrap_err().to_string();
    assert!(e.contains("expected exactly"), "{e}");
    // Size limits per key, and a ping of any other size is not echoed.
    assert_eq!(max_payload("rehab/device/x/cmd/proxy"), PROXY_BYTES);
    assert_eq!(max_payload("rehab/device/x/cmd/control"), MAX_JSON_BYTES);
    assert!(validate_ping(&vec![0; 10_000_000]).is_err());
    let ping = encode_cdr(&HeartbeatMsg {
        version: PROTOCOL_VERSION,
        reserved: 0,
        sequence: 1,
        sender_time: 0.0,
    });
    assert_eq!(ping.len(), HEARTBEAT_BYTES);
    assert!(validate_ping(&ping).is_ok());
}

#[test]
fn control_messages() {
    let p = planar();
    assert_eq!(
        validate_control(br#"{"version":2,"action":"arm"}"#, &p),
        Ok(LoopCommand::Arm)
    );
    let e = validate_control(br#"{"version":2,"action":"dance"}"#, &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown action \"dance\""), "{e}");
    let e = validate_control(br#"{"version":3,"action":"arm"}"#, &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("version 3"), "{e}");
    let e = validate_control(
        br#"{"version":2,"action":"set_admittance","mass":2,"damping":1,"stiffness":0}"#,
        &p,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("B_min"), "{e}");
    assert!(
        validate_control(
            br#"{"version":2,"action":"set_admittance","mass":2,"damping":10,"stiffness":50}"#,
            &p
        )
        .is_ok()
    );
    assert!(validate_control(b"not json", &p).is_err());
    // An immovable handle (mass 1e300) or a gain with a typo is refused, never ignored.
    let e = validate_control(
        br#"{"version":2,"action":"set_admittance","mass":1e300,"damping":10,"stiffness":0}"#,
        &p,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("set_admittance.mass") && e.contains("largest"),
        "{e}"
    );
    let e = validate_control(br#"{"version":2,"action":"arm","force":true}"#, &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field \"force\""), "{e}");
    let e = validate_patient_target(br#"{"version":2,"target":[0,0,0],"speed":9}"#, &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn assistance_validation() {
    let p = planar();
    let ok = AssistanceMsg {
        version: PROTOCOL_VERSION,
        enabled: 1,
        sequence: 1,
        reference_position: [0.0; MAX_DOF],
        reference_velocity: [0.0; MAX_DOF],
        start: [0.0; MAX_DOF],
        target: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
        stiffness: 1000.0,
        damping: 5.0,
        side_stiffness: [1000.0, 1000.0, 5000.0, 0.0, 0.0, 0.0],
    };
    assert_eq!(
        encode_cdr(&ok).len(),
        ASSISTANCE_BYTES,
        "docs/protocol.md: 276 bytes"
    );
    assert!(matches!(
        validate_assistance(&encode_cdr(&ok), &p),
        Ok(LoopCommand::Assistance(_))
    ));
    assert_eq!(
        validate_assistance(&encode_cdr(&AssistanceMsg { enabled: 0, ..ok }), &p),
        Ok(LoopCommand::ClearAssistance)
    );
    let e = validate_assistance(
        &encode_cdr(&AssistanceMsg {
            stiffness: 1e5,
            ..ok
        }),
        &p,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("stiffness = 100000"), "{e}");
    let mut far = ok;
    far.target[0] = 3.0;
    assert!(
        validate_assistance(&encode_cdr(&far), &p)
            .unwrap_err()
            .to_string()
            .contains("target[0] = 3")
    );
}

#[test]
fn keys_and_ids() {
    let k = DeviceKeys::new("planar-1").unwrap();
    assert_eq!(k.state, "rehab/device/planar-1/state");
    assert_eq!(k.proxy, "rehab/device/planar-1/cmd/proxy");
    assert!(DeviceKeys::new("a/b").is_err());
    assert!(DeviceKeys::new("").is_err());
}
