//! All indicators of a 30-minute session sampled at 1 kHz: 300 reaches (6 s each incl. rest),
//! segmented, then the hand and smoothness indicators of each.
//! `cargo bench --workspace --bench session_metrics`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use rehab_games::metrics::hand::{HandOptions, hand_indicators};
use rehab_games::metrics::segmentation::{SegmentationRule, segment_recording};
use rehab_games::metrics::trajectory::Trajectory;
use rehab_physics::MinimumJerk;

/// Start and target of each reach, m.
type Reach = ([f64; 3], [f64; 3]);

fn session() -> (Trajectory, Vec<Reach>) {
    let fs = 1000.0;
    let (reach_s, cycle_s, n) = (4.0, 6.0, 300);
    let mut reaches = Vec::new();
    let mut time = Vec::with_capacity(1_800_000);
    let mut position = Vec::with_capacity(1_800_000);
    for k in 0..n {
        // Out to a clock target and back to the centre: targets change every two reaches.
        let angle = f64::from((k / 2) % 8) * std::f64::consts::FRAC_PI_4;
        let target = [0.14 * angle.cos(), 0.14 * angle.sin(), 0.0];
        let (from, to) = if k % 2 == 0 {
            ([0.0; 3], target)
        } else {
            (target, [0.0; 3])
        };
        let mj = MinimumJerk::new(from, to, reach_s).unwrap();
        reaches.push((from, to));
        for i in 0..(cycle_s * fs) as usize {
            let t = i as f64 / fs;
            time.push(f64::from(k) * cycle_s + t);
            position.push(mj.sample(t).0);
        }
    }
    (Trajectory::new(time, position, None).unwrap(), reaches)
}

fn all_indicators(c: &mut Criterion) {
    let (trajectory, reaches) = session();
    let mut group = c.benchmark_group("session_30_min_1khz");
    group.sample_size(10);
    group.bench_function("segment_and_all_indicators", |b| {
        b.iter(|| {
            let movements = segment_recording(&trajectory, SegmentationRule::default(), 0.005, 0.5);
            assert_eq!(movements.len(), reaches.len());
            let mut n = 0;
            for (m, (from, to)) in movements.iter().zip(&reaches) {
                let part = trajectory
                    .slice(m.onset.saturating_sub(200)..m.offset + 200)
                    .unwrap();
                let h = hand_indicators(&part, *from, *to, &HandOptions::default()).unwrap();
                n += h.n_speed_peaks;
            }
            n
        });
    });
    group.finish();
}

criterion_group!(benches, all_indicators);
criterion_main!(benches);
