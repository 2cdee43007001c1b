//! Tests of the clock game.

use super::*;

#[test]
fn eight_planar_and_four_spatial_targets() {
    let c = ClockConfig::default();
    let t = c.targets();
    assert_eq!(t.len(), 8);
    assert_eq!(t[0].0, "N");
    for (i, (_, p)) in t.iter().enumerate() {
        assert!((crate::metrics::trajectory::norm(p) - 0.14).abs() < 1e-12);
        let angle = p[0].atan2(p[1]);
        let expect = (i as f64 * 45.0).to_radians();
        assert!(
            ((angle - expect + 3.0 * std::f64::consts::PI) % (2.0 * std::f64::consts::PI)
                - std::f64::consts::PI)
                .abs()
                < 1e-12
        );
    }
    let s = ClockConfig {
        layout: ClockLayout::Spatial,
        ..ClockConfig::default()
    }
    .targets();
    assert_eq!(s.len(), 4);
    assert!(s.iter().all(|(_, p)| p[1] == 0.0));
    let left = ClockConfig {
        side: Side::Left,
        ..ClockConfig::default()
    }
    .targets();
    assert!(
        (left[2].1[0] + 0.14).abs() < 1e-12,
        "E is mirrored for the left arm"
    );
}

#[test]
fn bad_configuration_names_the_field() {
    let bad = [
        ("reach = -0.1", "reach = -0.1"),
        ("rounds = 0", "rounds = 0"),
        ("target_tolerance = 0.06", "target_tolerance = 0.06"),
        ("initial_stiffness = 5000.0", "initial_stiffness = 5000"),
        ("colour = 3", "unknown field `colour`"),
    ];
    for (toml_line, expect) in bad {
        let e = ClockConfig::from_toml(toml_line).unwrap_err().to_string();
        assert!(e.contains(expect), "{toml_line}: {e}");
    }
    assert!(ClockConfig::from_toml("layout = \"spatial\"\nrounds = 2").is_ok());
}

/// A hand that follows the reference exactly reaches every target, feels no assistance inside
/// the band, and the path turns green.
#[test]
fn a_perfect_hand_completes_every_reach() {
    let mut game = ClockGame::new(ClockConfig {
        initial_movement_time: 2.0,
        adaptation: AdaptationMode::Off,
        ..ClockConfig::default()
    })
    .unwrap();
    let mut events = Vec::new();
    let mut hand = HandState::default();
    let mut max_force: f64 = 0.0;
    for _ in 0..200_000 {
        if game.is_done() {
            break;
        }
        (hand.position, hand.velocity) = game.reference();
        let f = game.step(&hand, &mut events);
        max_force = max_force.max(crate::metrics::trajectory::norm(&f));
    }
    assert!(game.is_done());
    assert_eq!(game.reached(), 16);
    assert!(matches!(
        events.last().unwrap().kind,
        EventKind::Completed {
            reached: 16,
            total: 16
        }
    ));
    assert!(
        max_force < 1.0,
        "assistance while on the reference: {max_force} N"
    );
    assert!(
        events
            .iter()
            .all(|e| !matches!(e.kind, EventKind::ReachTimedOut { .. }))
    );
}

/// A hand that does not move times out on every reach and the levels raise the assistance to
/// level 1 (1000 N/m, 10 s) for every direction tried.
#[test]
fn a_still_hand_times_out_and_assistance_rises() {
    let mut game = ClockGame::new(ClockConfig {
        initial_movement_time: 1.0,
        ..ClockConfig::default()
    })
    .unwrap();
    let mut events = Vec::new();
    let hand = HandState::default();
    let mut pushed = 0.0_f64;
    let mut last_started = None;
    while !game.is_done() {
        let f = game.step(&hand, &mut events);
        pushed = pushed.max(f[1]);
        // The rhythm's "last repetition" comes though the reaches before it timed out.
        use crate::game::Game;
        let (finished, total) = game.repetition();
        if last_started.is_none() && finished + 1 >= total {
            last_started = Some(game.progress());
        }
    }
    assert_eq!(
        game.reached(),
        8,
        "only the returns (already at the centre) succeed"
    );
    assert_eq!(
        last_started,
        Some((7, 16)),
        "the last reach began after 7 reached"
    );
    assert_eq!(crate::game::Game::repetition(&game), (16, 16));
    assert!(
        pushed > 10.0,
        "the assistance pulled toward the target: {pushed} N"
    );
    assert!(
        game.assistance()
            .iter()
            .all(|a| a.stiffness == 1000.0 && a.movement_time == 10.0),
        "{:?}",
        game.assistance()
    );
}

#[test]
fn randomised_order_is_deterministic_by_seed() {
    let order = |seed| {
        let mut g = ClockGame::new(ClockConfig {
            order: TargetOrder::Randomised,
            seed,
            initial_movement_time: 1.0,
            dwell: 0.0,
            ..ClockConfig::default()
        })
        .unwrap();
        let mut events = Vec::new();
        g.step(&HandState::default(), &mut events);
        g.reaches.iter().map(|r| r.direction).collect::<Vec<_>>()
    };
    assert_eq!(order(5), order(5));
    assert_ne!(order(5), order(6));
}

#[test]
fn scene_shows_targets_path_and_hand() {
    let game = ClockGame::new(ClockConfig::default()).unwrap();
    let scene = game.scene(&HandState::default());
    assert_eq!(
        scene
            .items
            .iter()
            .filter(|i| i.name.starts_with("target_"))
            .count(),
        8
    );
    let path = scene.items.iter().find(|i| i.name == "path").unwrap();
    assert_eq!(path.colour, Colour::PATH_PENDING);
    assert!(scene.text[0].english().contains("1 of 16"));
}

#[test]
fn the_waiting_target_pulses_and_a_reached_one_bursts() {
    let mut game = ClockGame::new(ClockConfig {
        initial_movement_time: 2.0,
        adaptation: AdaptationMode::Off,
        ..ClockConfig::default()
    })
    .unwrap();
    let (mut events, mut hand) = (Vec::new(), HandState::default());
    let radius = |scene: &Scene| {
        scene
            .items
            .iter()
            .find(|i| i.colour == Colour::TARGET)
            .and_then(|i| match i.shape {
                Shape::Sphere { radius } => Some(radius),
                _ => None,
            })
            .unwrap()
    };
    let mut radii = Vec::new();
    let mut burst_seen = false;
    for _ in 0..20_000 {
        (hand.position, hand.velocity) = game.reference();
        let before = events.len();
        game.step(&hand, &mut events);
        let scene = game.scene(&hand);
        if game.reached() == 0 {
            radii.push(radius(&scene));
        }
        let sparks = scene
            .items
            .iter()
            .filter(|i| i.name.starts_with("fx_burst_"))
            .count();
        if events[before..]
            .iter()
            .any(|e| matches!(e.kind, EventKind::TargetReached { .. }))
        {
            assert_eq!(
                sparks,
                crate::effects::BURST_SPARKS,
                "a burst where it was reached"
            );
            burst_seen = true;
        }
        if game.reached() == 0 {
            assert_eq!(sparks, 0, "no burst before anything is reached");
        }
    }
    assert!(burst_seen);
    let (lo, hi) = radii
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), r| (lo.min(*r), hi.max(*r)));
    assert!(
        hi - lo > 0.25 * lo,
        "the waiting target pulses: {lo}..{hi} m"
    );
}
