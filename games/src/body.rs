//! The patient's body as the daily-living tasks need it: which arm, the limb lengths, where the
//! shoulder sits in device coordinates, and what follows from them (where the mouth is, how far
//! the arm reaches).
//!
//! The sources leave the task geometry open (spec `games-and-exercises.md`, drinking task: GAP).
//! Chosen: segment proportions of stature H from Drillis & Contini as tabulated in Winter,
//! *Biomechanics and Motor Control of Human Movement* (upper arm 0.186 H, biacromial width
//! 0.259 H, shoulder height 0.818 H, chin 0.870 H), with the mouth taken 0.02 H above the chin and
//! 0.06 H in front of the shoulder. H is estimated from the upper-arm length. Every number is a
//! field, so a therapist can measure instead.

use crate::config_error::ConfigError;
use serde::{Deserialize, Serialize};

/// Which arm plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Right arm.
    Right,
    /// Left arm (x mirrored).
    Left,
}

impl Side {
    /// "left" or "right", as configs, records and the command line write it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }

    /// The side named `name` ("left" or "right"), if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "left" => Some(Self::Left),
            "right" => Some(Self::Right),
            _ => None,
        }
    }
}

/// Upper arm length as a fraction of stature (Drillis & Contini).
const UPPER_ARM_PER_STATURE: f64 = 0.186;
/// Half the biacromial width as a fraction of stature.
const HALF_SHOULDER_WIDTH_PER_STATURE: f64 = 0.259 / 2.0;
/// Mouth above the shoulder, fraction of stature (chin 0.870 + 0.02 − shoulder 0.818).
const MOUTH_ABOVE_SHOULDER_PER_STATURE: f64 = 0.072;
/// Mouth in front of the shoulder, fraction of stature.
const MOUTH_FORWARD_PER_STATURE: f64 = 0.06;

/// The arm that plays and where it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArmGeometry {
    /// Which arm plays; the left arm mirrors x.
    pub side: Side,
    /// Shoulder to elbow, m (0.15–0.45). Default 0.30 m.
    pub upper_arm_length: f64,
    /// Elbow to the centre of the hand (where it holds the handle), m (0.15–0.5). Default 0.33 m.
    pub forearm_length: f64,
    /// The playing shoulder in device coordinates for the right arm (x mirrored for the left), m.
    /// Default (0.16, −0.33, 0.05): behind and above the workspace's centre.
    pub shoulder: [f64; 3],
}

impl Default for ArmGeometry {
    fn default() -> Self {
        Self {
            side: Side::Right,
            upper_arm_length: 0.30,
            forearm_length: 0.33,
            shoulder: [0.16, -0.33, 0.05],
        }
    }
}

/// A patient's limb lengths as their record keeps them, m (the records check them: upper arm and
/// forearm 0.15–0.5 m, hand 0.1–0.3 m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimbLengths {
    /// Shoulder to elbow, m.
    pub upper_arm: f64,
    /// Elbow to wrist, m.
    pub forearm: f64,
    /// Wrist to the tip of the middle finger, m.
    pub hand: f64,
}

impl ArmGeometry {
    /// This arm (its side and shoulder) with a patient's own limb lengths: the upper arm as
    /// measured and the forearm to the middle of the hand, where the handle sits (forearm + half
    /// the hand: a choice, the seeds do not say where the grip is). Refused, naming the field,
    /// when that is outside [`Self::validate`]'s ranges.
    pub fn with_limbs(&self, limbs: &LimbLengths) -> Result<Self, ConfigError> {
        let arm = Self {
            upper_arm_length: limbs.upper_arm,
            forearm_length: limbs.forearm + limbs.hand / 2.0,
            ..self.clone()
        };
        arm.validate("patient record")?;
        Ok(arm)
    }

    /// Checks every field; `game` names the task in errors.
    pub fn validate(&self, game: &'static str) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(game, field, value, lo, hi);
        range("upper_arm_length", self.upper_arm_length, 0.15, 0.45)?;
        range("forearm_length", self.forearm_length, 0.15, 0.5)?;
        for s in self.shoulder {
            range("shoulder", s, -1.0, 1.0)?;
        }
        Ok(())
    }

    /// +1 for the right arm, −1 for the left.
    pub fn mirror(&self) -> f64 {
        if self.side == Side::Left { -1.0 } else { 1.0 }
    }

    /// The shoulder in device coordinates (mirrored for the left arm), m.
    pub fn shoulder_position(&self) -> [f64; 3] {
        [
            self.mirror() * self.shoulder[0],
            self.shoulder[1],
            self.shoulder[2],
        ]
    }

