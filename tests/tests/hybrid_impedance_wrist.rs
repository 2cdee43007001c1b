//! Hybrid impedance control on a simulated wrist-flexion joint, reproducing the wrist robot's
//! simulation results (Physiotherabot/WF, 002 §IV, Figs 7–8) with its gains M_d = 0.005,
//! B_d = 2, K_d = 10000.
//!
//! Choices where 002 is silent (GAP): the axis is the flexion angle in rad with torques in N·m (so
//! the gains read kg·m², N·m·s/rad, N·m/rad); forces in N act at a 0.1 m lever (the hand's grip);
//! the sinusoid is ±30° at 0.5 Hz (a comfortable flexion–extension exercise); the plant is 002
//! eq 4's flexion joint with a 0.4 kg hand module (see `RevoluteJointParams`); the inner loop is a
//! computed-torque PD at 20 Hz bandwidth whose model has a 10 % inertia error and no friction.

// Test and benchmark harness code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::sim::{RevoluteJointParams, RevoluteJointPlant, RevoluteJointState};
use rehab_physics::{
    AxisMode, AxisReference, Discretisation, HybridImpedanceAxis, HybridImpedanceParams,
    HybridImpedanceState,
};
use std::f64::consts::PI;

const DT: f64 = 0.001;
const LEVER: f64 = 0.1;

/// The wrist robot's published gains (M_d = 0.005, B_d = 2, K_d = 10000), discretised.
fn wrist_law(discretisation: Discretisation, dt: f64) -> HybridImpedanceAxis {
    HybridImpedanceAxis::new(
        HybridImpedanceParams {
            discretisation,
            ..HybridImpedanceParams::default()
        },
        dt,
    )
    .unwrap()
}

struct WristRig {
    plant: RevoluteJointPlant,
    hic: HybridImpedanceAxis,
    hic_state: HybridImpedanceState,
    joint: RevoluteJointState,
    model_inertia: f64,
}

impl WristRig {
    fn new(discretisation: Discretisation, dt: f64) -> Self {
        let plant = RevoluteJointPlant::new(RevoluteJointParams::default(), dt).unwrap();
        let hic = wrist_law(discretisation, dt);
        let model_inertia = 1.1 * plant.dynamics().inertia;
        Self {
            plant,
            hic,
            hic_state: HybridImpedanceState::at_rest(0.0),
            joint: RevoluteJointState::default(),
            model_inertia,
        }
    }

    /// One tick: the limb's torque on the robot is measured, the law steps, the inner loop tracks.
    fn tick(
        &mut self,
        mode: AxisMode,
        reference: &AxisReference,
        limb_torque: f64,
        desired_torque: f64,
    ) -> f64 {
        let sp = self.hic.step(
            &mut self.hic_state,
            mode,
            reference,
            limb_torque,
            desired_torque,
        );
        let wc = 2.0 * PI * 20.0;
        let (kp, kv) = (wc * wc, 2.0 * wc);
        let p = self.plant.dynamics();
        let accel = sp.acceleration
            + kp * (sp.position - self.joint.angle)
            + kv * (sp.velocity - self.joint.velocity);
        let torque = self.model_inertia * accel + p.gravity_torque(self.joint.angle) - limb_torque;
        self.plant.step(&mut self.joint, torque, limb_torque);
        self.joint.angle
    }
}

/// 002 Fig 7: position mode follows a sinusoid with error < 0.5°.
#[test]
fn position_mode_tracks_sinusoid_within_half_a_degree() {
    let mut rig = WristRig::new(Discretisation::ExactZeroOrderHold, DT);
    let (amplitude, w) = (30.0_f64.to_radians(), 2.0 * PI * 0.5);
    let mut worst = 0.0_f64;
    for n in 1..=10_000 {
        let t = f64::from(n) * DT;
        let r = AxisReference {
            position: amplitude * (w * t).sin(),
            velocity: amplitude * w * (w * t).cos(),
            acceleration: -amplitude * w * w * (w * t).sin(),
        };
        // A passive limb resists: 0.5 N·m/rad of stiffness and 0.05 N·m·s/rad of damping.
        let limb = -0.5 * rig.joint.angle - 0.05 * rig.joint.velocity;
        let angle = rig.tick(AxisMode::Position, &r, limb, 0.0);
        worst = worst.max((angle - r.position).abs());
    }
    assert!(
        worst.to_degrees() < 0.5,
        "worst tracking error {}°",
        worst.to_degrees()
    );
}

