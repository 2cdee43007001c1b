//! One tick of the arm's reconstruction (004 eq. 4.5/4.6: forward kinematics, the hand's and the
//! elbow's Jacobians, the swivel angle's Jacobian, the 7×7 damped least-squares solve), the work
//! the app's haptic thread adds per device state on an end-effector robot; against it in the same
//! run, the closed-form posture alone. `cargo bench -p rehab-physics --bench arm_reconstruction`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rehab_physics::human_arm::reconstruction::{
    ArmReconstruction, HandSample, ReconstructionParams,
};
use rehab_physics::human_arm::{HumanArm, NEUTRAL_GRIP_SWIVEL, neutral_grip};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let arm = HumanArm::new(0.30, 0.33).unwrap();
    let grip = neutral_grip(&arm, Vector3::new(-0.16, -0.05, -0.33), NEUTRAL_GRIP_SWIVEL);
    let mut r = ArmReconstruction::new(arm, ReconstructionParams::default()).unwrap();
    let mut k = 0_u64;
    let sample = |k: u64| {
        let t = k as f64 * 1e-3;
        HandSample {
            wrist: Vector3::new(
                -0.16 + 0.1 * (t * 0.7).sin(),
                -0.05,
                -0.33 + 0.1 * (t * 0.7).cos(),
            ),
            wrist_velocity: Vector3::new(0.07 * (t * 0.7).cos(), 0.0, -0.07 * (t * 0.7).sin()),
            hand: grip,
            radial_acceleration: Some(8.5 + 0.1 * (t * 0.7).sin()),
        }
    };
    c.bench_function("arm_reconstruction_tick", |b| {
        b.iter(|| {
            k += 1;
            black_box(r.step(black_box(&sample(k)), 1e-3))
        })
    });
    let elbow = arm
        .elbow_circle(Vector3::new(-0.16, -0.05, -0.33))
        .at(-0.45);
    c.bench_function("arm_closed_form_posture", |b| {
        b.iter(|| {
            black_box(arm.posture(
                black_box(elbow),
                black_box(Vector3::new(-0.16, -0.05, -0.33)),
                &grip,
                0.0,
            ))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
