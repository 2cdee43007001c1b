//! Tests of the module beside.

use super::*;

/// A hand that follows the solution path cell by cell (a perfect, kinematic patient).
#[test]
fn following_the_solution_solves_it_without_touching() {
    let mut game = MazeGame::new(MazeConfig::default()).unwrap();
    let path = game.maze().solution_path();
    let mut events = Vec::new();
    let mut hand = HandState {
        position: game.start_position(),
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    let speed: f64 = 0.05;
    let dt = 0.001;
    let mut waypoint = 1;
    for _ in 0..200_000 {
        if game.is_done() {
            break;
        }
        let Some(w) = path.get(waypoint) else { break };
        let d = [w[0] - hand.position[0], w[1] - hand.position[1]];
        let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if dist < 1e-3 {
            waypoint += 1;
            continue;
        }
        let step = (speed * dt).min(dist);
        hand.velocity = [d[0] / dist * speed, d[1] / dist * speed, 0.0];
        hand.position[0] += d[0] / dist * step;
        hand.position[1] += d[1] / dist * step;
        game.step(&hand, &mut events);
    }
    let o = game
        .outcome()
        .copied()
        .unwrap_or_else(|| panic!("not done"));
    assert!(o.solved, "{o:?}");
    assert_eq!(o.wall_contacts, 0, "{o:?}");
    assert!(o.score > 0.9, "{o:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Completed { reached: 1, .. }))
    );
}

#[test]
fn the_left_arm_plays_the_mirror_image() {
    let right = MazeGame::new(MazeConfig::default()).unwrap();
    let mut left = MazeGame::new(MazeConfig {
        side: Side::Left,
        ..MazeConfig::default()
    })
    .unwrap();
    let (rs, ls) = (right.start_position(), left.start_position());
    assert!((rs[0] + ls[0]).abs() < 1e-12 && rs[1] == ls[1]);
    // A hand pushing left-arm "east" (−x) from the start meets the mirror of the right arm's
    // wall (the start cell's west side is the boundary in both).
    let hand = HandState {
        position: [ls[0] + 0.03, ls[1], 0.0],
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    let mut events = Vec::new();
    let mut f = HapticFrame::default();
    for _ in 0..1000 {
        f = left.step(&hand, &mut events);
    }
    assert!(
        f.proxy_position[0] < hand.position[0] - 0.01,
        "held by the outer wall: {f:?}"
    );
    assert!(f.planes().iter().any(|p| p.normal[0] < -0.99), "{f:?}");
    let scene = left.scene();
    let start = scene.items.iter().find(|i| i.name == "start").unwrap();
    assert!((start.position[0] - ls[0]).abs() < 1e-12);
}

#[test]
fn a_hand_pushing_straight_at_the_goal_is_held_by_the_walls() {
    let mut game = MazeGame::new(MazeConfig::default()).unwrap();
    let goal = game.goal_position();
    let mut events = Vec::new();
    // The hand sits on the goal from the start: the proxy is pulled hard through the maze.
    let hand = HandState {
        position: goal,
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    for _ in 0..3000 {
        let f = game.step(&hand, &mut events);
        assert!(
            game.world().proxy_clearance(0.01).unwrap_or(1.0) > -5e-4,
            "{f:?}"
        );
    }
    assert!(!game.is_done(), "the proxy went through walls");
    assert!(game.wall_contacts() >= 1);
    // The wall it presses on is lit, the rest are not.
    let scene = game.scene();
    let lit: Vec<&str> = scene
        .items
        .iter()
        .filter(|i| i.name.starts_with("wall_") && i.colour != Colour::WALL)
        .map(|i| i.name.as_str())
        .collect();
    assert_eq!(lit.len(), 1, "{lit:?}");
    let touched = scene.items.iter().find(|i| i.name == lit[0]).unwrap();
    assert_eq!(touched.colour, Colour::WALL_LIT, "lit while touched");
    // The hand feels the wall: the force on it points back toward the proxy, at least K·d.
    let f = game.frame().force_on_hand(&HandleMotion {
        position: goal,
        velocity: [0.0; 3],
    });
    assert!((f[0] * f[0] + f[1] * f[1]).sqrt() > 10.0, "{f:?}");
}

#[test]
fn guidance_leads_a_still_hand_toward_the_goal() {
    let config = MazeConfig {
        guidance_stiffness: 400.0,
        guidance_delay: 0.5,
        ..MazeConfig::default()
    };
    let mut game = MazeGame::new(config).unwrap();
    let mut events = Vec::new();
    // A passive hand: it goes where the proxy pulls it (it follows the proxy with a lag).
    let mut hand = HandState {
        position: game.start_position(),
        velocity: [0.0; 3],
        force: [0.0; 3],
    };
    for _ in 0..120_000 {
        if game.is_done() {
            break;
        }
        let f = game.step(&hand, &mut events);
        let p = f.proxy_position;
        let v = [
            (p[0] - hand.position[0]) * 2.0,
            (p[1] - hand.position[1]) * 2.0,
            0.0,
        ];
        hand.position[0] += v[0] * 0.001;
        hand.position[1] += v[1] * 0.001;
        hand.velocity = v;
    }
    let o = game
        .outcome()
        .copied()
        .unwrap_or_else(|| panic!("not done"));
    assert!(o.solved && o.guided_time > 1.0, "{o:?}");
}
