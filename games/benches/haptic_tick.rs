//! One haptic tick (the game's rules and its rapier world, one 1 ms step) for the largest shipped
//! maze (`assets/exercises/maze_large.toml`, 10 × 10 cells, 221 wall boxes) and for the drinking
//! scene (table, glass held and carried), against the same step of an empty world in the same run.
//! Also the largest maze the configuration accepts (40 × 40). The hand moves on a circle through the maze (so it slides along and hits walls) and carries the
//! glass up and down. Target: ≤ 50 µs median (≤ 5 % of a 1 kHz period).
//! `cargo bench -p rehab-games --bench haptic_tick`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use rehab_games::activity::Activity;
use rehab_games::clock::HandState;
use rehab_games::drinking::{DrinkingConfig, DrinkingTask};
use rehab_games::exercise::Exercise;
use rehab_games::maze::MazeGame;
use rehab_physics::haptic_world::{HandleMotion, HapticWorld, HapticWorldConfig};
use std::hint::black_box;
use std::path::Path;

fn circle(t: f64, centre: [f64; 3], radius: f64) -> HandState {
    let w = 1.0;
    HandState {
        position: [
            centre[0] + radius * (w * t).cos(),
            centre[1] + radius * (w * t).sin(),
            centre[2],
        ],
        velocity: [-radius * w * (w * t).sin(), radius * w * (w * t).cos(), 0.0],
        force: [0.0; 3],
    }
}

fn benches(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises/maze_large.toml");
    let Exercise::Activity(Activity::Maze(config)) = Exercise::from_file(&path).unwrap() else {
        panic!("maze_large.toml is not a maze");
    };
    let mut group = c.benchmark_group("haptic_tick");

    let mut empty = HapticWorld::new(HapticWorldConfig::default()).unwrap();
    let mut t = 0.0;
    group.bench_function("empty_world", |b| {
        b.iter(|| {
            t += 0.001;
            let h = circle(t, [0.0; 3], 0.05);
            black_box(empty.step(&HandleMotion {
                position: h.position,
                velocity: h.velocity,
            }))
        })
    });

    let mut maze = MazeGame::new(config).unwrap();
    let mut events = Vec::new();
    let mut t = 0.0;
    group.bench_function("maze_10x10", |b| {
        b.iter(|| {
            t += 0.001;
            events.clear();
            black_box(maze.step(&circle(t, [0.0; 3], 0.1), &mut events))
        })
    });

    // The largest maze the configuration accepts (40 × 40; bigger than any workspace we ship).
    let mut huge = MazeGame::new(rehab_games::maze::MazeConfig {
        columns: 40,
        rows: 40,
        corridor_width: 0.016,
        origin: [-0.4, -0.4],
        ..rehab_games::maze::MazeConfig::default()
    })
    .unwrap();
    let mut t = 0.0;
    group.bench_function("maze_40x40", |b| {
        b.iter(|| {
            t += 0.001;
            events.clear();
            black_box(huge.step(&circle(t, [0.0; 3], 0.1), &mut events))
        })
    });

    let mut drinking = DrinkingTask::new(DrinkingConfig::default()).unwrap();
    // Grasp the glass first (dwell at its side), then carry it on a vertical circle.
    let grasp = drinking.config().grasp_point();
    let mut events = Vec::new();
    for _ in 0..3000 {
        drinking.step(
            &HandState {
                position: grasp,
                velocity: [0.0; 3],
                force: [0.0; 3],
            },
            &mut events,
        );
    }
    assert!(
        drinking.world().held().is_some(),
        "the glass was not grasped"
    );
    let mut t: f64 = 0.0;
    group.bench_function("drinking_glass_held", |b| {
        b.iter(|| {
            t += 0.001;
            events.clear();
            let s = 0.5 * (1.0 - (t * 0.5).cos());
            let hand = HandState {
                position: [grasp[0], grasp[1] - 0.1 * s, grasp[2] + 0.1 * s],
                velocity: [0.0, -0.025 * (t * 0.5).sin(), 0.025 * (t * 0.5).sin()],
                force: [0.0; 3],
            };
            black_box(drinking.step(&hand, &mut events))
        })
    });
    group.finish();
}

criterion_group!(haptic, benches);
criterion_main!(haptic);