    /// A point given for the right arm, in device coordinates for this arm.
    pub fn place(&self, right_arm_point: [f64; 3]) -> [f64; 3] {
        [
            self.mirror() * right_arm_point[0],
            right_arm_point[1],
            right_arm_point[2],
        ]
    }

    /// Stature estimated from the upper arm, m.
    pub fn stature(&self) -> f64 {
        self.upper_arm_length / UPPER_ARM_PER_STATURE
    }

    /// The full reach, shoulder to hand, m.
    pub fn reach(&self) -> f64 {
        self.upper_arm_length + self.forearm_length
    }

    /// The mouth in device coordinates, m: on the midline of the body, above and in front of the
    /// shoulder by the proportions in the module documentation.
    pub fn mouth(&self) -> [f64; 3] {
        let h = self.stature();
        let s = self.shoulder_position();
        [
            s[0] - self.mirror() * HALF_SHOULDER_WIDTH_PER_STATURE * h,
            s[1] + MOUTH_FORWARD_PER_STATURE * h,
            s[2] + MOUTH_ABOVE_SHOULDER_PER_STATURE * h,
        ]
    }

    /// Whether the hand can be at `point` (m): no farther from the shoulder than 95 % of the
    /// reach and no nearer than the elbow allows (|upper − forearm| + 5 cm).
    pub fn can_reach(&self, point: [f64; 3]) -> bool {
        let s = self.shoulder_position();
        let d = ((point[0] - s[0]).powi(2) + (point[1] - s[1]).powi(2) + (point[2] - s[2]).powi(2))
            .sqrt();
        d <= 0.95 * self.reach() && d >= (self.upper_arm_length - self.forearm_length).abs() + 0.05
    }

    /// `Ok` if the hand can be at `point`, else an error naming `field` of `game`.
    pub fn check_reachable(
        &self,
        game: &'static str,
        field: &'static str,
        point: [f64; 3],
    ) -> Result<(), ConfigError> {
        if self.can_reach(point) {
            Ok(())
        } else {
            Err(ConfigError {
                game,
                field,
                value: format!("{point:.3?}"),
                message: format!(
                    "out of the arm's reach (shoulder at {:.3?}, reach {:.2} m)",
                    self.shoulder_position(),
                    self.reach()
                ),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patients_limbs_replace_the_lengths_and_keep_the_side_and_shoulder() {
        let left = ArmGeometry {
            side: Side::Left,
            ..ArmGeometry::default()
        };
        let limbs = LimbLengths {
            upper_arm: 0.28,
            forearm: 0.24,
            hand: 0.18,
        };
        let arm = left.with_limbs(&limbs).unwrap();
        assert_eq!(arm.side, Side::Left);
        assert_eq!(arm.shoulder, left.shoulder);
        assert_eq!(arm.upper_arm_length, 0.28);
        assert!((arm.forearm_length - 0.33).abs() < 1e-12);
        let long = LimbLengths {
            upper_arm: 0.49,
            ..limbs
        };
        let e = left.with_limbs(&long).unwrap_err().to_string();
        assert!(e.contains("upper_arm_length"), "{e}");
    }

    #[test]
    fn mouth_is_on_the_midline_above_and_in_front_of_the_shoulder() {
        let right = ArmGeometry::default();
        let m = right.mouth();
        // H = 0.30/0.186 = 1.613 m: half shoulder width 0.209 m, mouth 0.116 m up, 0.097 m forward.
        assert!((m[0] - (0.16 - 0.2089)).abs() < 1e-3, "{m:?}");
        assert!((m[1] - (-0.33 + 0.0968)).abs() < 1e-3, "{m:?}");
        assert!((m[2] - (0.05 + 0.1161)).abs() < 1e-3, "{m:?}");
        let left = ArmGeometry {
            side: Side::Left,
            ..ArmGeometry::default()
        };
        let l = left.mouth();
        assert!((l[0] + m[0]).abs() < 1e-12, "mirrored: {l:?} {m:?}");
        assert!(!right.can_reach([0.16, 0.5, 0.05]), "too far");
        assert!(right.can_reach([0.1, 0.1, -0.05]));
        let e = ArmGeometry {
            upper_arm_length: 0.05,
            ..ArmGeometry::default()
        }
        .validate("drinking")
        .unwrap_err()
        .to_string();
        assert!(e.contains("upper_arm_length = 0.05"), "{e}");
    }
}
