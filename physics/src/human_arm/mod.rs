//! The human arm as a redundant 7-DoF chain (004 ch. 4, §4.2.1): the forward kinematics, the
//! Jacobians of the wrist and the elbow, the swivel angle (eq. 4.7) and its Jacobian, the elbow
//! from the upper arm's radial acceleration (eq. 4.11, 4.13), and the closed-form posture for a
//! given elbow, wrist and hand orientation. [`reconstruction`] runs the augmented-Jacobian inverse
//! kinematics of eq. 4.5/4.6 on top of it.
//!
//! # Frames
//! Everything here is in 004's reference frame 0, at the shoulder, for a **right** arm: x lateral
//! (to the patient's right), y up, z backward (so forward is −z). A left arm is reconstructed in
//! the mirror image (x negated), which gives the same anatomical angles for both sides.
//! [`ArmPlacement`] converts from a device's coordinates (x right, y forward, z up).
//!
//! # Joints
//! q1 shoulder abduction, q2 shoulder flexion, q3 shoulder internal rotation, q4 elbow flexion,
//! q5 forearm pronation, q6 wrist deviation, q7 wrist flexion (§4.2.1's order), rad. All zero: the
//! arm hangs straight down with the palm facing the thigh.
//!
//! 004's Fig. 4.1 gives the D-H table as an image that the text does not carry. Chosen: the chain
//! as a product of elementary rotations, the shoulder `Rz(q1)·Rx(q2)·Ry(q3)`, the elbow `Rx(q4)`,
//! the wrist `Ry(q5)·Rz(q6)·Rx(q7)`, with the segments along −y. It reproduces eq. 4.10 exactly
//! (the elbow at `l_u·[sin q1 cos q2, −cos q1 cos q2, −sin q2]`) and has the joint axes and order
//! of §4.2.1; a D-H parameterisation of the same axes gives the same poses.

pub mod reconstruction;

use crate::error::{ParameterError, in_range};
use nalgebra::{Matrix3, Rotation3, SMatrix, Unit, Vector3};

/// Joints of the arm.
pub const ARM_JOINTS: usize = 7;

/// The seven joint angles, rad, in the order of [`JOINT_NAMES`].
pub type ArmJoints = [f64; ARM_JOINTS];

/// The joints' names, as the recording and the reports write them.
pub const JOINT_NAMES: [&str; ARM_JOINTS] = [
    "shoulder_abduction",
    "shoulder_flexion",
    "shoulder_rotation",
    "elbow_flexion",
    "forearm_pronation",
    "wrist_deviation",
    "wrist_flexion",
];

/// Standard gravity, m/s² (the accelerometer's static reading of a hanging arm).
pub const GRAVITY: f64 = 9.80665;

/// The unit vector V̂ of eq. 4.7 (004 asks for a vertical one). Chosen: **down**, so the swivel
/// angle is 0 with the elbow at its lowest and stays continuous around the relaxed posture (with
/// V̂ up, the relaxed arm sits on atan2's ±π cut).
pub fn reference_vertical() -> Vector3<f64> {
    Vector3::new(0.0, -1.0, 0.0)
}

/// A 3×7 Jacobian (a point's velocity per joint speed).
pub type PointJacobian = SMatrix<f64, 3, ARM_JOINTS>;
/// The 6×7 geometric Jacobian of the hand (linear velocity over angular velocity).
pub type HandJacobian = SMatrix<f64, 6, ARM_JOINTS>;

/// The arm's segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanArm {
    upper_arm: f64,
    forearm: f64,
}

/// The arm in one posture: where its joints are and how its frames point (frame 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    /// The elbow's centre, m.
    pub elbow: Vector3<f64>,
    /// The wrist's centre (where the hand holds the handle), m.
    pub wrist: Vector3<f64>,
    /// The upper arm's frame (after q1–q3).
    pub upper_arm: Rotation3<f64>,
    /// The forearm's frame (after q4).
    pub forearm: Rotation3<f64>,
    /// The hand's frame (after q7).
    pub hand: Rotation3<f64>,
    /// Each joint's axis, unit vectors.
    pub axes: [Vector3<f64>; ARM_JOINTS],
}

impl HumanArm {
    /// An arm with an upper arm (shoulder to elbow) and a forearm (elbow to the hand's centre) of
    /// these lengths, m (each 0.1–0.6).
    pub fn new(upper_arm: f64, forearm: f64) -> Result<Self, ParameterError> {
        Ok(Self {
            upper_arm: in_range("upper_arm_length", upper_arm, 0.1, 0.6, "m")?,
            forearm: in_range("forearm_length", forearm, 0.1, 0.6, "m")?,
        })
    }

    /// Shoulder to elbow, m.
    pub fn upper_arm(&self) -> f64 {
        self.upper_arm
    }

