#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::reconstruction::{ArmReconstruction, HandSample, ReconstructionParams, radial_reading};
use super::*;

fn arm() -> HumanArm {
    HumanArm::new(0.30, 0.33).unwrap()
}

/// Postures a seated patient's arm takes reaching over a table.
const POSTURES: [ArmJoints; 4] = [
    [0.3, 0.9, -0.4, 1.2, 0.2, -0.1, 0.15],
    [0.1, 0.5, 0.3, 1.8, -0.4, 0.2, -0.3],
    [0.6, 1.1, -0.9, 0.7, 0.5, 0.05, 0.1],
    [-0.2, 0.7, 0.1, 1.4, 0.0, -0.25, 0.35],
];

#[test]
fn the_elbow_is_where_eq_4_10_puts_it() {
    let a = arm();
    for q in POSTURES {
        let e = a.forward(&q).elbow;
        let lu = 0.30;
        let want = Vector3::new(
            lu * q[0].sin() * q[1].cos(),
            -lu * q[0].cos() * q[1].cos(),
            -lu * q[1].sin(),
        );
        assert!((e - want).norm() < 1e-12, "{e} vs {want}");
    }
    // All joints at zero: the arm hangs straight down.
    let rest = a.forward(&[0.0; 7]);
    assert!((rest.wrist - Vector3::new(0.0, -0.63, 0.0)).norm() < 1e-12);
}

#[test]
fn the_closed_form_posture_inverts_the_forward_kinematics() {
    let a = arm();
    for q in POSTURES {
        let p = a.forward(&q);
        let back = a.posture(p.elbow, p.wrist, &p.hand, 0.0);
        for i in 0..7 {
            assert!(
                (back[i] - q[i]).abs() < 1e-9,
                "joint {i}: {back:?} vs {q:?}"
            );
        }
    }
}

#[test]
fn the_jacobians_give_the_velocities_of_the_wrist_the_hand_and_the_swivel() {
    let a = arm();
    let qdot = [0.3, -0.2, 0.5, 0.4, -0.6, 0.2, 0.1];
    let h = 1e-7;
    for q in POSTURES {
        let p = a.forward(&q);
        let (j, e) = a.jacobians(&p);
        let ja = a.swivel_jacobian(&p, &j, &e);
        let mut q2 = q;
        for i in 0..7 {
            q2[i] += qdot[i] * h;
        }
        let p2 = a.forward(&q2);
        let qd = SVector::<f64, 7>::from_column_slice(&qdot);
        let v = j * qd;
        let wrist_rate = (p2.wrist - p.wrist) / h;
        let omega = reconstruction::orientation_error(&p2.hand, &p.hand) / h;
        let elbow_rate = (p2.elbow - p.elbow) / h;
        assert!((v.fixed_rows::<3>(0) - wrist_rate).norm() < 1e-5);
        assert!((v.fixed_rows::<3>(3) - omega).norm() < 1e-5);
        assert!((e * qd - elbow_rate).norm() < 1e-5);
        let swivel_rate =
            wrapped(swivel_angle(p2.elbow, p2.wrist) - swivel_angle(p.elbow, p.wrist)) / h;
        assert!(
            ((ja * qd)[0] - swivel_rate).abs() < 1e-4,
            "{} vs {swivel_rate}",
            (ja * qd)[0]
        );
    }
}

use nalgebra::SVector;
use rand::{RngExt, SeedableRng};

