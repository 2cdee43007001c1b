//! The virtual patient's arm: a 7-DoF arm of 004's kinematics (`rehab_physics::human_arm`) whose
//! hand is on the simulated handle, so a simulated session has the true joint angles to measure a
//! reconstruction against, and an accelerometer strapped to its upper arm that reads what a real
//! one would (gravity and the arm's own acceleration along the segment, with noise).
//!
//! The hand follows the handle (the robot's position); the rest of the arm is the patient's own
//! choice, which no robot sees: the elbow out to the side by a swivel that grows when the hand
//! reaches across the body and sways slowly, and the wrist holding the handle in a neutral grip.
//! Chosen (the sources describe no patient's elbow strategy; every number is a field of
//! [`PatientArmParams`]): 0.45 rad out from the elbow's lowest point at the workspace's centre,
//! 0.5 rad more per reach length across the body, a 0.03 rad sway at 0.2 Hz; an accelerometer
//! mid-arm with 0.02 m/s² of white noise per sample (a MEMS part such as the ADXL335 at a 1 kHz
//! read-out).

use crate::driver::ArmTruth;
use nalgebra::{Rotation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rehab_physics::ParameterError;
use rehab_physics::human_arm::reconstruction::radial_reading;
use rehab_physics::human_arm::{
    ArmPlacement, HumanArm, NEUTRAL_GRIP_SWIVEL, neutral_grip, swivel_angle,
};

/// The arm's and its sensor's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatientArmParams {
    /// Shoulder to elbow, m. Default 0.30 (the games' default arm).
    pub upper_arm: f64,
    /// Elbow to the hand's centre, m. Default 0.33.
    pub forearm: f64,
    /// The shoulder in device coordinates for a right arm, m. Default (0.16, −0.33, 0.05), as the
    /// games' default arm.
    pub shoulder: [f64; 3],
    /// −1 for a left arm (x mirrored), +1 for a right one. Default +1.
    pub mirror: f64,
    /// The elbow out from its lowest point with the hand at the device's origin, rad.
    pub elbow_out: f64,
    /// More out per reach length the hand is across the body (medial of the shoulder), rad.
    pub elbow_out_across: f64,
    /// The elbow's slow sway, rad, and its frequency, Hz.
    pub sway: (f64, f64),
    /// The accelerometer's distance from the shoulder as a fraction of the upper arm (0–1).
    pub sensor_position: f64,
    /// Its white noise per sample, m/s² (0 = none).
    pub sensor_noise: f64,
}

impl Default for PatientArmParams {
    fn default() -> Self {
        Self {
            upper_arm: 0.30,
            forearm: 0.33,
            shoulder: [0.16, -0.33, 0.05],
            mirror: 1.0,
            elbow_out: 0.45,
            elbow_out_across: 0.5,
            sway: (0.03, 0.2),
            sensor_position: 0.5,
            sensor_noise: 0.02,
        }
    }
}

/// The virtual patient's arm and its accelerometer.
#[derive(Debug, Clone)]
pub struct PatientArm {
    arm: HumanArm,
    params: PatientArmParams,
    placement: ArmPlacement,
    grip: Rotation3<f64>,
    /// The sensor's two previous positions, m (frame 0), for its acceleration.
    history: [Option<Vector3<f64>>; 2],
    truth: ArmTruth,
    rng: ChaCha8Rng,
}

impl PatientArm {
    /// The arm with `params`, its sensor's noise seeded by `seed`.
    pub fn new(params: PatientArmParams, seed: u64) -> Result<Self, ParameterError> {
        let arm = HumanArm::new(params.upper_arm, params.forearm)?;
        ParameterError::check_range("sensor_position", params.sensor_position, 0.0, 1.0, "")?;
        ParameterError::check_non_negative("sensor_noise", params.sensor_noise, "m/s²")?;
        let placement = ArmPlacement {
            shoulder: [
                params.mirror * params.shoulder[0],
                params.shoulder[1],
                params.shoulder[2],
            ],
            mirror: params.mirror,
        };
        let grip = neutral_grip(&arm, placement.to_arm([0.0; 3]), NEUTRAL_GRIP_SWIVEL);
        Ok(Self {
            arm,
            params,
            placement,
            grip,
            history: [None; 2],
            truth: ArmTruth::default(),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x41524d),
        })
    }

    /// The truth of the last step.
    pub fn truth(&self) -> ArmTruth {
        self.truth
    }

    /// Moves the arm with its hand at `hand` (device coordinates, m) at time `time` (s), a step
    /// `dt` (s) after the last; returns the accelerometer's radial reading, m/s².
    pub fn step(&mut self, hand: [f64; 3], time: f64, dt: f64) -> f64 {
        let wrist = self.placement.to_arm(hand);
        let p = &self.params;
        // How far the hand is across the body (medial of the shoulder), in reach lengths.
        let across = -wrist.x / (p.upper_arm + p.forearm);
        let out = p.elbow_out
            + p.elbow_out_across * across
            + p.sway.0 * (std::f64::consts::TAU * p.sway.1 * time).sin();
        let circle = self.arm.elbow_circle(wrist);
        let (a, b) = (circle.at(out), circle.at(-out));
        let elbow = if a.x >= b.x { a } else { b };
        let joints = self.arm.posture(
            elbow,
            self.arm.within_reach(wrist),
            &self.grip,
            self.truth.joints[2],
        );
        let pose = self.arm.forward(&joints);
        self.truth = ArmTruth {
            joints,
            swivel: swivel_angle(pose.elbow, pose.wrist),
        };
        let sensor = pose.elbow * p.sensor_position;
        let acceleration = match self.history {
            [Some(last), Some(before)] if dt > 0.0 => (sensor - last * 2.0 + before) / (dt * dt),
            _ => Vector3::zeros(),
        };
        self.history = [Some(sensor), self.history[0]];
        radial_reading(pose.elbow, acceleration) + p.sensor_noise * self.gaussian()
    }

    fn gaussian(&mut self) -> f64 {
        use rand::RngExt;
        let u1: f64 = 1.0 - self.rng.random::<f64>();
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_arm_holds_the_handle_and_its_sensor_reads_gravity_along_the_upper_arm() {
        let mut arm = PatientArm::new(
            PatientArmParams {
                sensor_noise: 0.0,
                sway: (0.0, 0.2),
                ..PatientArmParams::default()
            },
            1,
        )
        .unwrap();
        let mut reading = 0.0;
        for k in 0..10 {
            reading = arm.step([0.05, 0.02, 0.0], f64::from(k) * 1e-3, 1e-3);
        }
        let t = arm.truth();
        let pose = arm.arm.forward(&t.joints);
        let hand = arm.placement.to_device(pose.wrist);
        assert!(
            (hand[0] - 0.05).abs() < 1e-9 && (hand[1] - 0.02).abs() < 1e-9,
            "{hand:?}"
        );
        // Still: the reading is g·cos q1·cos q2 (eq. 4.12 without its dynamic term).
        let want = rehab_physics::human_arm::GRAVITY * t.joints[0].cos() * t.joints[1].cos();
        assert!((reading - want).abs() < 1e-6, "{reading} vs {want}");
        // The elbow is out to the side (lateral: +x of the shoulder frame for a right arm).
        assert!(pose.elbow.x > 0.0 && t.swivel.abs() > 0.3, "{t:?}");
    }
}