    /// Elbow to the hand's centre, m.
    pub fn forearm(&self) -> f64 {
        self.forearm
    }

    /// The pose of the arm at `q` (eq. 4.1).
    pub fn forward(&self, q: &ArmJoints) -> ArmPose {
        let rot = |axis: Unit<Vector3<f64>>, a: f64| Rotation3::from_axis_angle(&axis, a);
        let (x, y, z) = (Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis());
        let r1 = rot(z, q[0]);
        let r2 = r1 * rot(x, q[1]);
        let r3 = r2 * rot(y, q[2]);
        let r4 = r3 * rot(x, q[3]);
        let r5 = r4 * rot(y, q[4]);
        let r6 = r5 * rot(z, q[5]);
        let r7 = r6 * rot(x, q[6]);
        let down = Vector3::new(0.0, -1.0, 0.0);
        let elbow = r3 * (down * self.upper_arm);
        let wrist = elbow + r4 * (down * self.forearm);
        ArmPose {
            elbow,
            wrist,
            upper_arm: r3,
            forearm: r4,
            hand: r7,
            axes: [
                Vector3::z(),
                r1 * Vector3::x(),
                r2 * Vector3::y(),
                r3 * Vector3::x(),
                r4 * Vector3::y(),
                r5 * Vector3::z(),
                r6 * Vector3::x(),
            ],
        }
    }

    /// The hand's geometric Jacobian (wrist velocity; angular velocity of the hand) and the
    /// elbow's position Jacobian `E` of eq. 4.8 at `pose`. Joints 1–3 turn about the shoulder,
    /// joint 4 about the elbow, joints 5–7 about the wrist.
    pub fn jacobians(&self, pose: &ArmPose) -> (HandJacobian, PointJacobian) {
        let mut hand = HandJacobian::zeros();
        let mut elbow = PointJacobian::zeros();
        for (i, axis) in pose.axes.iter().enumerate() {
            let origin = match i {
                0..=2 => Vector3::zeros(),
                3 => pose.elbow,
                _ => pose.wrist,
            };
            let v = axis.cross(&(pose.wrist - origin));
            hand.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            hand.fixed_view_mut::<3, 1>(3, i).copy_from(axis);
            if i < 3 {
                elbow
                    .fixed_view_mut::<3, 1>(0, i)
                    .copy_from(&axis.cross(&pose.elbow));
            }
        }
        (hand, elbow)
    }

    /// The swivel angle's Jacobian `J_α` (eq. 4.8–4.9): `α̇ = J_α·q̇`, from α's gradients with
    /// respect to the elbow and the wrist (central differences of eq. 4.7, step 1 µm) and the two
    /// points' Jacobians. The same quantity as eq. 4.8's closed form, without its algebra.
    pub fn swivel_jacobian(
        &self,
        pose: &ArmPose,
        hand: &HandJacobian,
        elbow: &PointJacobian,
    ) -> SMatrix<f64, 1, ARM_JOINTS> {
        const H: f64 = 1e-6;
        let mut d_elbow = SMatrix::<f64, 1, 3>::zeros();
        let mut d_wrist = SMatrix::<f64, 1, 3>::zeros();
        for k in 0..3 {
            let mut step = Vector3::zeros();
            step[k] = H;
            d_elbow[k] = wrapped(
                swivel_angle(pose.elbow + step, pose.wrist)
                    - swivel_angle(pose.elbow - step, pose.wrist),
            ) / (2.0 * H);
            d_wrist[k] = wrapped(
                swivel_angle(pose.elbow, pose.wrist + step)
                    - swivel_angle(pose.elbow, pose.wrist - step),
            ) / (2.0 * H);
        }
        d_elbow * elbow + d_wrist * hand.fixed_view::<3, ARM_JOINTS>(0, 0)
    }

    /// `wrist` moved into the arm's reach, m: the nearest point no nearer the shoulder than the
    /// folded arm allows (|upper − forearm| + 1 mm) and no farther than 99.9 % of the full reach
    /// (a hand beyond it is a wrong limb length or shoulder, or a handle the arm cannot follow).
    pub fn within_reach(&self, wrist: Vector3<f64>) -> Vector3<f64> {
        let (lo, hi) = (
            (self.upper_arm - self.forearm).abs() + 1e-3,
            (self.upper_arm + self.forearm) * 0.999,
        );
        let d = wrist.norm();
        if d > 1e-9 && !(lo..=hi).contains(&d) {
            wrist * (d.clamp(lo, hi) / d)
        } else {
            wrist
        }
    }

