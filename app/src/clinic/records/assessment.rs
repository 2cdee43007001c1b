//! Clinical assessments with their ranges and consistency checks (spec `metrics.md`): a value out
//! of range, or parts that do not add up to their total, is refused with the field named.

use super::RecordError;
use rehab_physics::OutOfRange;
use serde::{Deserialize, Serialize};

/// One assessment session's scales; any may be missing (not assessed that day).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClinicalScales {
    /// Medical Research Council strength, 0–5 per action (`"shoulder_flexion": 3`, …).
    #[serde(default)]
    pub mrc: std::collections::BTreeMap<String, u8>,
    /// Fugl-Meyer upper extremity.
    pub fugl_meyer: Option<FuglMeyer>,
    /// Motricity Index / Motor Power, 0–70.
    pub motor_power: Option<u8>,
    /// Motor Status Scale.
    pub mss: Option<MotorStatusScale>,
    /// Functional Independence Measure, 18–126, with its motor part 13–91.
    pub fim: Option<Fim>,
    /// Visual analogue scale of pain, 0–100 mm.
    pub vas_pain: Option<f64>,
    /// Visual analogue scale of the patient's acceptance of the therapy, 0–100 mm.
    pub vas_acceptance: Option<f64>,
    /// Modified Ashworth per muscle group: "0", "1", "1+", "2", "3" or "4".
    #[serde(default)]
    pub modified_ashworth: std::collections::BTreeMap<String, String>,
    /// Nine-Hole Peg Test, s (> 0, at most 300 s; a test not completed is left out).
    pub nine_hole_peg_s: Option<f64>,
    /// Mini-Mental State Examination, 0–30.
    pub mmse: Option<u8>,
}

/// Fugl-Meyer upper extremity: the parts must add up to the total.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuglMeyer {
    /// Total, 0–66.
    pub total: u8,
    /// Shoulder, elbow and coordination, 0–42.
    pub shoulder_elbow_coordination: u8,
    /// Wrist and hand, 0–24.
    pub wrist_hand: u8,
}

/// Motor Status Scale parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorStatusScale {
    /// Shoulder and elbow, 0–40.
    pub shoulder_elbow: f64,
    /// Wrist and hand, 0–42.
    pub wrist_hand: f64,
}

/// Functional Independence Measure: the motor part cannot exceed the total.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fim {
    /// Total, 18–126.
    pub total: u8,
    /// Motor part, 13–91.
    pub motor: u8,
}

/// A score within `[lo, hi]`, by the project's one range check.
fn range<T: Into<f64>>(field: &str, value: T, lo: T, hi: T) -> Result<(), RecordError> {
    finite_range(field, value.into(), lo.into(), hi.into())
}

fn finite_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), RecordError> {
    OutOfRange::check(field.to_owned(), value, lo, hi, "")?;
    Ok(())
}

impl ClinicalScales {
    /// Checks every range and every sum; the error names the field.
    pub fn validate(&self) -> Result<(), RecordError> {
        for (action, v) in &self.mrc {
            range(&format!("mrc.{action}"), *v, 0, 5)?;
        }
        if let Some(f) = &self.fugl_meyer {
            range("fugl_meyer.total", f.total, 0, 66)?;
            range(
                "fugl_meyer.shoulder_elbow_coordination",
                f.shoulder_elbow_coordination,
                0,
                42,
            )?;
            range("fugl_meyer.wrist_hand", f.wrist_hand, 0, 24)?;
            let sum = u16::from(f.shoulder_elbow_coordination) + u16::from(f.wrist_hand);
            if sum != u16::from(f.total) {
                return Err(RecordError::Invalid {
                    field: "fugl_meyer.total".into(),
                    message: format!(
                        "{} but the parts add up to {sum} ({} + {})",
                        f.total, f.shoulder_elbow_coordination, f.wrist_hand
                    ),
                });
            }
        }
        if let Some(m) = self.motor_power {
            range("motor_power", m, 0, 70)?;
        }
        if let Some(m) = &self.mss {
            finite_range("mss.shoulder_elbow", m.shoulder_elbow, 0.0, 40.0)?;
            finite_range("mss.wrist_hand", m.wrist_hand, 0.0, 42.0)?;
        }
        if let Some(f) = &self.fim {
            range("fim.total", f.total, 18, 126)?;
            range("fim.motor", f.motor, 13, 91)?;
            // The cognitive part (5 items, 1–7 each) is total − motor: 5–35.
            let cognitive = i16::from(f.total) - i16::from(f.motor);
            if !(5..=35).contains(&cognitive) {
                return Err(RecordError::Invalid {
                    field: "fim.motor".into(),
                    message: format!(
                        "{} leaves {cognitive} for the cognitive part of the total {} (it must be 5–35)",
                        f.motor, f.total
                    ),
                });
            }
        }
        if let Some(v) = self.vas_pain {
            finite_range("vas_pain", v, 0.0, 100.0)?;
        }
        if let Some(v) = self.vas_acceptance {
            finite_range("vas_acceptance", v, 0.0, 100.0)?;
        }
        for (muscle, grade) in &self.modified_ashworth {
            if !["0", "1", "1+", "2", "3", "4"].contains(&grade.as_str()) {
                return Err(RecordError::Invalid {
                    field: format!("modified_ashworth.{muscle}"),
                    message: format!("{grade:?} is not a grade (0, 1, 1+, 2, 3, 4)"),
                });
            }
        }
        if let Some(t) = self.nine_hole_peg_s {
            OutOfRange::check_positive("nine_hole_peg_s", t, 300.0, "s")?;
        }
        if let Some(m) = self.mmse {
            range("mmse", m, 0, 30)?;
        }
        Ok(())
    }
}
