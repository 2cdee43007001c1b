//! The patient's therapy program on the patient page: diagnostics (measure range and strength),
//! taught paths (teach by showing, replay passively), prescriptions (a session plan of games and
//! exercises, started from here), the sessions run with their adherence, and the progress report.
//! The panel also keeps the records of a session while it runs: it hears the game's events (via
//! points, cycles, measurements) and writes the session's outcome, and a diagnostic session's
//! measurements, when it ends.

mod records_io;

use crate::clinic::records::therapy::{Prescription, SessionRecord, SessionStatus, TaughtPath};
use crate::clinic::records::{Diagnostic, Records};
use crate::clinic::session_log::SessionLog;
use crate::ui::tr;
use egui::{Color32, RichText, Ui};
use rehab_games::activity::Activity;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;
use rehab_games::language::{Language, Phrase, phrase};
use rehab_games::plan::SessionPlan;
use rehab_games::therapy::{DiagnosticsConfig, PathExerciseConfig, PathMode, TeachConfig};
use std::path::{Path, PathBuf};

/// What the therapist asked of the app from the program.
#[derive(Debug, Clone, PartialEq)]
pub enum ProgramAction {
    /// Start this exercise for the patient (from a prescription, if given).
    Start {
        /// The exercise (a plan for a prescription).
        exercise: Box<Exercise>,
        /// The patient.
        patient: String,
        /// The prescription it was started from.
        prescription_id: Option<i64>,
    },
    /// Teaching: mark a via point where the limb is.
    MarkViaPoint,
    /// Teaching: the path is complete.
    FinishTeaching,
}

impl ProgramAction {
    /// Start `exercise` for `patient` (from the prescription `prescription_id`, if any).
    fn start(exercise: Exercise, patient: &str, prescription_id: Option<i64>) -> Self {
        Self::Start {
            exercise: Box::new(exercise),
            patient: patient.to_owned(),
            prescription_id,
        }
    }
}

/// A path being taught.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Teaching {
    /// Points marked so far, m.
    pub points: Vec<[f64; 3]>,
    /// Whether the therapist finished.
    pub finished: bool,
    /// The name to save it under.
    pub name: String,
    /// The last refusal ("via point too close", …).
    pub refusal: Option<String>,
}

/// The new-prescription form.
#[derive(Debug, Clone, PartialEq)]
pub struct PrescriptionForm {
    /// Name.
    pub name: String,
    /// Sessions per week.
    pub sessions_per_week: u32,
    /// First day.
    pub start_date: String,
    /// Last day (empty: open).
    pub end_date: String,
    /// Cycles per session.
    pub cycles: u32,
    /// Exercise time per cycle, s.
    pub exercise_time: f64,
    /// Rest per cycle, s.
    pub rest_time: f64,
    /// Repetitions per cycle (0: each exercise's own).
    pub repetitions_per_cycle: u32,
    /// The exercises chosen, in the order they were ticked (names as listed).
    pub chosen: Vec<String>,
}

impl Default for PrescriptionForm {
    fn default() -> Self {
        Self {
            name: "upper limb".into(),
            sessions_per_week: 10,
            start_date: rehab_device::timekeeping::rfc3339_now()[..10].to_owned(),
            end_date: String::new(),
            cycles: 5,
            exercise_time: 180.0,
            rest_time: 60.0,
            repetitions_per_cycle: 0,
            chosen: Vec::new(),
        }
    }
}

/// The report form.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportForm {
    /// First day.
    pub from: String,
    /// Last day.
    pub to: String,
    /// Hide the study group.
    pub blinded: bool,
}

/// The session being recorded for the records.
#[derive(Debug, Clone, PartialEq)]
struct OpenSession {
    key: crate::clinic::records::SessionKey,
    pseudonym: String,
    log: SessionLog,
}

