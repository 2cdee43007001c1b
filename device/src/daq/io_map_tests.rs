//! Tests of the IO map.

#![allow(clippy::unwrap_used)]

use super::*;

fn shipped(name: &str) -> IoMap {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/io")
        .join(format!("{name}.toml"));
    IoMap::from_file(&path).unwrap()
}

#[test]
fn shipped_maps_are_valid_and_match_their_profiles() {
    let dir = crate::profile::default_profile_dir();
    for (map, profile) in [("t7_bedside", "bedside"), ("t7_planar_xy", "planar_xy")] {
        let m = shipped(map);
        let p = crate::profile::DeviceProfile::find(profile, &dir).unwrap();
        m.check_profile(&p).unwrap();
    }
}

#[test]
fn nonsense_is_refused_with_the_field_named() {
    let good = shipped("t7_planar_xy");
    type Change = Box<dyn Fn(&mut IoMap)>;
    let cases: Vec<(&str, Change)> = vec![
        (
            "axis[0].load_cell.newtons_per_volt",
            Box::new(|m| m.axis[0].load_cell.newtons_per_volt = 0.0),
        ),
        (
            "accelerometer.ain",
            Box::new(|m| {
                if let Some(a) = m.accelerometer.as_mut() {
                    a.ain = 1; // axis y's load cell
                }
            }),
        ),
        (
            "axis[1].load_cell.max_volts",
            Box::new(|m| m.axis[1].load_cell.max_volts = -1.0),
        ),
        (
            "axis[0].load_cell.min_volts",
            Box::new(|m| m.axis[0].load_cell.min_volts = f64::NAN),
        ),
        (
            "axis[0].amplifier.max_volts",
            Box::new(|m| m.axis[0].amplifier.max_volts = 7.0),
        ),
        (
            "daq.watchdog_timeout",
            Box::new(|m| m.daq.watchdog_timeout = 0),
        ),
        (
            "axis[0].encoder.dio",
            Box::new(|m| m.axis[0].encoder.dio = 4),
        ),
        (
            "axis[1].amplifier.dac",
            Box::new(|m| m.axis[1].amplifier.dac = 0),
        ),
        (
            "axis[0].amplifier.centre_volts",
            Box::new(|m| m.axis[0].amplifier.centre_volts = 6.0),
        ),
        (
            "enable.dio",
            Box::new(|m| m.enable.dio = m.axis[0].limits.min.dio),
        ),
        (
            "daq.request_timeout",
            Box::new(|m| m.daq.request_timeout = 0.0),
        ),
        (
            "calibration.travel[0]",
            Box::new(|m| {
                m.calibration = Some(CalibrationRecord {
                    date: "x".into(),
                    known_force: 10.0,
                    travel: vec![-0.3, 0.2],
                    notes: vec![],
                })
            }),
        ),
    ];
    for (field, change) in cases {
        let mut m = good.clone();
        change(&mut m);
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
        // A map that makes no sense is never written.
        let path = std::env::temp_dir().join(format!("rehab-iomap-{}.toml", std::process::id()));
        assert!(m.write(&path).is_err());
    }
}

#[test]
fn digital_lines_honour_their_active_level() {
    let low = DigitalLine {
        dio: 3,
        active_high: false,
    };
    assert!(low.is_on(0));
    assert!(!low.is_on(1 << 3));
    assert_eq!(low.set(0, false), 1 << 3);
    let high = DigitalLine {
        dio: 12,
        active_high: true,
    };
    assert_eq!(high.set(0, true), 1 << 12);
    assert_eq!(high.set(1 << 12 | 1, false), 1);
}
