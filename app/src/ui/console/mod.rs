//! The therapist console: choose the exercise and edit its parameters with live validation (a
//! value out of bounds is shown in red with its bound and the exercise cannot be started), the
//! virtual patient, start / pause / stop / emergency stop / reset, the device's safety state and
//! loop statistics, live plots, the event log, and saving what was set as a TOML preset.
//!
//! The panel is pure UI: [`ConsolePanel::ui`] returns [`ConsoleAction`]s and the app carries them
//! out, so the console is tested without a window or a device (`tests/console_ui.rs`).

mod device;
mod parameter_form;
mod plots;
pub mod preset_library;
mod presets;
mod screen;
mod sound;

pub use presets::save_preset;
pub use screen::PatientViewStyle;
pub use sound::SoundPanel;

use crate::live::haptic::PlotPoint;
use crate::ui::tr;
use egui::{Color32, RichText, Ui};
use rehab_device::control_loop::SafetyState;
use rehab_device::patient::PatientPreset;
use rehab_device::profile::{DeviceProfile, default_profile_dir};
use rehab_games::activity::Activity;
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;
use rehab_games::language::{Language, Phrase, phrase};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// Seconds of history in the plots.
pub const PLOT_SECONDS: f64 = 10.0;
/// Lines kept in the event log.
const LOG_LINES: usize = 200;

/// What the therapist asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum ConsoleAction {
    /// Start this exercise.
    Start(Box<Exercise>),
    /// Pause (true) or resume.
    Pause(bool),
    /// End the exercise.
    Stop,
    /// Emergency stop of the device.
    EmergencyStop,
    /// Clear a latched stop and arm again.
    Reset,
    /// Let the virtual patient play (true) or the mouse be the hand (false).
    AutoPlay(bool),
    /// Start this exercise for a patient (the patient's sessions are recorded for them), from a
    /// prescription if given.
    StartFor {
        /// The exercise.
        exercise: Box<Exercise>,
        /// The patient's pseudonym.
        patient: String,
        /// The prescription.
        prescription_id: Option<i64>,
    },
    /// Teaching: mark a via point.
    MarkViaPoint,
    /// Teaching: finish the path.
    FinishTeaching,
    /// Save the exercise as a TOML preset.
    SavePreset(PathBuf, Box<Exercise>),
    /// Record the sessions for this patient (pseudonymous id).
    SelectPatient(String),
    /// Restart the embedded device with this profile and virtual patient.
    RestartDevice {
        /// Profile name.
        profile: String,
        /// Patient preset.
        patient: String,
    },
}

/// The device's state as the console shows it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DeviceView {
    /// Device id.
    pub id: String,
    /// Profile name.
    pub profile: String,
    /// Safety state; `None` until the device's first status.
    pub state: Option<SafetyState>,
    /// Its cause.
    pub cause: String,
    /// Loop statistics line.
    pub stats: String,
    /// Haptic thread statistics line.
    pub haptic: String,
    /// Whether the device is embedded (simulated by this app).
    pub embedded: bool,
    /// Seconds since the last state sample (device gone when large).
    pub state_age: f64,
    /// The endpoint off loopback the device listens on without TLS, if it does.
    pub insecure_listen: Option<String>,
    /// How the patient's arm is reconstructed (empty: it is not, on this device).
    pub arm: String,
}

