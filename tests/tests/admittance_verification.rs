//! The bedside robot's admittance verification (003 §4.2.1): the simulated device under
//! admittance + outer PD tracks the desired mass-spring-damper, (1) released from a 0.2 m offset
//! of the spring's reference with no force, and (2) with an applied force history, compared with
//! an independent simulation of the model (the thesis used Simulink; here RK4 at 10 µs).
//!
//! Tolerance (the thesis states none): the device stays within 0.5 % of the 0.2 m offset (1 mm) of
//! the analytic response at every 1 kHz sample, and within 0.2 mm RMS. The model itself (exact
//! discretisation) matches the closed form to 1e-9 m.

// Test and benchmark harness code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_app::cli::check::mass_spring_damper_release;
use rehab_device::sim::{AdmittanceRig, LinearAxisParams};
use rehab_physics::{AdmittanceConfig, AdmittanceParams, DeviceLimits, PositionPd};

const RATE: f64 = 1000.0;

fn params() -> AdmittanceParams {
    // M = 5 kg, B = 50 N·s/m, K = 200 N/m: inside the thesis's bound K ≤ 556 − 5B = 306 N/m.
    AdmittanceParams::default()
}

fn rig() -> AdmittanceRig {
    let p = params();
    DeviceLimits::default()
        .check(&AdmittanceConfig {
            mass: p.mass,
            damping: p.damping,
            stiffness: p.stiffness,
            max_velocity: 2.0,
            max_force: 222.4,
        })
        .expect("the test's admittance lies inside the published bounds");
    AdmittanceRig::new(
        p,
        PositionPd::default(),
        LinearAxisParams::default(),
        1.0 / RATE,
    )
    .unwrap()
}

#[test]
fn release_from_0_2_m_offset_tracks_analytic_response() {
    let p = params();
    let mut rig = rig();
    let (mut worst, mut sum_sq, mut worst_model) = (0.0_f64, 0.0, 0.0_f64);
    let ticks = 5000;
    for tick in 0..ticks {
        let t = f64::from(tick) / RATE;
        let s = rig.tick(0.0, 0.2);
        let analytic = mass_spring_damper_release(p.mass, p.damping, p.stiffness, 0.2, t);
        let err = s.device_position - analytic;
        worst = worst.max(err.abs());
        sum_sq += err * err;
        worst_model = worst_model.max((s.model.position - analytic).abs());
    }
    let rms = (sum_sq / f64::from(ticks)).sqrt();
    assert!(worst_model < 1e-9, "model vs closed form: {worst_model} m");
    assert!(worst < 0.001, "device vs analytic: worst {worst} m");
    assert!(rms < 0.0002, "device vs analytic: rms {rms} m");
    // It did move: settled at the reference.
    assert!((rig.device_state.position - 0.2).abs() < 1e-3);
}

/// The person's force on the handle, N: pushes, a pull and a 0.5 Hz oscillation, smooth enough
/// that a 1 kHz zero-order hold of it is a fair input.
fn person_force(t: f64) -> f64 {
    let bump = |t0: f64, width: f64, amplitude: f64| {
        let x = (t - t0) / width;
        amplitude * (-x * x).exp()
    };
    bump(0.8, 0.25, 30.0)
        + bump(2.0, 0.3, -20.0)
        + 10.0 * (std::f64::consts::PI * t).sin() * (t > 3.0) as u8 as f64
}

/// Reference: RK4 at 10 µs of m·ẍ + b·ẋ + k(x − x_ref) = F(t), with F continuous.
fn reference_trajectory(p: &AdmittanceParams, x_ref: f64, duration: f64) -> Vec<f64> {
    let h = 1e-5;
    let per_tick = 100;
    let accel = |t: f64, x: f64, v: f64| {
        (person_force(t) - p.stiffness * (x - x_ref) - p.damping * v) / p.mass
    };
    let (mut x, mut v, mut t) = (0.0, 0.0, 0.0);
    let mut out = vec![0.0];
    let ticks = (duration * RATE) as usize;
    for _ in 0..ticks {
        for _ in 0..per_tick {
            let (k1x, k1v) = (v, accel(t, x, v));
            let (k2x, k2v) = (
                v + 0.5 * h * k1v,
                accel(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v),
            );
            let (k3x, k3v) = (
                v + 0.5 * h * k2v,
                accel(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v),
            );
            let (k4x, k4v) = (v + h * k3v, accel(t + h, x + h * k3x, v + h * k3v));
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += h;
        }
        out.push(x);
    }
    out
}

#[test]
fn applied_force_history_tracks_the_desired_admittance() {
    let p = params();
    let mut rig = rig();
    let duration = 6.0;
    let reference = reference_trajectory(&p, 0.0, duration);
    let (mut worst, mut sum_sq, mut travel) = (0.0_f64, 0.0, 0.0_f64);
    for (tick, expected) in reference.iter().enumerate() {
        let t = tick as f64 / RATE;
        let s = rig.tick(person_force(t), 0.0);
        let err = s.device_position - expected;
        worst = worst.max(err.abs());
        sum_sq += err * err;
        travel = travel.max(expected.abs());
    }
    let rms = (sum_sq / reference.len() as f64).sqrt();
    assert!(
        travel > 0.05,
        "the force history must move the robot ({travel} m)"
    );
    assert!(
        worst < 0.002,
        "device vs desired admittance: worst {worst} m"
    );
    assert!(rms < 0.0002, "device vs desired admittance: rms {rms} m");
}
