//! The console's patient records: a searchable patient list, a form to register a patient (every
//! value checked; a refusal names the field), the patient's page (details and assessments), and
//! "Use for sessions", which makes the patient's pseudonym the one written in the recordings.

mod forms;
mod summary;

pub use forms::{AssessmentForm, PatientForm};

use crate::clinic::records::{AxisProgress, Patient, Records, StoredAssessment};
use crate::ui::tr;
use egui::{Color32, RichText, Ui};
use rehab_games::body::Side;
use rehab_games::language::{Language, Phrase, phrase};
use std::path::Path;
use summary::summary_ui;

/// The panel's state.
#[derive(Debug, Default)]
pub struct PatientsPanel {
    /// The assessment form of the open patient.
    pub assessment: AssessmentForm,
    /// The last assessment's outcome: (ok, line).
    pub assessment_outcome: Option<(bool, String)>,
    records: Option<Records>,
    /// Why the records cannot be used (shown instead of the list).
    pub error: Option<String>,
    /// The search text.
    pub search: String,
    /// The patients matching the search, as last read from the records, and the search text they
    /// are for (`None`: not read yet, or the records changed).
    matches: (Option<String>, Vec<String>),
    /// The registration form.
    pub form: PatientForm,
    /// The last registration's outcome: (ok, line).
    pub outcome: Option<(bool, String)>,
    /// The patient whose page is open.
    pub open: Option<String>,
    page: Option<(Patient, Vec<StoredAssessment>)>,
    /// The open patient's diagnostics per axis, latest against the first.
    progress: Vec<AxisProgress>,
    /// The patient the sessions are recorded for.
    pub in_use: Option<String>,
    /// The record of the patient the sessions are for, when they were just chosen or their
    /// record changed (taken by the console: [`Self::take_patient_for_sessions`]).
    patient_for_sessions: Option<Patient>,
    /// The open patient's program: diagnostics, taught paths, prescriptions, sessions, report.
    pub program: crate::ui::program_panel::ProgramPanel,
    actions: Vec<crate::ui::program_panel::ProgramAction>,
    requests: Vec<PatientsRequest>,
    /// The console's language, which the panel speaks (set by the console each frame).
    pub language: Language,
}

/// What a click on the patient page asked of the records, done after the frame's drawing
/// ([`PatientsPanel::apply_requests`]).
#[derive(Debug, Clone, PartialEq)]
enum PatientsRequest {
    /// Open this patient's page.
    Open(String),
    /// Store the assessment form for this patient.
    SaveAssessment(String),
    /// Register the form's patient.
    Register,
    /// Read the patients matching the search text.
    Search,
    /// Set this patient's neglected side in the records.
    SetNeglect(String, Option<Side>),
    /// Set this patient's language in the records (`None`: the console's).
    SetLanguage(String, Option<Language>),
}

