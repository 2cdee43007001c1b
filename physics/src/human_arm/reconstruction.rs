//! The arm's joint angles reconstructed every tick from what an end-effector robot knows (004
//! §4.3): the hand's pose and velocity from the robot, the upper arm's radial acceleration from an
//! accelerometer strapped to it, the limb lengths and the shoulder's position. The elbow's height
//! follows from the acceleration (eq. 4.11), the elbow from its height (eq. 4.13), the swivel angle
//! from the elbow (eq. 4.7), and the joints from the augmented-Jacobian inverse kinematics of eq.
//! 4.5 in its damped least-squares form (eq. 4.6), integrated with Euler's method at the caller's
//! step.
//!
//! Choices where 004 is silent or offline (each a field of [`ReconstructionParams`]):
//! - 004 filtered the acceleration offline with a zero-lag 10th-order Butterworth; online that is
//!   impossible, so two first-order low-passes in cascade (default 40 Hz each: 8 ms of lag; 20 Hz
//!   doubled the error of a 2 s reach, 60 Hz gained nothing once the sensor's noise is in).
//! - 004 neglects eq. 4.12's dynamic term; here it is subtracted, computed from the reconstructed
//!   joint speeds (`(distance from the shoulder)·(q̇1²cos²q2 + q̇2²)`), since a reach at 0.5 rad/s
//!   puts 0.04 m/s² on a sensor mid-arm, a 1.3 mm error in the elbow's height.
//! - The damping factor k² of eq. 4.6 grows only near a singularity: `k² = k0²(1 − w/w0)²` below
//!   the manipulability `w = |det J_A|` = w0, 0 above it (Nakamura & Hanafusa's variable damping).
//! - Without an accelerometer the swivel angle is estimated by the minimum-potential-energy rule:
//!   the elbow as low as shoulder and hand allow (α = 0 with V̂ down), the posture a relaxed arm
//!   takes with its hand supported; energy criteria of this family predict human arm postures in
//!   Soechting et al. 1995 (J Neurosci 15:6271). It ignores the patient's own elbow strategy, and
//!   the console says when it is in use.

use super::{
    ARM_JOINTS, ArmJoints, ArmPose, GRAVITY, HumanArm, elbow_height_from_acceleration,
    swivel_angle, wrapped,
};
use crate::error::{ParameterError, in_range};
use nalgebra::{Rotation3, SMatrix, SVector, Vector3};

type Square7 = SMatrix<f64, ARM_JOINTS, ARM_JOINTS>;

/// Cut-off of the joint speeds eq. 4.12's dynamic term uses, Hz.
const SPEED_CUTOFF: f64 = 2.0;
/// The largest dynamic term subtracted, m/s² (an arm swung at 2.5 rad/s, sensor mid-arm).
const MAX_DYNAMIC: f64 = 1.0;

/// Elbow-circle radius below which the swivel task is weighted down, m.
const SWIVEL_RADIUS: f64 = 0.03;

/// Parameters of the reconstruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReconstructionParams {
    /// The gain K of eq. 4.5 on every task variable, 1/s (0.1–500). Default 100 (004 used 10 at a
    /// 5 ms step; a 1 ms step affords more, and the error then decays in 10 ms).
    pub gain: f64,
    /// Largest damping factor k0² of eq. 4.6 (0–1). Default 1e-3.
    pub max_damping: f64,
    /// Manipulability `|det J_A|` below which damping starts (1e-9–1). Default 1e-3.
    pub damping_threshold: f64,
    /// Cut-off of each of the accelerometer's two low-passes, Hz (1–200). Default 40.
    pub acceleration_cutoff: f64,
    /// Where the accelerometer sits: distance from the shoulder as a fraction of the upper arm
    /// (0–1). Default 0.5.
    pub accelerometer_position: f64,
    /// Subtract eq. 4.12's dynamic term. Default true.
    pub compensate_dynamics: bool,
}

impl Default for ReconstructionParams {
    fn default() -> Self {
        Self {
            gain: 100.0,
            max_damping: 1e-3,
            damping_threshold: 1e-3,
            acceleration_cutoff: 40.0,
            accelerometer_position: 0.5,
            compensate_dynamics: true,
        }
    }
}

impl ReconstructionParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ParameterError> {
        in_range("gain", self.gain, 0.1, 500.0, "1/s")?;
        in_range("max_damping", self.max_damping, 0.0, 1.0, "")?;
        in_range("damping_threshold", self.damping_threshold, 1e-9, 1.0, "")?;
        in_range(
            "acceleration_cutoff",
            self.acceleration_cutoff,
            1.0,
            200.0,
            "Hz",
        )?;
        in_range(
            "accelerometer_position",
            self.accelerometer_position,
            0.0,
            1.0,
            "",
        )?;
        Ok(())
    }
}

