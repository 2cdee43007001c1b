//! Property tests of every decoder the network or a file reaches on the device side: arbitrary
//! bytes on each command key (CDR and JSON) never panic the validators, and a command they
//! accept never drives the control loop to a non-finite force; arbitrary text as a device
//! profile or an IO map never panics the loaders (it is refused with a message instead).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use rehab_device::control_loop::{ControlLoop, LoopCommand};
use rehab_device::daq::io_map::IoMap;
use rehab_device::driver::SensorReading;
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::protocol::{
    self, AssistanceMsg, PROTOCOL_VERSION, PlaneMsg, ProxyCommandMsg, encode_cdr,
};
use std::path::Path;

fn planar() -> DeviceProfile {
    DeviceProfile::find("planar", &default_profile_dir()).unwrap()
}

/// Any f64, the awkward ones (NaN, ±inf, huge, subnormal) weighted in.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e308),
        Just(-1e308),
        Just(f64::MIN_POSITIVE / 2.0),
        -1.0..1.0,
        any::<f64>(),
    ]
}

fn six() -> impl Strategy<Value = [f64; MAX_DOF]> {
    proptest::array::uniform6(any_f64())
}

prop_compose! {
    fn proxy()(position in six(), velocity in six(), k in any_f64(), b in any_f64(),
               count in 0u32..6, normal in six(), offset in any_f64(), stiffness in any_f64())
               -> ProxyCommandMsg {
        let plane = PlaneMsg { normal, offset, stiffness };
        ProxyCommandMsg {
            version: PROTOCOL_VERSION,
            plane_count: count,
            sequence: 1,
            position,
            velocity,
            coupling_stiffness: k,
            coupling_damping: b,
            planes: [plane; 4],
        }
    }
}

prop_compose! {
    fn assistance()(reference in six(), velocity in six(), start in six(), target in six(),
                    k in any_f64(), d in any_f64(), side in six()) -> AssistanceMsg {
        AssistanceMsg {
            version: PROTOCOL_VERSION,
            enabled: 1,
            sequence: 1,
            reference_position: reference,
            reference_velocity: velocity,
            start,
            target,
            stiffness: k,
            damping: d,
            side_stiffness: side,
        }
    }
}

/// Ticks an armed loop with `command` applied each tick; every motor force stays finite.
fn forces_stay_finite(command: LoopCommand) {
    let mut control = ControlLoop::new(planar(), 1e-3).unwrap();
    control.apply(&LoopCommand::Heartbeat);
    control.apply(&LoopCommand::Arm);
    for tick in 0..200 {
        control.apply(&command);
        let mut reading = SensorReading {
            limb_present: true,
            ..SensorReading::default()
        };
        reading.position[0] = 1e-4 * f64::from(tick);
        let (out, sample) = control.tick(Ok(reading));
        assert!(
            out.force
                .iter()
                .chain(sample.rendered_force.iter())
                .all(|f| f.is_finite()),
            "non-finite force from an accepted {command:?}: {out:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic_a_validator(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let p = planar();
        let _ = protocol::validate_proxy(&bytes, &p);
        let _ = protocol::validate_assistance(&bytes, &p);
        let _ = protocol::validate_heartbeat(&bytes);
        let _ = protocol::validate_ping(&bytes);
        let _ = protocol::validate_control(&bytes, &p);
        let _ = protocol::validate_patient_target(&bytes, &p);
    }

    #[test]
    fn arbitrary_json_never_panics_the_json_validators(text in "\\PC{0,200}") {
        let p = planar();
        let _ = protocol::validate_control(text.as_bytes(), &p);
        let _ = protocol::validate_patient_target(text.as_bytes(), &p);
    }

    #[test]
    fn an_accepted_proxy_never_yields_a_non_finite_force(m in proxy()) {
        if let Ok(command) = protocol::validate_proxy(&encode_cdr(&m), &planar()) {
            forces_stay_finite(command);
        }
    }

    #[test]
    fn an_accepted_assistance_never_yields_a_non_finite_force(m in assistance()) {
        if let Ok(command) = protocol::validate_assistance(&encode_cdr(&m), &planar()) {
            forces_stay_finite(command);
        }
    }

    #[test]
    fn an_accepted_admittance_never_yields_a_non_finite_force(
        mass in any_f64(), damping in any_f64(), stiffness in any_f64()
    ) {
        let json = serde_json::json!({
            "version": 2, "action": "set_admittance",
            "mass": mass, "damping": damping, "stiffness": stiffness,
        })
        .to_string();
        if let Ok(command) = protocol::validate_control(json.as_bytes(), &planar()) {
            forces_stay_finite(command);
        }
    }

    #[test]
    fn arbitrary_text_never_panics_the_profile_and_io_map_loaders(text in "\\PC{0,400}") {
        let _ = DeviceProfile::from_toml(&text, Path::new("fuzz.toml"));
        if let Ok(map) = toml::from_str::<IoMap>(&text) {
            let _ = map.validate();
        }
    }

    #[test]
    fn a_mutated_shipped_profile_never_panics_the_loader(cut in 0usize..4000, byte in any::<u8>()) {
        let text = std::fs::read_to_string(default_profile_dir().join("planar.toml")).unwrap();
        let mut bytes = text.into_bytes();
        let at = cut % bytes.len();
        bytes[at] = byte;
        if let Ok(text) = String::from_utf8(bytes) {
            let _ = DeviceProfile::from_toml(&text, Path::new("planar.toml"));
        }
    }
}