/// The program section of the patient page.
#[derive(Debug)]
pub struct ProgramPanel {
    /// Exercises a prescription can contain (the presets), by name.
    pub presets: Vec<(String, Exercise)>,
    /// Where reports are written (`reports/` in the data directory).
    pub reports_dir: PathBuf,
    paths: Vec<TaughtPath>,
    prescriptions: Vec<Prescription>,
    sessions: Vec<SessionRecord>,
    adherence: Option<Phrase>,
    /// The console's language, which the panel speaks (set by the patient page each frame).
    pub language: Language,
    /// The path being taught, if any.
    pub teaching: Option<Teaching>,
    /// The new-prescription form.
    pub form: PrescriptionForm,
    /// The report form.
    pub report: ReportForm,
    /// The last outcome: (ok, line).
    pub outcome: Option<(bool, String)>,
    open_session: Option<OpenSession>,
    loaded_for: Option<String>,
    /// The last report written (its PDF).
    pub last_report: Option<PathBuf>,
    requests: Vec<ProgramRequest>,
}

impl Default for ProgramPanel {
    fn default() -> Self {
        let today = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
        Self {
            presets: Vec::new(),
            reports_dir: crate::clinic::default_data_dir().join("reports"),
            paths: Vec::new(),
            prescriptions: Vec::new(),
            sessions: Vec::new(),
            adherence: None,
            language: Language::English,
            teaching: None,
            form: PrescriptionForm::default(),
            report: ReportForm {
                from: today.clone(),
                to: today,
                blinded: false,
            },
            outcome: None,
            open_session: None,
            loaded_for: None,
            last_report: None,
            requests: Vec::new(),
        }
    }
}

/// What a button of the program asked of the records or the desktop, done after the frame's
/// drawing ([`ProgramPanel::apply_requests`]).
#[derive(Debug, Clone, PartialEq)]
enum ProgramRequest {
    /// Save the taught path under its typed name.
    SaveTaughtPath,
    /// End this prescription.
    EndPrescription(i64),
    /// Store the form's prescription.
    Prescribe,
    /// Write the period report.
    WriteReport,
    /// Open this report in the desktop's viewer.
    OpenReport(PathBuf),
}

/// One prescription as the program lists it.
fn prescription_line(p: &Prescription, language: Language) -> String {
    let plan = &p.plan;
    let name = if p.active {
        p.name.clone()
    } else {
        format!("{} ({})", p.name, tr(language, "program-ended"))
    };
    let line = match &p.end_date {
        Some(to) => Phrase::new("program-prescription-until").words("to", language.date(to)),
        None => Phrase::new("program-prescription"),
    }
    .words("name", name)
    .count("cycles", plan.cycles)
    .number("exercise", plan.exercise_time, 0)
    .number("rest", plan.rest_time, 0)
    .words(
        "exercises",
        plan.exercises
            .iter()
            .map(Activity::name)
            .collect::<Vec<_>>()
            .join(", "),
    )
    .count("per-week", p.sessions_per_week)
    .words("from", language.date(&p.start_date));
    phrase(language, &line)
}

/// The last action's outcome as a line, green when it succeeded, red when refused (also the
/// patient page's forms).
pub(crate) fn outcome_label(ui: &mut Ui, outcome: &Option<(bool, String)>) {
    if let Some((ok, line)) = outcome {
        let colour = if *ok {
            Color32::from_rgb(40, 140, 60)
        } else {
            Color32::from_rgb(200, 40, 40)
        };
        ui.colored_label(colour, line);
    }
}