/// What the robot and the sensors give at one tick, in frame 0 of the (mirrored) right arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandSample {
    /// The hand's centre, m.
    pub wrist: Vector3<f64>,
    /// Its velocity, m/s.
    pub wrist_velocity: Vector3<f64>,
    /// The hand's orientation.
    pub hand: Rotation3<f64>,
    /// The upper arm's radial acceleration, m/s² (towards the shoulder; +g hanging still), when an
    /// accelerometer is fitted.
    pub radial_acceleration: Option<f64>,
}

/// The reconstruction's result at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmEstimate {
    /// The joint angles, rad.
    pub joints: ArmJoints,
    /// The joint speeds, rad/s.
    pub speeds: ArmJoints,
    /// The swivel angle the joints have, rad.
    pub swivel: f64,
    /// The elbow, m (frame 0).
    pub elbow: Vector3<f64>,
    /// The wrist the joints put the hand at, m (frame 0).
    pub wrist: Vector3<f64>,
    /// Whether the swivel came from the accelerometer (else from the estimate rule).
    pub measured_swivel: bool,
    /// The damping factor k² used this tick.
    pub damping: f64,
}

/// The reconstruction's state.
#[derive(Debug, Clone)]
pub struct ArmReconstruction {
    arm: HumanArm,
    params: ReconstructionParams,
    q: ArmJoints,
    speeds: ArmJoints,
    /// q̇1 and q̇2 through a low-pass at [`SPEED_CUTOFF`], rad/s: what eq. 4.12's dynamic term is
    /// computed from (the raw speeds contain the swivel's own rate, and the term would feed back
    /// into the swivel it corrects).
    slow_speeds: (f64, f64),
    /// The two low-passes' states, m/s².
    filtered: Option<(f64, f64)>,
    last_swivel: Option<f64>,
}

impl ArmReconstruction {
    /// A reconstruction of `arm` with `params` (checked).
    pub fn new(arm: HumanArm, params: ReconstructionParams) -> Result<Self, ParameterError> {
        params.validate()?;
        Ok(Self {
            arm,
            params,
            q: [0.0; ARM_JOINTS],
            speeds: [0.0; ARM_JOINTS],
            slow_speeds: (0.0, 0.0),
            filtered: None,
            last_swivel: None,
        })
    }

    /// The arm.
    pub fn arm(&self) -> &HumanArm {
        &self.arm
    }

    /// The joints as they are, rad.
    pub fn joints(&self) -> &ArmJoints {
        &self.q
    }

    /// Forgets the state: the next sample starts again from its closed-form posture.
    pub fn reset(&mut self) {
        self.filtered = None;
        self.last_swivel = None;
        self.speeds = [0.0; ARM_JOINTS];
        self.slow_speeds = (0.0, 0.0);
    }

    /// The acceleration through the two low-passes, m/s².
    fn filter(&mut self, a: f64, dt: f64) -> f64 {
        let tau = 1.0 / (std::f64::consts::TAU * self.params.acceleration_cutoff);
        let k = dt / (tau + dt);
        let (s1, s2) = self.filtered.unwrap_or((a, a));
        let s1 = s1 + k * (a - s1);
        let s2 = s2 + k * (s1 - s2);
        self.filtered = Some((s1, s2));
        s2
    }

    /// The swivel angle the sensors give for the hand at `wrist` (and the elbow there), rad.
    fn measured_swivel(&mut self, sample: &HandSample, dt: f64) -> (f64, bool) {
        let Some(a) = sample.radial_acceleration.filter(|a| a.is_finite()) else {
            return (0.0, false);
        };
        let mut radial = self.filter(a, dt);
        if self.params.compensate_dynamics {
            let (d1, d2) = self.slow_speeds;
            let c2 = self.q[1].cos();
            let r = self.params.accelerometer_position * self.arm.upper_arm();
            radial -= (r * (d1 * d1 * c2 * c2 + d2 * d2)).min(MAX_DYNAMIC);
        }
        let height = elbow_height_from_acceleration(radial, self.arm.upper_arm());
        (self.arm.elbow_at_height(sample.wrist, height).1, true)
    }