    /// The circle the elbow can be on with the shoulder at the origin and the wrist at `wrist`
    /// (004 §4.3.2): its centre `ū`, radius ρ and the basis (b1, b2) in its plane, b1 towards
    /// V̂ (the elbow's lowest point) and b2 = ŵ × b1, so the elbow at swivel α is
    /// `ū + ρ(cos α·b1 + sin α·b2)`. The distance is clamped to what the arm can span.
    pub fn elbow_circle(&self, wrist: Vector3<f64>) -> ElbowCircle {
        let (lu, lf) = (self.upper_arm, self.forearm);
        let span = ((lu - lf).abs() + 1e-6)..=(lu + lf - 1e-6);
        let d = wrist.norm().clamp(*span.start(), *span.end());
        let axis = if wrist.norm() > 1e-9 {
            wrist / wrist.norm()
        } else {
            Vector3::new(0.0, -1.0, 0.0)
        };
        let cos_phi = ((d * d + lu * lu - lf * lf) / (2.0 * lu * d)).clamp(-1.0, 1.0);
        let v = reference_vertical();
        let mut b1 = v - axis * axis.dot(&v);
        if b1.norm() < 1e-9 {
            // The wrist straight below or above the shoulder: the reference plane is undefined
            // (004 §4.3.1); any direction across the axis serves.
            b1 = Vector3::new(0.0, 0.0, 1.0) - axis * axis.z;
        }
        let b1 = b1.normalize();
        ElbowCircle {
            centre: axis * (lu * cos_phi),
            radius: lu * (1.0 - cos_phi * cos_phi).max(0.0).sqrt(),
            b1,
            b2: axis.cross(&b1),
        }
    }

    /// The elbow whose height (its y in frame 0) is `height`, on the arm's lateral side (x larger,
    /// away from the body), with the wrist at `wrist` (004 §4.3.2, eq. 4.13): the elbow circle cut
    /// at that height. Returns the elbow and its swivel angle; a height the circle does not reach
    /// (noise, a wrong limb length) is clamped to its lowest or highest point.
    ///
    /// 004 picks one root of a quadratic without saying which; chosen: the lateral one, where a
    /// seated patient's elbow is (the trunk is medial).
    pub fn elbow_at_height(&self, wrist: Vector3<f64>, height: f64) -> (Vector3<f64>, f64) {
        let c = self.elbow_circle(wrist);
        // height = u_y + ρ(cos α b1_y + sin α b2_y) = u_y + ρ R cos(α − ψ).
        let r = (c.b1.y * c.b1.y + c.b2.y * c.b2.y).sqrt();
        if c.radius < 1e-9 || r < 1e-9 {
            return (c.at(0.0), 0.0);
        }
        let psi = c.b2.y.atan2(c.b1.y);
        let spread = ((height - c.centre.y) / (c.radius * r))
            .clamp(-1.0, 1.0)
            .acos();
        let (a, b) = (wrapped(psi + spread), wrapped(psi - spread));
        let (ea, eb) = (c.at(a), c.at(b));
        if ea.x >= eb.x { (ea, a) } else { (eb, b) }
    }

    /// The posture with the elbow at `elbow`, the wrist at `wrist` and the hand's frame `hand`, in
    /// closed form (eq. 4.10 inverted for q1, q2; the forearm's direction for q3, q4; the wrist's
    /// rotation for q5–q7). `elbow` must be `upper_arm` from the shoulder and `forearm` from the
    /// wrist (as [`HumanArm::elbow_circle`]'s points are); where q3 is undefined (elbow straight)
    /// `q3_hint` is kept.
    pub fn posture(
        &self,
        elbow: Vector3<f64>,
        wrist: Vector3<f64>,
        hand: &Rotation3<f64>,
        q3_hint: f64,
    ) -> ArmJoints {
        let e = elbow / self.upper_arm;
        let q2 = (-e.z).clamp(-1.0, 1.0).asin();
        let q1 = e.x.atan2(-e.y);
        let rot = |axis: Unit<Vector3<f64>>, a: f64| Rotation3::from_axis_angle(&axis, a);
        let r2 = rot(Vector3::z_axis(), q1) * rot(Vector3::x_axis(), q2);
        let f = r2.inverse() * ((wrist - elbow) / self.forearm);
        let q4 = e
            .dot(&((wrist - elbow) / self.forearm))
            .clamp(-1.0, 1.0)
            .acos();
        let q3 = if q4.sin() > 1e-6 {
            (-f.x).atan2(-f.z)
        } else {
            q3_hint
        };
        let r4 = r2 * rot(Vector3::y_axis(), q3) * rot(Vector3::x_axis(), q4);
        let m: Matrix3<f64> = (r4.inverse() * hand).into_inner();
        // m = Ry(q5)·Rz(q6)·Rx(q7).
        let q6 = m[(1, 0)].clamp(-1.0, 1.0).asin();
        let q5 = (-m[(2, 0)]).atan2(m[(0, 0)]);
        let q7 = (-m[(1, 2)]).atan2(m[(1, 1)]);
        [q1, q2, q3, q4, q5, q6, q7]
    }
}