/// The console's state.
#[derive(Debug)]
pub struct ConsolePanel {
    presets: Vec<(String, Exercise)>,
    selected: usize,
    /// The exercise being edited, as JSON (the editor walks it).
    working: serde_json::Value,
    /// Why it cannot start: (field, message).
    invalid: Option<(String, String)>,
    patient: String,
    profile: String,
    auto_play: bool,
    paused: bool,
    running: bool,
    /// The therapist's presets in the data directory.
    library: presets::PresetLibrary,
    /// The device's state (set by the app every frame).
    pub device: DeviceView,
    /// Plot history (fed by the app).
    pub plot: VecDeque<PlotPoint>,
    /// The plots are smoothed for reading ([`plots::DISPLAY_FILTER_HZ`]).
    pub plot_smoothed: bool,
    /// The traces held by "Freeze" (`None`: live).
    pub plot_frozen: Option<VecDeque<PlotPoint>>,
    log: VecDeque<String>,
    /// The patient records.
    pub patients: crate::ui::patients_panel::PatientsPanel,
    /// The connected device's profile: only the presets whose axes it has are offered.
    device_profile: Option<DeviceProfile>,
    /// Preset files that do not load: (file, why), listed in the chooser, never dropped.
    broken: Vec<(PathBuf, String)>,
    /// Sound and the patient's neglected side.
    pub sound: SoundPanel,
    /// The limb lengths of the patient the sessions are for (their record), for the arm.
    pub patient_limbs: Option<rehab_games::body::LimbLengths>,
    /// How the patient's screen shows its words (text size, high contrast).
    pub view_style: PatientViewStyle,
    /// What the last difficulty preset set.
    difficulty_note: Option<String>,
    /// The console's own language (the therapist's; the patient's is in [`Self::view_style`]).
    pub language: Language,
}

impl ConsolePanel {
    /// The name of the preset selected (the file stem), if any.
    pub fn selected_preset_name(&self) -> Option<&str> {
        self.presets
            .get(self.selected)
            .map(|(name, _)| name.as_str())
    }

    /// A console with the presets found in `dir` (TOML exercises), the first one selected.
    pub fn new(dir: &Path, profile: &str, patient: &str) -> Self {
        let (mut presets, broken) = presets::load_presets(dir);
        if presets.is_empty() {
            presets.push((
                "clock".into(),
                Exercise::Activity(Activity::Clock(rehab_games::clock::ClockConfig::default())),
            ));
        }
        let working = serde_json::to_value(&presets[0].1).unwrap_or_default();
        let data_dir = crate::clinic::default_data_dir();
        let mut console = Self {
            presets,
            selected: 0,
            working,
            invalid: None,
            patient: patient.to_owned(),
            profile: profile.to_owned(),
            auto_play: true,
            paused: false,
            running: false,
            library: presets::PresetLibrary {
                shipped: dir.to_owned(),
                data_dir,
                ..presets::PresetLibrary::default()
            },
            device: DeviceView::default(),
            plot: VecDeque::new(),
            plot_smoothed: true,
            plot_frozen: None,
            log: VecDeque::new(),
            patients: crate::ui::patients_panel::PatientsPanel::default(),
            device_profile: None,
            broken: Vec::new(),
            sound: SoundPanel::default(),
            patient_limbs: None,
            view_style: PatientViewStyle::default(),
            difficulty_note: None,
            language: Language::English,
        };
        console.add_broken(broken);
        console.patients.program.presets = console.presets.clone();
        console.revalidate();
        console
    }

    /// Sets one top-level parameter (as the editor would) and revalidates.
    pub fn set_parameter(&mut self, field: &str, value: serde_json::Value) {
        if let Some(map) = self.working.as_object_mut() {
            map.insert(field.to_owned(), value);
        }
        self.revalidate();
    }

    /// The exercise as edited, if valid.
    pub fn exercise(&self) -> Result<Exercise, (String, String)> {
        if let Some(e) = &self.invalid {
            return Err(e.clone());
        }
        serde_json::from_value(self.working.clone()).map_err(|e| ("exercise".into(), e.to_string()))
    }