impl ProgramPanel {
    /// Reads the patient's paths, prescriptions and sessions.
    pub fn reload(&mut self, records: &Records, pseudonym: &str) {
        self.loaded_for = Some(pseudonym.to_owned());
        let result = (|| {
            self.paths = records.taught_paths(pseudonym)?;
            self.prescriptions = records.prescriptions(pseudonym)?;
            self.sessions = records.sessions(pseudonym, None, None)?;
            let to = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
            let from = records.days_before(&to, 27)?;
            let a = records.adherence(pseudonym, &from, &to)?;
            let adherence = match a.ratio() {
                Some(r) => Phrase::new("program-adherence-ratio").number("percent", r * 100.0, 0),
                None => Phrase::new("program-adherence"),
            };
            self.adherence = Some(
                adherence
                    .count("completed", a.completed)
                    .number("planned", a.planned, 0)
                    .number("minutes", a.active_minutes, 0),
            );
            Ok::<_, crate::clinic::records::RecordError>(())
        })();
        if let Err(e) = result {
            self.outcome = Some((false, e.to_string()));
        }
    }

    /// How many sessions the records hold for `pseudonym`, if that is the open patient (`None`
    /// otherwise: unknown here).
    pub fn sessions_count(&self, pseudonym: &str) -> Option<usize> {
        self.loaded_for
            .as_deref()
            .filter(|p| *p == pseudonym)
            .map(|_| self.sessions.len())
    }

    /// The exercises a prescription can choose from: the presets (not plans, teaching or
    /// diagnostics) and the patient's taught paths (replayed as prescribed: first repetition
    /// passive, then active-assisted).
    pub fn choices(&self) -> Vec<(String, Exercise)> {
        let mut out: Vec<(String, Exercise)> = self
            .presets
            .iter()
            .filter(|(_, e)| {
                !matches!(
                    e,
                    Exercise::Plan(_)
                        | Exercise::Teach(_)
                        | Exercise::Activity(Activity::Diagnostics(_))
                )
            })
            .cloned()
            .collect();
        for p in &self.paths {
            out.push((
                format!("path: {}", p.name),
                path_exercise(p, PathMode::ActiveAssisted),
            ));
        }
        out
    }

    /// Draws the program of `pseudonym`; returns what to start. Draws only: what the therapist
    /// asks of the records (save, end, prescribe, write, open) is queued and done by
    /// [`Self::apply_requests`] after the frame's drawing.
    pub fn ui(&mut self, ui: &mut Ui, pseudonym: &str) -> Vec<ProgramAction> {
        let mut actions = Vec::new();
        let start =
            |exercise, prescription_id| ProgramAction::start(exercise, pseudonym, prescription_id);
        let language = self.language;
        let say = |p: Phrase| phrase(language, &p);
        ui.label(RichText::new(tr(language, "program-diagnostics")).strong());
        if ui.button(tr(language, "program-measure")).clicked() {
            let exercise = self
                .presets
                .iter()
                .find_map(|(_, e)| {
                    matches!(e, Exercise::Activity(Activity::Diagnostics(_))).then(|| e.clone())
                })
                .unwrap_or_else(|| {
                    Exercise::Activity(Activity::Diagnostics(DiagnosticsConfig::default()))
                });
            actions.push(start(exercise, None));
        }
        ui.label(RichText::new(tr(language, "program-taught-paths")).strong());
        for p in &self.paths {
            ui.horizontal(|ui| {
                ui.label(say(Phrase::new("program-path-line")
                    .words("name", &p.name)
                    .count("points", p.points.len())));
                let replay = Phrase::new("program-replay-passively").words("name", &p.name);
                if ui.button(say(replay)).clicked() {
                    actions.push(start(path_exercise(p, PathMode::Passive), None));
                }
            });
        }
        self.teaching_ui(ui, pseudonym, &mut actions);
        self.prescriptions_ui(ui, pseudonym, &mut actions);
        self.sessions_ui(ui);
        self.report_ui(ui);
        outcome_label(ui, &self.outcome);
        actions
    }

    /// Does what the last frame's buttons asked of the records and the desktop.
    pub fn apply_requests(&mut self, records: &mut Records, pseudonym: &str) {
        for request in std::mem::take(&mut self.requests) {
            match request {
                ProgramRequest::SaveTaughtPath => self.save_taught_path(records, pseudonym),
                ProgramRequest::EndPrescription(id) => {
                    if let Err(e) = records.deactivate_prescription(id) {
                        self.outcome = Some((false, e.to_string()));
                    }
                    self.reload(records, pseudonym);
                }
                ProgramRequest::Prescribe => self.prescribe(records, pseudonym),
                ProgramRequest::WriteReport => self.write_report(records, pseudonym),
                ProgramRequest::OpenReport(pdf) => self.open_report(&pdf),
            }
        }
    }

