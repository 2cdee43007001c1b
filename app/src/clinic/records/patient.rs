//! A patient as the records keep them: pseudonymous, with the lengths of their arm.

use super::{RecordError, check_date, invalid};
use rehab_games::body::Side;
use rehab_physics::OutOfRange;
use serde::{Deserialize, Serialize};

/// A patient as the therapist registers them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Patient {
    /// Pseudonymous id (letters, digits, `-`, `_`; 1–32 characters), used in recordings and
    /// exports. Never a name.
    pub pseudonym: String,
    /// The affected side, "left" or "right".
    pub affected_side: String,
    /// Upper-arm length, m (0.15–0.5).
    pub upper_arm_m: f64,
    /// Forearm length, m (0.15–0.5).
    pub forearm_m: f64,
    /// Hand length, m (0.1–0.3).
    pub hand_m: f64,
    /// Date of the stroke, YYYY-MM-DD.
    pub stroke_date: Option<String>,
    /// Date of admission, YYYY-MM-DD (not before the stroke).
    pub admission_date: Option<String>,
    /// Study group, if in a study (hidden in blinded exports).
    pub study_group: Option<String>,
    /// The neglected side (003 §1.3), "left" or "right", if any: the patient view points to
    /// targets on that side with an arrow at the screen's edge and a cue from that side.
    #[serde(default)]
    pub neglect_side: Option<String>,
    /// The patient's language (`en`, `it`), if not the console's: their screen and the
    /// assistant's voice speak it.
    #[serde(default)]
    pub language: Option<String>,
}

/// "left" or "right" as a [`Side`]; anything else is refused, naming `field`.
pub(crate) fn parse_side(field: &'static str, side: &str) -> Result<Side, RecordError> {
    Side::from_name(side).ok_or_else(|| invalid(field, format!("{side:?}: expected left or right")))
}

impl Patient {
    /// The limb lengths as measured (for the arm's reconstruction).
    pub fn limbs(&self) -> rehab_games::body::LimbLengths {
        rehab_games::body::LimbLengths {
            upper_arm: self.upper_arm_m,
            forearm: self.forearm_m,
            hand: self.hand_m,
        }
    }

    /// The patient's language, if the record has one.
    pub fn language(&self) -> Option<rehab_games::language::Language> {
        self.language
            .as_deref()
            .and_then(rehab_games::language::Language::from_code)
    }

    /// The neglected side, if the record has one.
    pub fn neglect(&self) -> Option<Side> {
        self.neglect_side
            .as_deref()
            .and_then(|s| parse_side("neglect_side", s).ok())
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), RecordError> {
        let p = &self.pseudonym;
        if p.is_empty()
            || p.len() > 32
            || !p
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(invalid(
                "pseudonym",
                format!("{p:?}: 1–32 letters, digits, '-' or '_' (a pseudonym, never a name)"),
            ));
        }
        if !matches!(self.affected_side.as_str(), "left" | "right") {
            return Err(invalid(
                "affected_side",
                format!("{:?}: expected left or right", self.affected_side),
            ));
        }
        if let Some(side) = &self.neglect_side {
            parse_side("neglect_side", side)?;
        }
        if let Some(code) = &self.language {
            code.parse::<rehab_games::language::Language>()
                .map_err(|e| invalid("language", e))?;
        }
        for (field, v, lo, hi) in [
            ("upper_arm_m", self.upper_arm_m, 0.15, 0.5),
            ("forearm_m", self.forearm_m, 0.15, 0.5),
            ("hand_m", self.hand_m, 0.1, 0.3),
        ] {
            OutOfRange::check(field, v, lo, hi, "m")?;
        }
        if let Some(d) = &self.stroke_date {
            check_date("stroke_date", d)?;
        }
        if let Some(d) = &self.admission_date {
            check_date("admission_date", d)?;
        }
        if let (Some(s), Some(a)) = (&self.stroke_date, &self.admission_date)
            && a < s
        {
            return Err(invalid(
                "admission_date",
                format!("{a} is before the stroke ({s})"),
            ));
        }
        Ok(())
    }
}