/// The circle of the elbow's internal motion (004 Fig. 4.1, right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElbowCircle {
    /// Its centre ū on the shoulder–wrist line, m.
    pub centre: Vector3<f64>,
    /// Its radius ρ, m.
    pub radius: f64,
    /// Towards the elbow's lowest point (swivel 0).
    pub b1: Vector3<f64>,
    /// ŵ × b1 (swivel π/2).
    pub b2: Vector3<f64>,
}

impl ElbowCircle {
    /// The elbow at swivel angle `alpha`, m.
    pub fn at(&self, alpha: f64) -> Vector3<f64> {
        self.centre + (self.b1 * alpha.cos() + self.b2 * alpha.sin()) * self.radius
    }
}

/// The swivel angle α of eq. 4.7: the angle about the shoulder–wrist line between the reference
/// plane (through V̂, [`reference_vertical`]) and the plane of shoulder, elbow and wrist, rad in
/// (−π, π]. Shoulder at the origin.
pub fn swivel_angle(elbow: Vector3<f64>, wrist: Vector3<f64>) -> f64 {
    let n = wrist.norm();
    if n < 1e-12 {
        return 0.0;
    }
    let w = wrist / n;
    let p = elbow - w * w.dot(&elbow);
    let v = reference_vertical();
    w.dot(&v.cross(&p)).atan2(v.dot(&p))
}

/// The elbow's height from the upper arm's radial acceleration `radial` (m/s², along the upper
/// arm towards the shoulder; +g when the arm hangs still), eq. 4.11: `e_y = −ä_y·l_u / g`.
pub fn elbow_height_from_acceleration(radial: f64, upper_arm: f64) -> f64 {
    -(radial / GRAVITY).clamp(-1.0, 1.0) * upper_arm
}

/// An angle wrapped to (−π, π].
pub fn wrapped(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// Where an arm sits relative to a device: the shoulder in device coordinates (x right, y
/// forward, z up, m) and which arm it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPlacement {
    /// The shoulder's centre in device coordinates, m (already on the playing side).
    pub shoulder: [f64; 3],
    /// −1 for a left arm (reconstructed in the mirror image), +1 for a right arm.
    pub mirror: f64,
}

impl ArmPlacement {
    /// A point in device coordinates in frame 0 of the (mirrored) right arm, m.
    pub fn to_arm(&self, p: [f64; 3]) -> Vector3<f64> {
        Vector3::new(
            self.mirror * (p[0] - self.shoulder[0]),
            p[2] - self.shoulder[2],
            -(p[1] - self.shoulder[1]),
        )
    }

    /// A velocity in device coordinates in frame 0, m/s.
    pub fn velocity_to_arm(&self, v: [f64; 3]) -> Vector3<f64> {
        Vector3::new(self.mirror * v[0], v[2], -v[1])
    }

    /// A point of frame 0 back in device coordinates, m.
    pub fn to_device(&self, p: Vector3<f64>) -> [f64; 3] {
        [
            self.shoulder[0] + self.mirror * p.x,
            self.shoulder[1] - p.z,
            self.shoulder[2] + p.y,
        ]
    }
}

/// The elbow's swivel out from its lowest point, rad, of the posture that defines the neutral
/// grip at the workspace's centre ([`neutral_grip`]): the app's reconstruction and the simulated
/// patient hold the handle the same way.
pub const NEUTRAL_GRIP_SWIVEL: f64 = 0.45;

/// The hand's orientation on a handle held in a neutral power grip with the hand at `wrist` (frame
/// 0): the forearm's frame of the posture with the elbow `lateral_swivel` out from its lowest point
/// (negative for a forward reach of the right arm: see [`HumanArm::elbow_at_height`]) and the
/// wrist straight. End-effector robots give the hand's position only; their handle fixes the
/// hand's orientation, and this is the orientation the reconstruction holds it to (chosen, with
/// the handle at the workspace's centre: a stated assumption, not a measurement).
pub fn neutral_grip(arm: &HumanArm, wrist: Vector3<f64>, lateral_swivel: f64) -> Rotation3<f64> {
    let c = arm.elbow_circle(wrist);
    let (a, b) = (c.at(lateral_swivel), c.at(-lateral_swivel));
    let elbow = if a.x >= b.x { a } else { b };
    let q = arm.posture(elbow, wrist, &Rotation3::identity(), 0.0);
    arm.forward(&[q[0], q[1], q[2], q[3], 0.0, 0.0, 0.0]).hand
}

#[cfg(test)]
mod tests;