    /// Teaching a path: start it, mark via points, finish, name and save it.
    fn teaching_ui(&mut self, ui: &mut Ui, pseudonym: &str, actions: &mut Vec<ProgramAction>) {
        let language = self.language;
        let word = |id: &str| tr(language, id);
        match &mut self.teaching {
            None => {
                if ui.button(word("program-teach-new")).clicked() {
                    self.teaching = Some(Teaching::default());
                    actions.push(ProgramAction::start(
                        Exercise::Teach(TeachConfig::default()),
                        pseudonym,
                        None,
                    ));
                }
            }
            Some(t) if !t.finished => {
                let teaching = Phrase::new("program-teaching").count("marked", t.points.len());
                ui.label(phrase(language, &teaching));
                ui.horizontal(|ui| {
                    if ui.button(word("program-mark-via-point")).clicked() {
                        actions.push(ProgramAction::MarkViaPoint);
                    }
                    if ui.button(word("program-finish-teaching")).clicked() {
                        actions.push(ProgramAction::FinishTeaching);
                    }
                    if ui.button(word("program-cancel-teaching")).clicked() {
                        self.teaching = None;
                    }
                });
                if let Some(t) = &self.teaching
                    && let Some(r) = &t.refusal
                {
                    ui.colored_label(Color32::from_rgb(200, 40, 40), r);
                }
            }
            Some(t) => {
                let taught = Phrase::new("program-path-taught").count("points", t.points.len());
                ui.label(phrase(language, &taught));
                ui.horizontal(|ui| {
                    let l = ui.label(word("program-path-name"));
                    ui.text_edit_singleline(&mut t.name).labelled_by(l.id);
                });
                if ui.button(word("program-save-path")).clicked() {
                    self.requests.push(ProgramRequest::SaveTaughtPath);
                }
            }
        }
    }

    /// The prescriptions, each startable and endable, and the new-prescription form.
    fn prescriptions_ui(&mut self, ui: &mut Ui, pseudonym: &str, actions: &mut Vec<ProgramAction>) {
        let language = self.language;
        ui.label(RichText::new(tr(language, "program-prescriptions")).strong());
        if self.prescriptions.is_empty() {
            ui.weak(tr(language, "program-no-prescriptions"));
        }
        for p in &self.prescriptions {
            ui.horizontal(|ui| {
                ui.label(prescription_line(p, language));
                if p.active {
                    let start = Phrase::new("program-start").words("name", &p.name);
                    if ui.button(phrase(language, &start)).clicked() {
                        actions.push(ProgramAction::start(
                            Exercise::Plan(p.plan.clone()),
                            pseudonym,
                            Some(p.id),
                        ));
                    }
                    if ui.button(tr(language, "program-end")).clicked() {
                        self.requests.push(ProgramRequest::EndPrescription(p.id));
                    }
                }
            });
        }
        egui::CollapsingHeader::new(tr(language, "program-new-prescription"))
            .id_salt("new prescription")
            .show(ui, |ui| self.prescription_ui(ui));
    }

