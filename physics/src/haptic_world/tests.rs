//! Tests of the haptic world.

use super::*;

fn wall_world() -> HapticWorld {
    let mut w = HapticWorld::new(HapticWorldConfig {
        planar: Some(0.0),
        ..HapticWorldConfig::default()
    })
    .unwrap();
    // A wall whose face is at x = 0.05.
    w.add_obstacle(
        ObstacleShape::Cuboid {
            half_extents: [0.01, 0.2, 0.05],
        },
        [0.06, 0.0, 0.0],
        2000.0,
    )
    .unwrap();
    w
}

#[test]
fn proxy_follows_the_handle_in_free_space() {
    let mut w = HapticWorld::new(HapticWorldConfig::default()).unwrap();
    let hand = HandleMotion {
        position: [0.02, -0.01, 0.03],
        velocity: [0.0; 3],
    };
    let mut f = HapticFrame::default();
    for _ in 0..2000 {
        f = w.step(&hand);
    }
    for i in 0..3 {
        assert!(
            (f.proxy_position[i] - hand.position[i]).abs() < 1e-4,
            "{f:?}"
        );
    }
    assert_eq!(f.plane_count, 0);
}

#[test]
fn proxy_stays_outside_a_wall_and_reports_its_plane() {
    let mut w = wall_world();
    // The hand pushes 3 cm into the wall.
    let hand = HandleMotion {
        position: [0.08, 0.0, 0.0],
        velocity: [0.0; 3],
    };
    let mut f = HapticFrame::default();
    for _ in 0..3000 {
        f = w.step(&hand);
        // The proxy's centre never passes the face minus its radius (by more than 1 mm).
        assert!(f.proxy_position[0] < 0.05 - 0.006 + 0.001, "{f:?}");
    }
    assert_eq!(f.plane_count, 1, "{f:?}");
    let p = f.planes[0];
    assert!((p.normal[0] + 1.0).abs() < 1e-9, "{p:?}");
    // The plane passes where the proxy's centre touches: x = 0.044, normal −x → offset −0.044.
    assert!((p.offset + 0.044).abs() < 1e-3, "{p:?}");
    assert_eq!(p.stiffness, 2000.0);
    // What the hand feels: pushed back (−x) by coupling and wall together.
    let force = f.force_on_hand(&hand);
    assert!(force[0] < -(1000.0 + 2000.0) * 0.035 * 0.95, "{force:?}");
    let clearance = w.proxy_clearance(0.01).unwrap();
    assert!(clearance > -0.001, "{clearance}");
}

#[test]
fn fast_hand_does_not_tunnel_through_a_thin_wall() {
    let mut w = HapticWorld::new(HapticWorldConfig {
        planar: Some(0.0),
        ..HapticWorldConfig::default()
    })
    .unwrap();
    w.add_obstacle(
        ObstacleShape::Cuboid {
            half_extents: [0.002, 0.2, 0.05],
        },
        [0.05, 0.0, 0.0],
        2000.0,
    )
    .unwrap();
    // The handle jumps 20 cm past the wall (a proxy force of 200 N).
    let hand = HandleMotion {
        position: [0.2, 0.0, 0.0],
        velocity: [0.0; 3],
    };
    for _ in 0..2000 {
        let f = w.step(&hand);
        assert!(f.proxy_position[0] < 0.05, "tunnelled: {f:?}");
    }
}

#[test]
fn same_inputs_give_bit_identical_frames() {
    let run = || {
        let mut w = wall_world();
        let mut out = Vec::new();
        for i in 0..1500 {
            let t = f64::from(i) * 0.001;
            let hand = HandleMotion {
                position: [0.07 * (3.0 * t).sin(), 0.03 * (5.0 * t).cos(), 0.0],
                velocity: [0.21 * (3.0 * t).cos(), -0.15 * (5.0 * t).sin(), 0.0],
            };
            out.push(w.step(&hand));
        }
        out
    };
    let (a, b) = (run(), run());
    assert!(
        a.iter().any(|f| f.plane_count > 0),
        "the run touches the wall"
    );
    for (fa, fb) in a.iter().zip(&b) {
        assert_eq!(
            fa.proxy_position.map(f64::to_bits),
            fb.proxy_position.map(f64::to_bits)
        );
        assert_eq!(
            fa.coupling_force_on_proxy.map(f64::to_bits),
            fb.coupling_force_on_proxy.map(f64::to_bits)
        );
        assert_eq!(fa, fb);
    }
}

