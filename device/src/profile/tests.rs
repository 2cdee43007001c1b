//! Tests of the device profiles.

use super::*;

fn shipped() -> Vec<DeviceProfile> {
    let dir = default_profile_dir();
    DeviceProfile::available(&dir)
        .iter()
        .map(|n| DeviceProfile::find(n, &dir).unwrap())
        .collect()
}

#[test]
fn every_shipped_profile_loads() {
    let names: Vec<String> = shipped().into_iter().map(|p| p.name).collect();
    for expected in [
        "bedside",
        "planar",
        "endpoint3d",
        "elise3r",
        "wrist",
        "nerebot",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "missing {expected}: {names:?}"
        );
    }
}

#[test]
fn a_wire_driven_profile_needs_three_anchors_and_room_above_the_pretension() {
    let dir = default_profile_dir();
    let good = DeviceProfile::find("nerebot", &dir).unwrap();
    assert_eq!(good.rate_hz, 2000.0);
    let with = |k: KinematicsProfile| {
        let mut p = good.clone();
        p.kinematics = k;
        p.validate(Path::new("nerebot.toml"))
            .unwrap_err()
            .to_string()
    };
    let e = with(KinematicsProfile::WireDriven {
        anchors: vec![[0.6, 0.0, 0.8], [-0.3, 0.5, 0.8]],
        pretension: 2.0,
        max_tension: 100.0,
        limb_weight: 20.0,
    });
    assert!(e.contains("kinematics.anchors"), "{e}");
    let e = with(KinematicsProfile::WireDriven {
        anchors: vec![[0.6, 0.0, 0.8], [-0.3, 0.5, 0.8], [-0.3, -0.5, 0.8]],
        pretension: 20.0,
        max_tension: 10.0,
        limb_weight: 20.0,
    });
    assert!(e.contains("kinematics.max_tension"), "{e}");
}

#[test]
fn elise_forward_kinematics_matches_the_spec_check() {
    // devices-and-safety.md: φ = (−1, 1.9008, 0.8899) rad → end point (0.3016, 0.0893) m.
    let p = DeviceProfile::find("elise3r", &default_profile_dir()).unwrap();
    let mut q = [0.0; MAX_DOF];
    q[..3].copy_from_slice(&[-1.0, 1.9008, 0.8899]);
    let hand = p.hand_point(&q);
    assert!(
        (hand[0] - 0.3016).abs() < 5e-4 && (hand[1] - 0.0893).abs() < 5e-4,
        "{hand:?}"
    );
}

#[test]
fn errors_name_file_and_field() {
    let dir = default_profile_dir();
    let text = std::fs::read_to_string(dir.join("planar.toml")).unwrap();
    let bad = text.replacen("mass = 2.0", "mass = -2.0", 1);
    let e = DeviceProfile::from_toml(&bad, Path::new("bad.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("axes[0].mass") && e.contains("-2"),
        "{e}"
    );
    let typo = text.replacen("viscous_friction", "viscous_fricton", 1);
    let e = DeviceProfile::from_toml(&typo, Path::new("t.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("viscous_fricton"), "{e}");
    let e = DeviceProfile::find("nonexistent", &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("available: bedside"), "{e}");
}

#[test]
fn profile_safety_thresholds_have_upper_bounds() {
    let text = std::fs::read_to_string(default_profile_dir().join("planar.toml")).unwrap();
    for (from, to, field) in [
        (
            "watchdog_timeout = 0.02",
            "watchdog_timeout = 3600.0",
            "safety.watchdog_timeout",
        ),
        ("max_force = 15.0", "max_force = 1e9", "safety.max_force"),
        (
            "spike_threshold = 0.005",
            "spike_threshold = 1e9",
            "safety.spike_threshold",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let e = DeviceProfile::from_toml(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(field) && e.contains("largest allowed"),
            "{field}: {e}"
        );
    }
}