    /// The last ten sessions and the adherence.
    fn sessions_ui(&self, ui: &mut Ui) {
        let language = self.language;
        ui.label(RichText::new(tr(language, "program-sessions")).strong());
        if let Some(a) = &self.adherence {
            ui.label(phrase(language, a));
        }
        for s in self.sessions.iter().rev().take(10) {
            let status = match s.status {
                SessionStatus::Running => tr(language, "program-running"),
                SessionStatus::Completed => tr(language, "program-completed"),
                SessionStatus::Stopped => tr(language, "program-stopped-early"),
                SessionStatus::Failed => {
                    let why = s
                        .failure
                        .clone()
                        .unwrap_or_else(|| tr(language, "program-no-reason"));
                    phrase(language, &Phrase::new("program-failed").words("why", why))
                }
            };
            let started = s.started.get(..16).unwrap_or(&s.started).replace('T', " ");
            let line = Phrase::new("program-session-line")
                .words("started", language.date(&started))
                .words("game", &s.game)
                .words("status", status)
                .number("minutes", s.active_seconds / 60.0, 1)
                .count("done", s.cycles_done)
                .count("planned", s.cycles_planned);
            ui.label(phrase(language, &line));
        }
    }

    /// The period report's form: write it, open the last one.
    fn report_ui(&mut self, ui: &mut Ui) {
        let language = self.language;
        ui.label(RichText::new(tr(language, "program-report")).strong());
        ui.horizontal(|ui| {
            let l = ui.label(tr(language, "program-from"));
            ui.text_edit_singleline(&mut self.report.from)
                .labelled_by(l.id);
        });
        ui.horizontal(|ui| {
            let l = ui.label(tr(language, "program-to"));
            ui.text_edit_singleline(&mut self.report.to)
                .labelled_by(l.id);
        });
        ui.checkbox(&mut self.report.blinded, tr(language, "program-blinded"));
        ui.horizontal(|ui| {
            if ui.button(tr(language, "program-write-report")).clicked() {
                self.requests.push(ProgramRequest::WriteReport);
            }
            if let Some(pdf) = self.last_report.clone()
                && ui.button(tr(language, "program-open-report")).clicked()
            {
                self.requests.push(ProgramRequest::OpenReport(pdf));
            }
        });
    }

    fn prescription_ui(&mut self, ui: &mut Ui) {
        let choices = self.choices();
        let language = self.language;
        let word = |id: &str| tr(language, id);
        let f = &mut self.form;
        egui::Grid::new("prescription form")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label(word("program-name"));
                ui.text_edit_singleline(&mut f.name).labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-sessions-per-week"));
                ui.add(egui::DragValue::new(&mut f.sessions_per_week))
                    .labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-first-day"));
                ui.text_edit_singleline(&mut f.start_date).labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-last-day"));
                ui.text_edit_singleline(&mut f.end_date).labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-cycles"));
                ui.add(egui::DragValue::new(&mut f.cycles))
                    .labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-exercise-time"));
                ui.add(egui::DragValue::new(&mut f.exercise_time))
                    .labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-rest-time"));
                ui.add(egui::DragValue::new(&mut f.rest_time))
                    .labelled_by(l.id);
                ui.end_row();
                let l = ui.label(word("program-repetitions"));
                ui.add(egui::DragValue::new(&mut f.repetitions_per_cycle))
                    .labelled_by(l.id);
                ui.end_row();
            });
        ui.label(word("program-exercises-ticked"));
        for (name, _) in &choices {
            let mut on = f.chosen.contains(name);
            let position = f.chosen.iter().position(|c| c == name);
            let label = match position {
                Some(i) => format!("{} ({})", name, i + 1),
                None => name.clone(),
            };
            if ui.checkbox(&mut on, label).changed() {
                if on {
                    f.chosen.push(name.clone());
                } else {
                    f.chosen.retain(|c| c != name);
                }
            }
        }
        if ui.button(word("program-prescribe")).clicked() {
            self.requests.push(ProgramRequest::Prescribe);
        }
    }
}

/// A taught path as a path exercise: passive throughout, or first passive then `later`.
fn path_exercise(path: &TaughtPath, later: PathMode) -> Exercise {
    Exercise::Activity(Activity::Path(PathExerciseConfig {
        name: path.name.chars().take(64).collect(),
        via_points: path.points.clone(),
        first_repetition: PathMode::Passive,
        mode: later,
        ..PathExerciseConfig::default()
    }))
}
