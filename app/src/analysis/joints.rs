//! Joint-space indicators of a session (004 §3.1.3, spec `metrics.md`) from the arm the haptic
//! thread reconstructed (`/arm/joints`): each joint's range of motion against its anatomical
//! range, the inter-joint coordination of the pairs 004 uses (1,4), (2,4), (6,7), and the arm's
//! manipulability along the session.
//!
//! Anatomical ranges (the whole arc, both directions), from the AAOS norms (Greene & Heckman, *The
//! Clinical Measurement of Joint Motion*, 1994): shoulder abduction 180°, flexion–extension 240°,
//! internal–external rotation 160°, elbow flexion 150°, pronation–supination 160°, radial–ulnar
//! deviation 50°, wrist flexion–extension 150°. Manipulability is of the hand's translation (the
//! 3×7 position Jacobian: what reaching uses), averaged over a sample every 10 ms.

use crate::recording::reader::Recording;
use rehab_games::metrics::joints::{coordination, manipulability, range_of_motion};
use rehab_physics::human_arm::{ARM_JOINTS, HumanArm, JOINT_NAMES};
use serde::Serialize;

/// The anatomical ranges of the joints, rad (module documentation).
pub const ANATOMICAL_RANGE_DEG: [f64; ARM_JOINTS] =
    [180.0, 240.0, 160.0, 150.0, 160.0, 50.0, 150.0];

/// The pairs of 004's coordination indicators (1-based joint numbers).
const PAIRS: [(usize, usize); 3] = [(1, 4), (2, 4), (6, 7)];

/// One joint's range of motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointRange {
    /// The joint (`shoulder_abduction`, …).
    pub joint: &'static str,
    /// Smallest and largest angle, rad.
    pub min: f64,
    /// Largest angle, rad.
    pub max: f64,
    /// (max − min) / anatomical range, 0–1.
    pub rom: f64,
}

/// The coordination of two joints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointPair {
    /// The first joint.
    pub first: &'static str,
    /// The second joint.
    pub second: &'static str,
    /// Pearson's coefficient of their angles, −1–1 (`None`: one of them does not move).
    pub coordination: Option<f64>,
}

/// The joint-space indicators of a session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointAnalysis {
    /// Samples of the reconstructed arm.
    pub samples: usize,
    /// Whether the swivel angle was measured (an accelerometer) in every sample; if not, the
    /// angles are approximate.
    pub measured_swivel: bool,
    /// Per joint.
    pub ranges: Vec<JointRange>,
    /// 004's pairs.
    pub coordination: Vec<JointPair>,
    /// Mean √det(J·Jᵀ) of the hand's translation, m³.
    pub manipulability_w1: f64,
    /// Mean √(1 − σ_min²/σ_max²) (0 isotropic, 1 singular).
    pub manipulability_w2: f64,
}

/// The joint indicators of `recording`; `None` when it holds no reconstructed arm.
pub fn analyze_joints(recording: &Recording) -> Option<JointAnalysis> {
    let samples = &recording.arm_joints;
    if samples.len() < 2 {
        return None;
    }
    let series: Vec<Vec<f64>> = (0..ARM_JOINTS)
        .map(|i| samples.iter().map(|(_, j)| j.joints[i]).collect())
        .collect();
    let ranges = series
        .iter()
        .zip(JOINT_NAMES)
        .zip(ANATOMICAL_RANGE_DEG)
        .map(|((q, joint), range)| {
            let (min, max) = q
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
                    (lo.min(*a), hi.max(*a))
                });
            JointRange {
                joint,
                min,
                max,
                rom: range_of_motion(q, range.to_radians()).unwrap_or(0.0),
            }
        })
        .collect();
    let coordination = PAIRS
        .iter()
        .map(|&(a, b)| JointPair {
            first: JOINT_NAMES[a - 1],
            second: JOINT_NAMES[b - 1],
            coordination: coordination(&series[a - 1], &series[b - 1]).ok(),
        })
        .collect();
    let geometry = recording.arm_geometry();
    let arm = HumanArm::new(geometry.upper_arm_length, geometry.forearm_length).ok()?;
    let (mut w1, mut w2, mut n) = (0.0, 0.0, 0.0);
    let mut last = f64::NEG_INFINITY;
    for (_, j) in samples {
        // At most 100 Hz (the recording holds 100 Hz; older ones every tick).
        if j.time - last < 0.009 {
            continue;
        }
        last = j.time;
        let pose = arm.forward(&j.joints);
        let (hand, _) = arm.jacobians(&pose);
        let rows: Vec<Vec<f64>> = (0..3)
            .map(|r| (0..ARM_JOINTS).map(|c| hand[(r, c)]).collect())
            .collect();
        if let Ok((a, b)) = manipulability(&rows) {
            w1 += a;
            w2 += b;
            n += 1.0;
        }
    }
    let n = f64::max(n, 1.0);
    Some(JointAnalysis {
        samples: samples.len(),
        measured_swivel: samples.iter().all(|(_, j)| j.measured_swivel == 1),
        ranges,
        coordination,
        manipulability_w1: w1 / n,
        manipulability_w2: w2 / n,
    })
}

impl std::fmt::Display for JointAnalysis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "Joints ({} samples of the reconstructed arm{}):",
            self.samples,
            if self.measured_swivel {
                ""
            } else {
                "; no accelerometer: approximate"
            }
        )?;
        for r in &self.ranges {
            writeln!(
                f,
                "  {:<20} {:7.1}° to {:7.1}°  ROM {:5.1} % of its anatomical range",
                r.joint,
                r.min.to_degrees(),
                r.max.to_degrees(),
                100.0 * r.rom
            )?;
        }
        for p in &self.coordination {
            match p.coordination {
                Some(c) => writeln!(f, "  coordination {} / {}: {c:.2}", p.first, p.second)?,
                None => writeln!(
                    f,
                    "  coordination {} / {}: a joint does not move",
                    p.first, p.second
                )?,
            }
        }
        writeln!(
            f,
            "  manipulability w1 {:.4} m³, w2 {:.2}",
            self.manipulability_w1, self.manipulability_w2
        )
    }
}
