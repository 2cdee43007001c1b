//! The console's patient records: a searchable patient list, a form to register a patient (every
//! value checked; a refusal names the field), the patient's page (details and assessments), and
//! "Use for sessions", which makes the patient's pseudonym the one written in the recordings.

use crate::records::{Patient, Records, StoredAssessment};
use egui::{Color32, RichText, Ui};
use std::path::Path;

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
        }
    }
}

impl PatientForm {
    fn patient(&self) -> Patient {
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
        }
    }
}

/// The panel's state.
#[derive(Debug, Default)]
pub struct PatientsPanel {
    records: Option<Records>,
    /// Why the records cannot be used (shown instead of the list).
    pub error: Option<String>,
    /// The search text.
    pub search: String,
    /// The registration form.
    pub form: PatientForm,
    /// The last registration's outcome: (ok, line).
    pub outcome: Option<(bool, String)>,
    /// The patient whose page is open.
    pub open: Option<String>,
    page: Option<(Patient, Vec<StoredAssessment>)>,
    /// The patient the sessions are recorded for.
    pub in_use: Option<String>,
}

impl PatientsPanel {
    /// Opens the records file (creating it); on failure the panel shows why.
    pub fn open_records(&mut self, path: &Path) {
        match Records::open(path) {
            Ok(r) => {
                self.records = Some(r);
                self.error = None;
            }
            Err(e) => self.error = Some(format!("records unavailable: {e}")),
        }
    }

    /// Uses an already open database.
    pub fn with_records(records: Records) -> Self {
        Self {
            records: Some(records),
            ..Self::default()
        }
    }

    fn open_page(&mut self, pseudonym: &str) {
        let Some(r) = &self.records else { return };
        match (r.patient(pseudonym), r.assessments(pseudonym)) {
            (Ok(p), Ok(a)) => {
                self.page = Some((p, a));
                self.open = Some(pseudonym.to_owned());
            }
            (Err(e), _) | (_, Err(e)) => self.error = Some(e.to_string()),
        }
    }

    /// Draws the panel; returns the pseudonym chosen for the sessions, when one is.
    pub fn ui(&mut self, ui: &mut Ui) -> Option<String> {
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(200, 40, 40), e);
        }
        self.records.as_ref()?;
        let mut chosen = None;
        ui.horizontal(|ui| {
            let label = ui.label("Search");
            ui.text_edit_singleline(&mut self.search)
                .labelled_by(label.id);
        });
        let found = self
            .records
            .as_ref()
            .map(|r| r.search_patients(self.search.trim()))
            .transpose();
        match found {
            Ok(Some(list)) => {
                egui::ScrollArea::vertical()
                    .id_salt("patient list")
                    .max_height(120.0)
                    .show(ui, |ui| {
                        if list.is_empty() {
                            ui.weak("no patients match");
                        }
                        for p in &list {
                            let open = self.open.as_deref() == Some(p.as_str());
                            if ui.selectable_label(open, p).clicked() {
                                self.open_page(p);
                            }
                        }
                    });
            }
            Ok(None) => {}
            Err(e) => self.error = Some(e.to_string()),
        }
        if let Some((p, assessments)) = &self.page {
            ui.separator();
            ui.label(RichText::new(format!("Patient {}", p.pseudonym)).strong());
            ui.label(format!(
                "affected side {}; upper arm {:.2} m, forearm {:.2} m, hand {:.2} m",
                p.affected_side, p.upper_arm_m, p.forearm_m, p.hand_m
            ));
            ui.label(format!(
                "stroke {}, admitted {}{}",
                p.stroke_date.as_deref().unwrap_or("–"),
                p.admission_date.as_deref().unwrap_or("–"),
                p.study_group
                    .as_deref()
                    .map_or(String::new(), |g| format!("; study group {g}"))
            ));
            if assessments.is_empty() {
                ui.weak("no assessments yet");
            }
            for a in assessments {
                let s = &a.scales;
                let mut parts = Vec::new();
                if let Some(f) = s.fugl_meyer {
                    parts.push(format!(
                        "Fugl-Meyer {} ({} + {})",
                        f.total, f.shoulder_elbow_coordination, f.wrist_hand
                    ));
                }
                if let Some(m) = s.motor_power {
                    parts.push(format!("Motor Power {m}"));
                }
                if let Some(f) = s.fim {
                    parts.push(format!("FIM {} (motor {})", f.total, f.motor));
                }
                if let Some(m) = s.mmse {
                    parts.push(format!("MMSE {m}"));
                }
                ui.label(format!("{}: {}", a.date, parts.join(", ")));
            }
            let in_use = self.in_use.as_deref() == Some(p.pseudonym.as_str());
            if in_use {
                ui.label(RichText::new("Sessions are recorded for this patient").italics());
            } else if ui.button("Use for sessions").clicked() {
                self.in_use = Some(p.pseudonym.clone());
                chosen = Some(p.pseudonym.clone());
            }
        }
        ui.separator();
        egui::CollapsingHeader::new("Register a patient")
            .id_salt("register patient")
            .show(ui, |ui| self.form_ui(ui));
        chosen
    }

    fn form_ui(&mut self, ui: &mut Ui) {
        let f = &mut self.form;
        egui::Grid::new("patient form")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label("Pseudonymous id");
                ui.text_edit_singleline(&mut f.pseudonym).labelled_by(l.id);
                ui.end_row();
                ui.label("Affected side");
                egui::ComboBox::from_id_salt("side")
                    .selected_text(f.affected_side.clone())
                    .show_ui(ui, |ui| {
                        for s in ["left", "right"] {
                            ui.selectable_value(&mut f.affected_side, s.to_owned(), s);
                        }
                    });
                ui.end_row();
                for (label, v) in [
                    ("Upper arm, m", &mut f.upper_arm_m),
                    ("Forearm, m", &mut f.forearm_m),
                    ("Hand, m", &mut f.hand_m),
                ] {
                    let l = ui.label(label);
                    ui.add(egui::DragValue::new(v).speed(0.005).max_decimals(3))
                        .labelled_by(l.id);
                    ui.end_row();
                }
                for (label, text) in [
                    ("Stroke date (YYYY-MM-DD)", &mut f.stroke_date),
                    ("Admission date", &mut f.admission_date),
                    ("Study group", &mut f.study_group),
                ] {
                    let l = ui.label(label);
                    ui.text_edit_singleline(text).labelled_by(l.id);
                    ui.end_row();
                }
            });
        if ui.button("Register").clicked() {
            self.register();
        }
        if let Some((ok, line)) = &self.outcome {
            let colour = if *ok {
                Color32::from_rgb(40, 140, 60)
            } else {
                Color32::from_rgb(200, 40, 40)
            };
            ui.colored_label(colour, line);
        }
    }

    /// Registers the form's patient (what the Register button does).
    pub fn register(&mut self) {
        let patient = self.form.patient();
        let Some(r) = self.records.as_mut() else {
            return;
        };
        self.outcome = Some(match r.add_patient(&patient) {
            Ok(_) => {
                let line = format!("registered {}", patient.pseudonym);
                self.form = PatientForm::default();
                self.open_page(&patient.pseudonym);
                (true, line)
            }
            Err(e) => (false, format!("not registered: {e}")),
        });
    }
}