/// A standard normal number (Box–Muller).
fn gaussian(rng: &mut impl RngExt) -> f64 {
    let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[test]
fn the_elbow_circle_holds_the_swivel_angle_and_the_height_finds_the_lateral_elbow() {
    let a = arm();
    let wrist = Vector3::new(-0.1, -0.15, -0.4);
    let c = a.elbow_circle(wrist);
    for alpha in [-2.5, -1.0, -0.3, 0.0, 0.4, 1.7] {
        let e = c.at(alpha);
        assert!((e.norm() - 0.30).abs() < 1e-9, "upper arm {}", e.norm());
        assert!(((wrist - e).norm() - 0.33).abs() < 1e-9);
        assert!((wrapped(swivel_angle(e, wrist) - alpha)).abs() < 1e-9);
    }
    // Swivel 0 is the lowest elbow.
    let lowest = (0..360)
        .map(|i| c.at(f64::from(i).to_radians()))
        .fold(f64::INFINITY, |m, e| m.min(e.y));
    assert!((c.at(0.0).y - lowest).abs() < 1e-4);
    // The lateral of the two elbows at a height.
    for alpha in [-1.0, -0.5, 0.6, 1.2] {
        let e = c.at(alpha);
        let (found, at) = a.elbow_at_height(wrist, e.y);
        let other = c.at(-alpha);
        let lateral = if e.x >= other.x { e } else { other };
        assert!((found - lateral).norm() < 1e-9, "{found} vs {lateral}");
        assert!((c.at(at) - found).norm() < 1e-9);
    }
}

#[test]
fn a_still_hanging_arm_reads_one_g_and_its_elbow_height_is_the_upper_arm() {
    let e = arm().forward(&[0.0; 7]).elbow;
    let r = radial_reading(e, Vector3::zeros());
    assert!((r - GRAVITY).abs() < 1e-12);
    assert!((elbow_height_from_acceleration(r, 0.30) + 0.30).abs() < 1e-12);
    // Flexed forward by 60°: cos 60° of g (eq. 4.11).
    let q = [0.0, 60f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0];
    let r = radial_reading(arm().forward(&q).elbow, Vector3::zeros());
    assert!((r - 0.5 * GRAVITY).abs() < 1e-9);
}

/// A true arm reaching forward and back over 4 s with its hand on a handle held in a neutral grip
/// and its elbow out to the side by 0.3–0.6 rad (as a seated patient's is): its joints, the
/// wrist's velocity and the sensor's acceleration come from the same posture sequence.
fn true_arm(a: &HumanArm, t: f64) -> (ArmJoints, ArmPose) {
    let s = if t < 2.0 { t / 2.0 } else { (4.0 - t) / 2.0 }.clamp(0.0, 1.0);
    let m = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let wrist = Vector3::new(0.05 - 0.15 * m, -0.2 + 0.05 * m, -0.25 - 0.2 * m);
    let grip = neutral_grip(a, Vector3::new(-0.02, -0.18, -0.35), 0.45);
    let c = a.elbow_circle(wrist);
    let out = 0.3 + 0.3 * m;
    let (e1, e2) = (c.at(out), c.at(-out));
    let elbow = if e1.x >= e2.x { e1 } else { e2 };
    let q = a.posture(elbow, wrist, &grip, 0.0);
    (q, a.forward(&q))
}

#[test]
fn the_reconstruction_follows_an_arm_it_can_only_see_through_the_hand_and_an_accelerometer() {
    let a = arm();
    let dt = 1e-3;
    let sensor = 0.5;
    // White noise of a MEMS accelerometer at 1 kHz, m/s².
    let noise = 0.02;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut r = ArmReconstruction::new(a, ReconstructionParams::default()).unwrap();
    let (mut sum_sq, mut n) = ([0.0; 7], 0.0);
    let (mut prev, mut prev2) = (None, None);
    for k in 0..4000 {
        let t = f64::from(k) * dt;
        let (q, p) = true_arm(&a, t);
        let next = true_arm(&a, t + dt).1;
        let velocity = (next.wrist - p.wrist) / dt;
        // The sensor's acceleration by second differences of its true path (centred).
        let point = |pose: &ArmPose| pose.elbow * sensor;
        let acc = match (prev, prev2) {
            (Some(_), Some(_)) => {
                (point(&next) - point(&p) * 2.0 + prev.map_or(point(&p), |x| x)) / (dt * dt)
            }
            _ => Vector3::zeros(),
        };
        prev2 = prev;
        prev = Some(point(&p));
        let sample = HandSample {
            wrist: p.wrist,
            wrist_velocity: velocity,
            hand: p.hand,
            radial_acceleration: Some(radial_reading(p.elbow, acc) + noise * gaussian(&mut rng)),
        };
        let est = r.step(&sample, dt);
        assert!(est.measured_swivel);
        if t > 0.1 {
            for i in 0..7 {
                sum_sq[i] += (wrapped(est.joints[i] - q[i])).powi(2);
            }
            n += 1.0;
        }
    }
    for (i, s) in sum_sq.iter().enumerate() {
        let rmse = (s / n).sqrt();
        // 004's result against an optoelectronic system: 8.3e-3 rad (its RMSE over all joints).
        assert!(rmse < 8.3e-3, "{}: RMSE {rmse} rad", JOINT_NAMES[i]);
    }
}

#[test]
fn a_straight_arm_near_its_singularity_stays_finite() {
    let a = arm();
    let mut r = ArmReconstruction::new(a, ReconstructionParams::default()).unwrap();
    let hand = Rotation3::identity();
    for k in 0..2000 {
        // The hand pulled out to (and past) full reach in front of the shoulder.
        let d = 0.55 + 0.1 * f64::from(k) / 2000.0;
        let sample = HandSample {
            wrist: Vector3::new(0.0, -0.1, -d),
            wrist_velocity: Vector3::new(0.0, 0.0, -0.05),
            hand,
            radial_acceleration: Some(GRAVITY * 0.2),
        };
        let est = r.step(&sample, 1e-3);
        assert!(est.joints.iter().all(|q| q.is_finite()), "{est:?}");
    }
    let est = r.step(
        &HandSample {
            wrist: Vector3::new(0.0, -0.1, -0.7),
            wrist_velocity: Vector3::zeros(),
            hand,
            radial_acceleration: None,
        },
        1e-3,
    );
    assert!(est.damping > 0.0, "damped at the singularity: {est:?}");
    assert!(!est.measured_swivel);
}

#[test]
fn placement_maps_device_axes_to_the_shoulder_frame_and_back() {
    let right = ArmPlacement {
        shoulder: [0.16, -0.33, 0.05],
        mirror: 1.0,
    };
    // A hand in front of and below the shoulder: forward is −z, down is −y.
    let p = right.to_arm([0.16, 0.0, -0.05]);
    assert!((p - Vector3::new(0.0, -0.10, -0.33)).norm() < 1e-12);
    let back = right.to_device(p);
    assert!((back[1] - 0.0).abs() < 1e-12 && (back[2] + 0.05).abs() < 1e-12);
    let left = ArmPlacement {
        shoulder: [-0.16, -0.33, 0.05],
        mirror: -1.0,
    };
    // Lateral for the left arm is −x in the device: +x in the mirrored frame.
    assert!(left.to_arm([-0.3, 0.0, 0.0]).x > 0.0);
    assert!(HumanArm::new(0.05, 0.3).is_err());
}