    /// One tick of `dt` s (> 0): the joints for `sample`.
    pub fn step(&mut self, sample: &HandSample, dt: f64) -> ArmEstimate {
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 1e-3 };
        let sample = &self.reachable(sample);
        let (alpha, measured) = self.measured_swivel(sample, dt);
        let Some(last) = self.last_swivel else {
            // The first sample: the closed-form posture (004 identifies its initial condition
            // separately; this one has no initial error to converge from).
            let elbow = self.arm.elbow_circle(sample.wrist).at(alpha);
            self.q = self
                .arm
                .posture(elbow, sample.wrist, &sample.hand, self.q[2]);
            self.last_swivel = Some(alpha);
            return self.estimate(measured, 0.0);
        };
        self.last_swivel = Some(alpha);
        let alpha_rate = wrapped(alpha - last) / dt;
        let pose = self.arm.forward(&self.q);
        let (hand_j, elbow_j) = self.arm.jacobians(&pose);
        let swivel_j = self.arm.swivel_jacobian(&pose, &hand_j, &elbow_j);
        let mut ja = Square7::zeros();
        ja.fixed_view_mut::<6, ARM_JOINTS>(0, 0).copy_from(&hand_j);
        ja.fixed_view_mut::<1, ARM_JOINTS>(6, 0)
            .copy_from(&swivel_j);
        let mut error = task_error(&pose, sample, alpha);
        let mut v = SVector::<f64, ARM_JOINTS>::zeros();
        v.fixed_view_mut::<3, 1>(0, 0)
            .copy_from(&sample.wrist_velocity);
        v[6] = alpha_rate;
        // The swivel angle is undefined with the arm straight (the elbow circle shrinks to a
        // point): its row is weighted down with the circle's radius below SWIVEL_RADIUS.
        let weight = (self.arm.elbow_circle(pose.wrist).radius / SWIVEL_RADIUS).min(1.0);
        for i in 0..ARM_JOINTS {
            ja[(6, i)] *= weight;
        }
        v[6] *= weight;
        error[6] *= weight;
        let v = v + error * self.params.gain;
        let w = ja.determinant().abs();
        let p = &self.params;
        let damping = if w < p.damping_threshold {
            p.max_damping * (1.0 - w / p.damping_threshold).powi(2)
        } else {
            0.0
        };
        let gram = ja * ja.transpose() + Square7::identity() * damping.max(1e-12);
        let qdot = match gram.cholesky() {
            Some(c) => ja.transpose() * c.solve(&v),
            None => SVector::zeros(),
        };
        for i in 0..ARM_JOINTS {
            self.speeds[i] = qdot[i];
            self.q[i] += qdot[i] * dt;
        }
        let k = dt / (1.0 / (std::f64::consts::TAU * SPEED_CUTOFF) + dt);
        let (s1, s2) = &mut self.slow_speeds;
        *s1 += k * (qdot[0] - *s1);
        *s2 += k * (qdot[1] - *s2);
        self.estimate(measured, damping)
    }

    /// The sample with its wrist moved into the arm's reach ([`HumanArm::within_reach`]: keeps
    /// the solution bounded).
    fn reachable(&self, sample: &HandSample) -> HandSample {
        HandSample {
            wrist: self.arm.within_reach(sample.wrist),
            ..*sample
        }
    }

    fn estimate(&self, measured: bool, damping: f64) -> ArmEstimate {
        let pose = self.arm.forward(&self.q);
        ArmEstimate {
            joints: self.q,
            speeds: self.speeds,
            swivel: swivel_angle(pose.elbow, pose.wrist),
            elbow: pose.elbow,
            wrist: pose.wrist,
            measured_swivel: measured,
            damping,
        }
    }
}

/// The error ē_r of eq. 4.5: position (m), orientation (the rotation vector from the pose's hand
/// frame to the wanted one, rad, frame 0) and swivel angle (rad).
fn task_error(pose: &ArmPose, sample: &HandSample, alpha: f64) -> SVector<f64, ARM_JOINTS> {
    let mut e = SVector::<f64, ARM_JOINTS>::zeros();
    e.fixed_view_mut::<3, 1>(0, 0)
        .copy_from(&(sample.wrist - pose.wrist));
    e.fixed_view_mut::<3, 1>(3, 0)
        .copy_from(&orientation_error(&sample.hand, &pose.hand));
    e[6] = wrapped(alpha - swivel_angle(pose.elbow, pose.wrist));
    e
}

/// The orientation error from `actual` to `wanted` as `sin θ·axis` (frame 0): the vector part of
/// the skew-symmetric half of `wanted·actualᵀ` (Siciliano et al., *Robotics*, §3.7.3), exact to
/// first order and, unlike an angle from `acos`, accurate for the small errors the loop sees.
pub fn orientation_error(wanted: &Rotation3<f64>, actual: &Rotation3<f64>) -> Vector3<f64> {
    let m = (wanted * actual.inverse()).into_inner();
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

/// The radial reading of an accelerometer at `distance` m from the shoulder on the upper arm
/// whose elbow is at `elbow` (frame 0), moving with acceleration `acceleration` (m/s², of the
/// sensor's point): the specific force along the arm towards the shoulder, m/s².
pub fn radial_reading(elbow: Vector3<f64>, acceleration: Vector3<f64>) -> f64 {
    let n = elbow.norm();
    if n < 1e-12 {
        return GRAVITY;
    }
    let towards_shoulder = -elbow / n;
    let gravity = Vector3::new(0.0, -GRAVITY, 0.0);
    (acceleration - gravity).dot(&towards_shoulder)
}