#[test]
fn held_object_weighs_on_the_hand_and_feels_the_table() {
    let mut w = HapticWorld::new(HapticWorldConfig {
        proxy_start: [0.0, 0.0, 0.1],
        ..HapticWorldConfig::default()
    })
    .unwrap();
    // Table top at z = 0.
    w.add_obstacle(
        ObstacleShape::Cuboid {
            half_extents: [0.3, 0.3, 0.02],
        },
        [0.0, 0.0, -0.02],
        3000.0,
    )
    .unwrap();
    let glass = w
        .add_object(&ObjectSpec {
            shape: ObstacleShape::Cylinder {
                half_height: 0.06,
                radius: 0.035,
            },
            position: [0.0, 0.045, 0.1],
            mass: 0.3,
            friction: 0.8,
            stiffness: 3000.0,
        })
        .unwrap();
    w.grasp(glass).unwrap();
    assert_eq!(w.grasp(glass), Err(HapticWorldError::AlreadyHolding(glass)));
    let hand = HandleMotion {
        position: [0.0, 0.0, 0.1],
        velocity: [0.0; 3],
    };
    let mut f = HapticFrame::default();
    for _ in 0..3000 {
        f = w.step(&hand);
    }
    // Weight: the proxy hangs below the hand by m·g/K, the hand is pulled down by m·g.
    let force = f.force_on_hand(&hand);
    assert!((force[2] + 0.3 * 9.81).abs() < 0.05, "{force:?}");
    let g = w.object_state(glass).unwrap();
    assert!((g.position[1] - 0.045).abs() < 1e-3, "{g:?}");
    assert!(g.tilt < 0.01, "{g:?}");
    // Lower the hand until the glass stands on the table: a plane with +z normal appears.
    let low = HandleMotion {
        position: [0.0, 0.0, 0.04],
        velocity: [0.0; 3],
    };
    for _ in 0..3000 {
        f = w.step(&low);
    }
    assert!(
        f.planes().iter().any(|p| p.normal[2] > 0.99),
        "table plane under the held glass: {f:?}"
    );
    let g = w.object_state(glass).unwrap();
    assert!(
        (g.position[2] - 0.06).abs() < 2e-3,
        "glass on the table: {g:?}"
    );
    assert_eq!(w.release(), Some(glass));
    assert_eq!(w.release(), None);
}

#[test]
fn mirrored_frame_renders_the_mirrored_force() {
    let mut w = wall_world();
    let hand = HandleMotion {
        position: [0.06, 0.01, 0.0],
        velocity: [0.01, 0.0, 0.0],
    };
    let mut f = HapticFrame::default();
    for _ in 0..500 {
        f = w.step(&hand);
    }
    let mirrored_hand = HandleMotion {
        position: [-0.06, 0.01, 0.0],
        velocity: [-0.01, 0.0, 0.0],
    };
    let a = f.force_on_hand(&hand);
    let b = f.mirrored_x().force_on_hand(&mirrored_hand);
    assert!(f.plane_count > 0);
    assert!(
        (a[0] + b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
        "{a:?} {b:?}"
    );
}

#[test]
fn bad_configuration_names_the_field() {
    let e = HapticWorld::new(HapticWorldConfig {
        proxy_mass: 0.001,
        ..HapticWorldConfig::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("proxy_mass"), "{e}");
    let e = HapticWorld::new(HapticWorldConfig {
        coupling: VirtualCoupling {
            stiffness: 100.0,
            damping: -1.0,
        },
        ..HapticWorldConfig::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("coupling_damping"), "{e}");
    let mut w = HapticWorld::new(HapticWorldConfig::default()).unwrap();
    let e = w
        .add_obstacle(ObstacleShape::Ball { radius: -0.1 }, [0.0; 3], 1000.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("radius"), "{e}");
    assert_eq!(
        w.grasp(BodyId(7)),
        Err(HapticWorldError::NoSuchObject(BodyId(7)))
    );
}