/// 002 Fig 8: force mode with F_d = 5 N against a limb force that is smaller (3 N), equal (5 N)
/// and larger (7 N), in the paper's windows: equal between 3.5–8 s and 13.9–15 s.
#[test]
fn force_mode_moves_toward_the_larger_force_and_holds_when_equal() {
    let mut rig = WristRig::new(Discretisation::ExactZeroOrderHold, DT);
    // The robot pushes toward extension (+) with F_d; the limb pushes toward flexion (−).
    let desired = 5.0 * LEVER;
    let limb_force = |t: f64| match t {
        t if t < 3.5 => 3.0,
        t if t < 8.0 => 5.0,
        t if t < 13.9 => 7.0,
        _ => 5.0,
    };
    let mut angle_at = Vec::new();
    for n in 0..15_000 {
        let t = f64::from(n) * DT;
        let limb = -limb_force(t) * LEVER;
        angle_at.push(rig.tick(AxisMode::Force, &AxisReference::default(), limb, desired));
    }
    let at = |t: f64| angle_at[(t / DT) as usize];
    // Smaller limb force: moves toward the reference (extension, +).
    assert!(at(3.4) - at(0.1) > 0.2, "moved {} rad", at(3.4) - at(0.1));
    // Equal: does not move (after the 2.5 ms time constant and the inner loop settle).
    assert!(
        (at(7.9) - at(3.7)).abs() < 1e-4,
        "drift {} rad",
        at(7.9) - at(3.7)
    );
    assert!(
        (at(14.9) - at(14.1)).abs() < 1e-4,
        "drift {} rad",
        at(14.9) - at(14.1)
    );
    // Larger limb force: moves toward flexion (−).
    assert!(
        at(13.8) - at(8.1) < -0.3,
        "moved {} rad",
        at(13.8) - at(8.1)
    );
}

/// With these gains a semi-implicit Euler step of 1.3 ms diverges (its bound is 1.228 ms); the exact
/// discretisation at 1 ms (and at 1.3 ms) does not.
#[test]
fn semi_implicit_euler_at_1_3_ms_diverges_exact_at_1_ms_does_not() {
    let run = |discretisation, dt: f64| {
        let hic = wrist_law(discretisation, dt);
        let mut s = HybridImpedanceState::at_rest(0.0);
        let mut worst = 0.0_f64;
        let steps = (2.0 / dt) as usize;
        for n in 0..steps {
            // A 1 N·m limb push for 10 ms, then nothing: the law must settle back.
            let f = if n < 10 { 1.0 } else { 0.0 };
            let sp = hic.step(
                &mut s,
                AxisMode::Position,
                &AxisReference::default(),
                f,
                0.0,
            );
            worst = worst.max(sp.position.abs());
        }
        (worst, s.position.abs())
    };
    let (naive_worst, _) = run(Discretisation::SemiImplicitEuler, 0.0013);
    assert!(
        naive_worst > 1.0e3,
        "semi-implicit Euler at 1.3 ms stayed at {naive_worst} rad"
    );
    for dt in [0.001, 0.0013] {
        let (worst, end) = run(Discretisation::ExactZeroOrderHold, dt);
        assert!(
            worst < 2.0e-4,
            "exact at {dt} s: peak {worst} rad (F/K_d = 1e-4)"
        );
        assert!(end < 1e-9, "exact at {dt} s: did not settle ({end} rad)");
    }
    // And the closed loop on the plant runs at 1 ms with the exact law.
    let mut rig = WristRig::new(Discretisation::ExactZeroOrderHold, DT);
    for _ in 0..2000 {
        rig.tick(AxisMode::Position, &AxisReference::default(), 0.3, 0.0);
    }
    assert!(rig.joint.angle.abs() < 1e-3 && rig.joint.angle.is_finite());
}
