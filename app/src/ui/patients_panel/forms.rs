//! The patient page's forms as typed: registering a patient, entering an assessment.

use crate::clinic::records::Patient;
use rehab_games::body::Side;

/// The registration form, as typed.
#[derive(Debug, Clone)]
pub struct PatientForm {
    /// Pseudonymous id.
    pub pseudonym: String,
    /// "left" or "right".
    pub affected_side: String,
    /// Upper-arm length, m.
    pub upper_arm_m: f64,
    /// Forearm length, m.
    pub forearm_m: f64,
    /// Hand length, m.
    pub hand_m: f64,
    /// Stroke date, YYYY-MM-DD (empty: unknown).
    pub stroke_date: String,
    /// Admission date, YYYY-MM-DD (empty: unknown).
    pub admission_date: String,
    /// Study group (empty: none).
    pub study_group: String,
    /// The neglected side, if any.
    pub neglect_side: Option<Side>,
    /// The patient's language (`None`: the console's).
    pub language: Option<rehab_games::language::Language>,
}

impl Default for PatientForm {
    fn default() -> Self {
        Self {
            pseudonym: String::new(),
            affected_side: "right".into(),
            upper_arm_m: 0.30,
            forearm_m: 0.26,
            hand_m: 0.19,
            stroke_date: String::new(),
            admission_date: String::new(),
            study_group: String::new(),
            neglect_side: None,
            language: None,
        }
    }
}

impl PatientForm {
    pub(super) fn patient(&self) -> Patient {
        let opt = |s: &str| (!s.trim().is_empty()).then(|| s.trim().to_owned());
        Patient {
            pseudonym: self.pseudonym.trim().to_owned(),
            affected_side: self.affected_side.clone(),
            upper_arm_m: self.upper_arm_m,
            forearm_m: self.forearm_m,
            hand_m: self.hand_m,
            stroke_date: opt(&self.stroke_date),
            admission_date: opt(&self.admission_date),
            study_group: opt(&self.study_group),
            neglect_side: self.neglect_side.map(|s| s.name().to_owned()),
            language: self.language.map(|l| l.code().to_owned()),
        }
    }
}

/// The assessment form, as typed: each scale is entered only when its box is ticked.
#[derive(Debug, Clone)]
pub struct AssessmentForm {
    /// Date, YYYY-MM-DD.
    pub date: String,
    /// Fugl-Meyer UE: (entered, shoulder-elbow-coordination, wrist-hand, total).
    pub fugl_meyer: (bool, u8, u8, u8),
    /// Motor Power: (entered, value).
    pub motor_power: (bool, u8),
    /// FIM: (entered, total, motor).
    pub fim: (bool, u8, u8),
    /// VAS pain: (entered, mm).
    pub vas_pain: (bool, f64),
    /// MMSE: (entered, value).
    pub mmse: (bool, u8),
    /// Nine-Hole Peg: (entered, s).
    pub nine_hole_peg: (bool, f64),
    /// Notes.
    pub notes: String,
}

impl Default for AssessmentForm {
    fn default() -> Self {
        Self {
            date: rehab_device::timekeeping::rfc3339_now()
                .chars()
                .take(10)
                .collect(),
            fugl_meyer: (false, 0, 0, 0),
            motor_power: (false, 0),
            fim: (false, 18, 13),
            vas_pain: (false, 0.0),
            mmse: (false, 30),
            nine_hole_peg: (false, 60.0),
            notes: String::new(),
        }
    }
}

impl AssessmentForm {
    /// The scales entered.
    pub fn scales(&self) -> crate::clinic::records::assessment::ClinicalScales {
        use crate::clinic::records::assessment::{ClinicalScales, Fim, FuglMeyer};
        let (fm, sec, wh, total) = self.fugl_meyer;
        ClinicalScales {
            fugl_meyer: fm.then_some(FuglMeyer {
                total,
                shoulder_elbow_coordination: sec,
                wrist_hand: wh,
            }),
            motor_power: self.motor_power.0.then_some(self.motor_power.1),
            fim: self.fim.0.then_some(Fim {
                total: self.fim.1,
                motor: self.fim.2,
            }),
            vas_pain: self.vas_pain.0.then_some(self.vas_pain.1),
            mmse: self.mmse.0.then_some(self.mmse.1),
            nine_hole_peg_s: self.nine_hole_peg.0.then_some(self.nine_hole_peg.1),
            ..ClinicalScales::default()
        }
    }
}