    /// Whether a game runs.
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// Shows the game paused (`true`) or playing, as a pause from elsewhere (the ward) left it.
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused && self.running;
    }

    /// Whether a game runs (set by the app).
    pub fn set_running(&mut self, running: bool) {
        self.running = running;
        if !running {
            self.paused = false;
        }
    }

    /// Adds a line to the event log.
    pub fn log(&mut self, line: String) {
        if self.log.len() >= LOG_LINES {
            self.log.pop_front();
        }
        self.log.push_back(line);
    }

    /// The parameters of the exercise being edited (a form by group, or a plan's table as it
    /// is); whether one changed.
    fn parameters_area(&mut self, ui: &mut Ui, kind: Option<GameKind>) -> bool {
        let invalid_field = self.invalid.as_ref().map(|(f, _)| f.clone());
        let running = self.running;
        let language = self.language;
        let mut changed = false;

        egui::ScrollArea::vertical()
            .id_salt("parameters")
            .max_height(320.0)
            .show(ui, |ui| match kind {
                Some(kind) if kind != GameKind::Plan => {
                    changed |= parameter_form::parameter_form(
                        ui,
                        kind,
                        &mut self.working,
                        invalid_field.as_deref(),
                        running,
                        language,
                    );
                }
                // A plan holds other exercises: its table as it is.
                _ => {
                    egui::Grid::new("parameters grid")
                        .num_columns(2)
                        .striped(true)
                        .show(ui, |ui| {
                            if let Some(map) = self.working.as_object_mut() {
                                changed |= crate::ui::json_editor::edit_object(
                                    ui,
                                    map,
                                    invalid_field.as_deref(),
                                    "",
                                );
                            }
                        });
                }
            });
        changed
    }

    /// The game of the exercise being edited.
    fn working_kind(&self) -> Option<GameKind> {
        self.working
            .get("game")
            .and_then(serde_json::Value::as_str)
            .and_then(GameKind::from_name)
    }

    fn revalidate(&mut self) {
        let kind = self.working_kind();
        self.invalid = match serde_json::from_value::<Exercise>(self.working.clone()) {
            Err(e) => Some(("exercise".into(), e.to_string())),
            Ok(ex) => ex.validate().err().map(|e| {
                let message = kind
                    .and_then(|k| clinical_refusal(k, e.field, &e.value, self.language))
                    .unwrap_or_else(|| format!("{} = {}: {}", e.field, e.value, e.message));
                (e.field.to_owned(), message)
            }),
        };
    }

    /// Easy / medium / hard for `kind` (when it has them): each sets several parameters at once,
    /// and the console says which. Returns whether it changed the exercise.
    fn difficulty_row(&mut self, ui: &mut Ui, kind: GameKind) -> bool {
        use rehab_games::parameters::{
            Difficulty, apply_difficulty, difficulty, difficulty_text_in,
        };
        if difficulty(kind, Difficulty::Medium).is_empty() {
            return false;
        }
        let mut changed = false;
        let language = self.language;
        ui.horizontal(|ui| {
            ui.label(tr(language, "exercise-difficulty"));
            for level in Difficulty::ALL {
                if ui
                    .add_enabled(
                        !self.running,
                        egui::Button::new(tr(language, level.message_id())),
                    )
                    .on_hover_text(difficulty_text_in(language, kind, level))
                    .clicked()
                {
                    self.difficulty_note = match apply_difficulty(&mut self.working, kind, level) {
                        Ok(_) => Some(phrase(
                            language,
                            &Phrase::new("difficulty-sets")
                                .message("level", level.message_id())
                                .words("what", difficulty_text_in(language, kind, level)),
                        )),
                        Err(e) => Some(e),
                    };
                    changed = true;
                }
            }
        });
        if let Some(note) = &self.difficulty_note {
            ui.label(RichText::new(note).weak());
        }
        changed
    }

    /// Does what the last frame asked of the records (the patient page and its program): call it
    /// after [`Self::ui`].
    pub fn apply_requests(&mut self) {
        self.patients.apply_requests();
        // The patient's record carries their neglected side, limb lengths and language into the
        // sessions.
        if let Some(p) = self.patients.take_patient_for_sessions() {
            self.sound.neglect = p.neglect();
            self.patient_limbs = Some(p.limbs());
            // Their screen and the assistant's voice in their language (the console's if the
            // record names none).
            self.view_style.language = p.language().unwrap_or(self.language);
            self.set_session_patient(Some(p.pseudonym.clone()));
        }
    }

    /// Draws the console; returns what the therapist did.
    pub fn ui(&mut self, ui: &mut Ui) -> Vec<ConsoleAction> {
        let mut actions = Vec::new();
        let language = self.language;
        ui.horizontal(|ui| {
            ui.heading(tr(language, "console-title"));
            let label = ui.label(tr(language, "console-language")).id;
            let before = self.language;
            crate::ui::language_choice(ui, "console language", &mut self.language)
                .labelled_by(label);
            if self.language != before {
                // The refusal shown is in the console's language too.
                self.revalidate();
            }
        });
        self.device_section(ui, &mut actions);
        ui.separator();
        egui::CollapsingHeader::new(RichText::new(tr(language, "console-patients")).strong())
            .id_salt("patients")
            .default_open(false)
            .show(ui, |ui| {
                self.patients.language = language;
                if let Some(p) = self.patients.ui(ui) {
                    actions.push(ConsoleAction::SelectPatient(p));
                }
                for a in self.patients.take_actions() {
                    use crate::ui::program_panel::ProgramAction;
                    actions.push(match a {
                        ProgramAction::Start {
                            exercise,
                            patient,
                            prescription_id,
                        } => {
                            self.patients.sessions_for(&patient);
                            ConsoleAction::StartFor {
                                exercise,
                                patient,
                                prescription_id,
                            }
                        }
                        ProgramAction::MarkViaPoint => ConsoleAction::MarkViaPoint,
                        ProgramAction::FinishTeaching => ConsoleAction::FinishTeaching,
                    });
                }
            });
        egui::CollapsingHeader::new(RichText::new(tr(language, "console-sound")).strong())
            .id_salt("sound")
            .default_open(false)
            .show(ui, |ui| self.sound.ui(ui, language));
        egui::CollapsingHeader::new(RichText::new(tr(language, "console-patient-screen")).strong())
            .id_salt("patient screen")
            .default_open(false)
            .show(ui, |ui| self.view_style.ui(ui, language));
        ui.separator();
        self.exercise_section(ui, &mut actions);
        ui.separator();
        self.plots(ui);
        ui.separator();
        ui.label(RichText::new(tr(language, "console-events")).strong());
        egui::ScrollArea::vertical()
            .id_salt("event log")
            .max_height(140.0)
            .stick_to_bottom(true)
            .show(ui, |ui| {
                for line in &self.log {
                    ui.monospace(line);
                }
            });
        actions
    }

    fn exercise_section(&mut self, ui: &mut Ui, actions: &mut Vec<ConsoleAction>) {
        self.preset_chooser(ui);
        let kind = self.working_kind();
        let changed = kind.is_some_and(|k| self.difficulty_row(ui, k));
        if self.parameters_area(ui, kind) || changed {
            self.revalidate();
        }
        let language = self.language;
        if let Some((_, message)) = &self.invalid {
            ui.label(
                RichText::new(phrase(
                    language,
                    &Phrase::new("exercise-cannot-start").words("why", message.clone()),
                ))
                .color(Color32::from_rgb(200, 40, 40)),
            );
        }
        ui.horizontal(|ui| {
            let can_start = self.invalid.is_none();
            if ui
                .add_enabled(can_start, egui::Button::new(tr(language, "exercise-start")))
                .clicked()
                && let Ok(e) = self.exercise()
            {
                actions.push(ConsoleAction::Start(Box::new(e)));
            }
            let pause_label = if self.paused {
                "exercise-resume"
            } else {
                "exercise-pause"
            };
            if ui
                .add_enabled(self.running, egui::Button::new(tr(language, pause_label)))
                .clicked()
            {
                self.paused = !self.paused;
                actions.push(ConsoleAction::Pause(self.paused));
            }
            if ui
                .add_enabled(
                    self.running,
                    egui::Button::new(tr(language, "exercise-stop")),
                )
                .clicked()
            {
                actions.push(ConsoleAction::Stop);
            }
        });
        self.preset_library_ui(ui, actions);
    }
}

/// A refusal of `kind`'s `field` (its value as written) in the catalogue's words, where it is a
/// value out of the field's range.
fn clinical_refusal(
    kind: GameKind,
    field: &str,
    value: &str,
    language: Language,
) -> Option<String> {
    let p = rehab_games::parameters::parameters(kind)
        .iter()
        .find(|p| p.names_field(field))?;
    p.out_of_range_in(language, value.parse().ok()?)
}