impl PatientsPanel {
    /// Opens the records (creating a file; a ward's server that cannot be reached opens all
    /// the same, its session rows waiting in the data directory); on failure the panel shows
    /// why. Reports go into the data directory's `reports/`.
    pub fn open_records(
        &mut self,
        location: &crate::clinic::records::RecordsLocation,
        data_dir: &Path,
    ) {
        let pending = crate::clinic::records::pending::PendingRows::default_path(data_dir);
        match Records::open_at(location, Some(&pending)) {
            Ok(r) => {
                self.records = Some(r);
                self.error = None;
                self.program.reports_dir = data_dir.join("reports");
            }
            Err(e) => {
                let values = [("error", e.to_string())];
                self.error = Some(crate::ui::tr_with(
                    self.language,
                    "outcome-records-unavailable",
                    &values,
                ));
            }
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
                self.program.reload(r, pseudonym);
                self.progress = r.diagnostic_progress(pseudonym).unwrap_or_default();
            }
            (Err(e), _) | (_, Err(e)) => self.error = Some(e.to_string()),
        }
    }

    /// Does what the last frame's clicks asked of the records: the page to open, the assessment
    /// to store, the patient to register, and the open program's requests.
    pub fn apply_requests(&mut self) {
        for request in std::mem::take(&mut self.requests) {
            match request {
                PatientsRequest::Open(p) => self.open_page(&p),
                PatientsRequest::SaveAssessment(p) => self.save_assessment(&p),
                PatientsRequest::Register => {
                    self.register();
                    self.matches.0 = None;
                }
                PatientsRequest::Search => self.search_records(),
                PatientsRequest::SetNeglect(p, side) => self.set_neglect(&p, side),
                PatientsRequest::SetLanguage(p, language) => self.set_language(&p, language),
            }
        }
        if let (Some(records), Some((p, _))) = (self.records.as_mut(), &self.page) {
            self.program.apply_requests(records, &p.pseudonym);
        }
    }

    /// Draws the panel (no I/O: see [`Self::apply_requests`]); returns the pseudonym chosen for
    /// the sessions, when one is.
    pub fn ui(&mut self, ui: &mut Ui) -> Option<String> {
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(200, 40, 40), e);
        }
        self.records.as_ref()?;
        let language = self.language;
        let mut chosen = None;
        self.list_ui(ui);
        if let Some((p, assessments)) = &self.page {
            ui.separator();
            summary_ui(ui, p, assessments, &self.progress, language);
            let pseudonym = p.pseudonym.clone();
            let mut neglect = p.neglect();
            ui.horizontal(|ui| {
                ui.label(tr(language, "patients-neglect"));
                neglect_choice(ui, &mut neglect, language);
            });
            if neglect != p.neglect() {
                self.requests
                    .push(PatientsRequest::SetNeglect(pseudonym.clone(), neglect));
            }
            let mut language = p.language();
            ui.horizontal(|ui| {
                let label = ui.label(tr(self.language, "patients-language")).id;
                patient_language_choice(ui, "record language", &mut language, self.language)
                    .labelled_by(label);
            });
            if language != p.language() {
                self.requests
                    .push(PatientsRequest::SetLanguage(pseudonym.clone(), language));
            }
            egui::CollapsingHeader::new(tr(self.language, "patients-program"))
                .id_salt("therapy program")
                .default_open(true)
                .show(ui, |ui| {
                    self.program.language = self.language;
                    let actions = self.program.ui(ui, &pseudonym);
                    self.actions.extend(actions);
                });
            egui::CollapsingHeader::new(tr(self.language, "patients-new-assessment"))
                .id_salt("new assessment")
                .show(ui, |ui| self.assessment_ui(ui, &pseudonym));
            let Some((p, _)) = &self.page else {
                return chosen;
            };
            let in_use = self.in_use.as_deref() == Some(p.pseudonym.as_str());
            if in_use {
                ui.label(RichText::new(tr(self.language, "patients-in-use")).italics());
            } else if ui.button(tr(self.language, "patients-use")).clicked() {
                self.in_use = Some(p.pseudonym.clone());
                self.patient_for_sessions = Some(p.clone());
                chosen = Some(p.pseudonym.clone());
            }
        }
        ui.separator();
        egui::CollapsingHeader::new(tr(self.language, "patients-register-heading"))
            .id_salt("register patient")
            .show(ui, |ui| self.form_ui(ui));
        chosen
    }

    /// The search field and the matching patients (a click opens the page).
    fn list_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let label = ui.label(tr(self.language, "patients-search"));
            ui.text_edit_singleline(&mut self.search)
                .labelled_by(label.id);
        });
        // The list is read from the records after the frame, when the search text changed.
        if self.matches.0.as_deref() != Some(self.search.trim()) {
            if !self.requests.contains(&PatientsRequest::Search) {
                self.requests.push(PatientsRequest::Search);
            }
            ui.ctx().request_repaint();
        }
        if let (Some(_), list) = &self.matches {
            let list = list.clone();
            let none_match = tr(self.language, "patients-none-match");
            egui::ScrollArea::vertical()
                .id_salt("patient list")
                .max_height(120.0)
                .show(ui, |ui| {
                    if list.is_empty() {
                        ui.weak(none_match.as_str());
                    }
                    for p in &list {
                        let open = self.open.as_deref() == Some(p.as_str());
                        if ui.selectable_label(open, p).clicked() {
                            self.requests.push(PatientsRequest::Open(p.clone()));
                        }
                    }
                });
        }
    }

    /// Reads the patients matching the search text (a request of the list).
    fn search_records(&mut self) {
        let search = self.search.trim().to_owned();
        match self.records.as_ref().map(|r| r.search_patients(&search)) {
            Some(Ok(list)) => self.matches = (Some(search), list),
            Some(Err(e)) => self.error = Some(e.to_string()),
            None => {}
        }
    }

    fn assessment_ui(&mut self, ui: &mut Ui, pseudonym: &str) {
        let language = self.language;
        let f = &mut self.assessment;
        egui::Grid::new("assessment form")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label(tr(language, "patients-date"));
                ui.text_edit_singleline(&mut f.date).labelled_by(l.id);
                ui.end_row();
                ui.checkbox(&mut f.fugl_meyer.0, "Fugl-Meyer UE");
                ui.horizontal(|ui| {
                    ui.add(egui::DragValue::new(&mut f.fugl_meyer.1).prefix("sh-el-coord "));
                    ui.add(egui::DragValue::new(&mut f.fugl_meyer.2).prefix("wrist-hand "));
                    ui.add(egui::DragValue::new(&mut f.fugl_meyer.3).prefix("total "));
                });
                ui.end_row();
                ui.checkbox(&mut f.motor_power.0, "Motor Power");
                ui.add(egui::DragValue::new(&mut f.motor_power.1));
                ui.end_row();
                ui.checkbox(&mut f.fim.0, "FIM");
                ui.horizontal(|ui| {
                    ui.add(egui::DragValue::new(&mut f.fim.1).prefix("total "));
                    ui.add(egui::DragValue::new(&mut f.fim.2).prefix("motor "));
                });
                ui.end_row();
                ui.checkbox(&mut f.vas_pain.0, "VAS pain, mm");
                ui.add(egui::DragValue::new(&mut f.vas_pain.1));
                ui.end_row();
                ui.checkbox(&mut f.mmse.0, "MMSE");
                ui.add(egui::DragValue::new(&mut f.mmse.1));
                ui.end_row();
                ui.checkbox(&mut f.nine_hole_peg.0, "Nine-Hole Peg, s");
                ui.add(egui::DragValue::new(&mut f.nine_hole_peg.1));
                ui.end_row();
                let l = ui.label(tr(language, "patients-notes"));
                ui.text_edit_singleline(&mut f.notes).labelled_by(l.id);
                ui.end_row();
            });
        if ui
            .button(tr(language, "patients-save-assessment"))
            .clicked()
        {
            self.requests
                .push(PatientsRequest::SaveAssessment(pseudonym.to_owned()));
        }
        crate::ui::program_panel::outcome_label(ui, &self.assessment_outcome);
    }

    /// Stores the assessment form for `pseudonym` (what Save assessment does); a refusal names
    /// the field and stores nothing.
    pub fn save_assessment(&mut self, pseudonym: &str) {
        let Some(r) = self.records.as_mut() else {
            return;
        };
        let f = &self.assessment;
        self.assessment_outcome = Some(
            match r.add_assessment(pseudonym, f.date.trim(), &f.scales(), &f.notes) {
                Ok(_) => {
                    self.assessment = AssessmentForm::default();
                    self.open_page(pseudonym);
                    (true, tr(self.language, "patients-assessment-saved"))
                }
                Err(e) => (
                    false,
                    phrase(
                        self.language,
                        &Phrase::new("patients-not-saved").words("why", e.to_string()),
                    ),
                ),
            },
        );
    }

    fn form_ui(&mut self, ui: &mut Ui) {
        let language = self.language;
        let f = &mut self.form;
        egui::Grid::new("patient form")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label(tr(language, "patients-pseudonym"));
                ui.text_edit_singleline(&mut f.pseudonym).labelled_by(l.id);
                ui.end_row();
                ui.label(tr(language, "patients-affected-side"));
                egui::ComboBox::from_id_salt("side")
                    .selected_text(tr(language, &format!("side-{}", f.affected_side)))
                    .show_ui(ui, |ui| {
                        for s in ["left", "right"] {
                            let shown = tr(language, &format!("side-{s}"));
                            ui.selectable_value(&mut f.affected_side, s.to_owned(), shown);
                        }
                    });
                ui.end_row();
                ui.label(tr(language, "patients-neglected-side"));
                ui.horizontal(|ui| neglect_choice(ui, &mut f.neglect_side, language));
                ui.end_row();
                let label = ui.label(tr(language, "patients-language-short"));
                patient_language_choice(ui, "register language", &mut f.language, language)
                    .labelled_by(label.id);
                ui.end_row();
                for (label, v) in [
                    ("patients-upper-arm", &mut f.upper_arm_m),
                    ("patients-forearm", &mut f.forearm_m),
                    ("patients-hand", &mut f.hand_m),
                ] {
                    let l = ui.label(tr(language, label));
                    ui.add(egui::DragValue::new(v).speed(0.005).max_decimals(3))
                        .labelled_by(l.id);
                    ui.end_row();
                }
                for (label, text) in [
                    ("patients-stroke-date", &mut f.stroke_date),
                    ("patients-admission-date", &mut f.admission_date),
                    ("patients-study-group", &mut f.study_group),
                ] {
                    let l = ui.label(tr(language, label));
                    ui.text_edit_singleline(text).labelled_by(l.id);
                    ui.end_row();
                }
            });
        if ui.button(tr(language, "patients-register")).clicked() {
            self.requests.push(PatientsRequest::Register);
        }
        crate::ui::program_panel::outcome_label(ui, &self.outcome);
    }

    /// What the program asked for since the last call (starts, teaching marks).
    pub fn take_actions(&mut self) -> Vec<crate::ui::program_panel::ProgramAction> {
        std::mem::take(&mut self.actions)
    }

    /// A session started for `pseudonym` (recorded in the records if the patient is registered).
    pub fn session_started(
        &mut self,
        pseudonym: &str,
        prescription_id: Option<i64>,
        exercise: &rehab_games::exercise::Exercise,
        recording: Option<&str>,
    ) {
        if let Some(r) = self.records.as_mut() {
            self.program
                .session_started(r, pseudonym, prescription_id, exercise, recording);
        }
    }

    /// An event of the running game.
    pub fn on_event(&mut self, e: &rehab_games::event::GameEvent) {
        self.program.on_event(e);
    }

    /// The running session ended (see [`crate::ui::program_panel::ProgramPanel::session_ended`]).
    pub fn session_ended(&mut self, elapsed: f64, stopped: bool, failure: Option<String>) {
        if let Some(r) = self.records.as_mut() {
            self.program.session_ended(r, elapsed, stopped, failure);
        }
        if let Some(p) = self.open.clone() {
            self.open_page(&p);
        }
    }

    /// A session's recording `local` was archived on the ward: its copy and SHA-256 go into the
    /// records (a session of no registered patient has no row: nothing to do). An error line for
    /// the console when the records refuse it.
    pub fn recording_archived(
        &mut self,
        local: &str,
        archived: &str,
        sha256: &str,
    ) -> Option<String> {
        use crate::clinic::records::RecordError;
        let r = self.records.as_mut()?;
        match r.set_session_archive(local, archived, sha256) {
            Ok(()) | Err(RecordError::NotFound { .. }) => None,
            Err(e) => Some(format!("the archive of {local} is not in the records: {e}")),
        }
    }

    /// The record of the patient the sessions are for (their neglected side, their limb
    /// lengths), once after they were chosen ("Use for sessions", a start from their program) or
    /// their neglected side changed on their page.
    pub fn take_patient_for_sessions(&mut self) -> Option<Patient> {
        self.patient_for_sessions.take()
    }

    /// `pseudonym`'s record, if they are registered (and the records can be read).
    pub fn registered(&self, pseudonym: &str) -> Option<Patient> {
        self.records.as_ref()?.patient(pseudonym).ok()
    }

    /// The sessions are now for `pseudonym` (a start from their program): their record comes
    /// with them when their page is the one open.
    pub fn sessions_for(&mut self, pseudonym: &str) {
        if let Some((p, _)) = &self.page
            && p.pseudonym == pseudonym
        {
            self.patient_for_sessions = Some(p.clone());
        }
    }

    /// Stores a patient's neglected side (the page's choice) and reopens their page.
    fn set_neglect(&mut self, pseudonym: &str, side: Option<Side>) {
        let Some(r) = self.records.as_mut() else {
            return;
        };
        let stored = r.set_neglect_side(pseudonym, side);
        self.record_changed(pseudonym, stored, "neglected side");
    }

    fn set_language(&mut self, pseudonym: &str, language: Option<Language>) {
        let Some(r) = self.records.as_mut() else {
            return;
        };
        let stored = r.set_language(pseudonym, language);
        self.record_changed(pseudonym, stored, "language");
    }

    /// After a field of `pseudonym`'s record was written: the page again, and the sessions'
    /// patient with it when it is the one in use; or why `what` was not stored.
    fn record_changed(
        &mut self,
        pseudonym: &str,
        stored: Result<(), crate::clinic::records::RecordError>,
        what: &str,
    ) {
        match stored {
            Ok(()) => {
                self.open_page(pseudonym);
                if self.in_use.as_deref() == Some(pseudonym)
                    && let Some((p, _)) = &self.page
                {
                    self.patient_for_sessions = Some(p.clone());
                }
            }
            Err(e) => self.error = Some(format!("{what} not stored: {e}")),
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
                let registered =
                    Phrase::new("patients-registered").words("patient", &patient.pseudonym);
                let line = phrase(self.language, &registered);
                self.form = PatientForm::default();
                self.open_page(&patient.pseudonym);
                (true, line)
            }
            Err(e) => (
                false,
                phrase(
                    self.language,
                    &Phrase::new("patients-not-registered").words("why", e.to_string()),
                ),
            ),
        });
    }
}

/// The patient's language: the console's (none in the record) or one of the app's.
pub(crate) fn patient_language_choice(
    ui: &mut Ui,
    id_salt: &str,
    language: &mut Option<Language>,
    console: Language,
) -> egui::Response {
    let consoles = tr(console, "patients-the-consoles");
    egui::ComboBox::from_id_salt(id_salt)
        .selected_text(language.map_or(consoles.clone(), |l| l.native_name().to_owned()))
        .show_ui(ui, |ui| {
            ui.selectable_value(language, None, consoles);
            for l in Language::ALL {
                ui.selectable_value(language, Some(l), l.native_name());
            }
        })
        .response
}

/// None / left / right as radio buttons (the neglected side; also the console's sound panel).
pub(crate) fn neglect_choice(ui: &mut Ui, side: &mut Option<Side>, language: Language) {
    ui.radio_value(side, None, tr(language, "side-none"));
    ui.radio_value(side, Some(Side::Left), tr(language, "side-left"));
    ui.radio_value(side, Some(Side::Right), tr(language, "side-right"));
}
