//! The console's presets: choosing one (offering only what the connected device can play),
//! loading one from a file, and saving the edited exercise as one.

use super::preset_library::{self, preset_folder};
use super::*;

/// Presets by name.
type Presets = Vec<(String, Exercise)>;
/// Preset files that do not load, with why.
type BrokenPresets = Vec<(PathBuf, String)>;

/// The presets in `dir` (its `*.toml`, sorted by name) and the files that do not load, with why.
pub(super) fn load_presets(dir: &Path) -> (Presets, BrokenPresets) {
    let (mut presets, mut broken) = (Vec::new(), Vec::new());
    let Ok(entries) = std::fs::read_dir(dir) else {
        return (presets, broken);
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    for p in paths {
        match Exercise::from_file(&p) {
            Ok(e) => {
                let name = p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                presets.push((name, e));
            }
            Err(e) => broken.push((p, e.to_string())),
        }
    }
    (presets, broken)
}

impl ConsolePanel {
    /// The data directory in use (`--data-dir`): the therapist's presets in its `presets/` join
    /// the list (one of a shipped preset's name replaces it), those of the patient the sessions
    /// are for too (named "PATIENT: name"), and the console's presets are saved, renamed,
    /// duplicated and deleted there ([`super::preset_library`]).
    pub fn use_data_dir(&mut self, data_dir: &Path) {
        data_dir.clone_into(&mut self.library.data_dir);
        self.reload_presets();
    }

    /// Reads the presets again: the shipped ones, the data directory's shared ones, the session
    /// patient's; the selection kept by name where it is still there.
    pub(super) fn reload_presets(&mut self) {
        let selected = self.selected_preset_name().map(str::to_owned);
        let (mut presets, mut broken) = load_presets(&self.library.shipped);
        self.library.own.clear();
        let patient = self.library.patient.clone();
        let mut folders = vec![(preset_folder(&self.library.data_dir, None), None)];
        if let Some(p) = patient.as_deref() {
            folders.push((preset_folder(&self.library.data_dir, Some(p)), Some(p)));
        }
        for (folder, who) in &folders {
            let (own, own_broken) = load_presets(folder);
            for (stem, e) in own {
                let name = who.map_or_else(|| stem.clone(), |p| format!("{p}: {stem}"));
                presets.retain(|(n, _)| *n != name);
                presets.push((name.clone(), e));
                self.library
                    .own
                    .push((name, folder.join(format!("{stem}.toml"))));
            }
            broken.extend(own_broken);
        }
        for (name, e) in &self.library.loaded {
            if !presets.iter().any(|(n, _)| n == name) {
                presets.push((name.clone(), e.clone()));
            }
        }
        if presets.is_empty() {
            presets.push((
                "clock".into(),
                Exercise::Activity(Activity::Clock(rehab_games::clock::ClockConfig::default())),
            ));
        }
        self.presets = presets;
        self.add_broken(broken);
        self.patients.program.presets = self.presets.clone();
        let keep = selected.and_then(|n| self.presets.iter().position(|(p, _)| *p == n));
        self.selected = keep.unwrap_or(0).min(self.presets.len().saturating_sub(1));
    }

    /// The app saved the preset at `path` (a [`ConsoleAction::SavePreset`]): list it, selected.
    pub fn preset_saved(&mut self, path: &Path) {
        self.reload_presets();
        if let Some(name) = self
            .library
            .own
            .iter()
            .find(|(_, f)| f == path)
            .map(|(n, _)| n.clone())
        {
            self.select(&name);
        }
    }

    /// Preset files that do not load: logged once and listed in the chooser with the reason.
    pub(super) fn add_broken(&mut self, broken: BrokenPresets) {
        for (path, why) in broken {
            self.log(format!("preset {} does not load: {why}", path.display()));
            self.broken.retain(|(p, _)| *p != path);
            self.broken.push((path, why));
        }
    }

    /// Selects a preset by name, or loads an exercise file (a path ending in `.toml`); false if
    /// there is no such preset (a file's error goes to the log).
    pub fn select(&mut self, name: &str) -> bool {
        if name.ends_with(".toml") {
            match Exercise::from_file(Path::new(name)) {
                Ok(e) => {
                    let stem = Path::new(name)
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| name.to_owned());
                    self.presets.retain(|(n, _)| *n != stem);
                    self.presets.push((stem.clone(), e.clone()));
                    self.library.loaded.retain(|(n, _)| *n != stem);
                    self.library.loaded.push((stem.clone(), e));
                    return self.select(&stem);
                }
                Err(e) => {
                    self.log(e.to_string());
                    return false;
                }
            }
        }
        let Some(i) = self.presets.iter().position(|(n, _)| n == name) else {
            return false;
        };
        self.selected = i;
        self.working = serde_json::to_value(&self.presets[i].1).unwrap_or_default();
        self.revalidate();
        true
    }

    /// The device now connected: the chooser offers only the presets that fit its axes, and a
    /// selected preset that does not fit gives way to the first that does (not while running).
    pub fn set_device_profile(&mut self, profile: DeviceProfile) {
        self.device_profile = Some(profile);
        let fitting: Vec<String> = self
            .presets
            .iter()
            .filter(|(_, e)| self.fits(e))
            .map(|(n, _)| n.clone())
            .collect();
        let selected_fits = self
            .presets
            .get(self.selected)
            .is_some_and(|(_, e)| self.fits(e));
        if !selected_fits
            && !self.running
            && let Some(first) = fitting.first()
        {
            let first = first.clone();
            self.select(&first);
        }
    }

    /// Whether `exercise` moves only axes the connected device has (true before a device is
    /// connected).
    pub fn fits(&self, exercise: &Exercise) -> bool {
        let Some(profile) = &self.device_profile else {
            return true;
        };
        let fits = |a: &Activity| crate::live::exercise_limits::check_axes(a, profile).is_ok();
        match exercise {
            Exercise::Activity(a) => fits(a),
            Exercise::Plan(p) => p.exercises.iter().all(fits),
            Exercise::Teach(_) => true,
        }
    }

    /// The preset chooser.
    pub(super) fn preset_chooser(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let label = ui.label(tr(self.language, "exercise-choice")).id;
            let current = self
                .presets
                .get(self.selected)
                .map(|p| p.0.clone())
                .unwrap_or_default();
            let mut chosen = None;
            egui::ComboBox::from_id_salt("exercise")
                .selected_text(&current)
                .show_ui(ui, |ui| {
                    for (i, (name, exercise)) in self.presets.iter().enumerate() {
                        if !self.fits(exercise) {
                            continue;
                        }
                        if ui.selectable_label(i == self.selected, name).clicked() {
                            chosen = Some(name.clone());
                        }
                    }
                    for (path, why) in &self.broken {
                        let name = path
                            .file_name()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_default();
                        ui.add_enabled(
                            false,
                            egui::Button::selectable(false, format!("{name} (does not load)")),
                        )
                        .on_disabled_hover_text(why);
                    }
                })
                .response
                .labelled_by(label);
            if let Some(name) = chosen {
                self.select(&name);
            }
        });
    }
}

/// Where the console's presets come from and go to.
#[derive(Debug, Default)]
pub(super) struct PresetLibrary {
    /// The shipped presets' folder (read only).
    pub shipped: PathBuf,
    /// The data directory.
    pub data_dir: PathBuf,
    /// The therapist's own presets listed: (name in the list, file).
    pub own: Vec<(String, PathBuf)>,
    /// Exercises loaded from a file given by path (`--exercise FILE`), kept in the list.
    pub loaded: Vec<(String, Exercise)>,
    /// The patient the sessions are for (their presets are listed).
    pub patient: Option<String>,
    /// The name typed for saving, renaming, duplicating.
    pub name: String,
    /// Save and duplicate into the patient's folder rather than the shared one.
    pub for_patient: bool,
    /// The preset whose deletion waits for a second click.
    pub confirm_delete: Option<String>,
    /// The last refusal, shown under the buttons.
    pub error: Option<String>,
}

impl ConsolePanel {
    /// The patient the sessions are now for (a registered one; `None`: nobody's): their own
    /// presets join the list, and can be saved for them.
    pub fn set_session_patient(&mut self, pseudonym: Option<String>) {
        if self.library.patient != pseudonym {
            self.library.patient = pseudonym;
            self.library.for_patient = false;
            self.reload_presets();
        }
    }

    /// Save, Rename, Duplicate, Delete for the selected preset (`own_file`: its file when it is
    /// the therapist's own); what a button did: the file to select, or a refusal.
    fn preset_buttons(
        &mut self,
        ui: &mut Ui,
        actions: &mut Vec<ConsoleAction>,
        selected: Option<&str>,
        own_file: Option<&Path>,
    ) -> Option<Result<Option<PathBuf>, String>> {
        let name = self.library.name.trim().to_owned();
        let mut result: Option<Result<Option<PathBuf>, String>> = None;
        let selected = selected.map(str::to_owned);
        let language = self.language;
        let word = |id: &str| tr(language, id);
        ui.horizontal(|ui| {
            let named = !name.is_empty();
            if ui
                .add_enabled(
                    named && self.invalid.is_none(),
                    egui::Button::new(word("preset-save")),
                )
                .clicked()
            {
                match (
                    preset_library::save_path(&self.target_folder(), &name),
                    self.exercise(),
                ) {
                    (Ok(path), Ok(e)) => actions.push(ConsoleAction::SavePreset(path, Box::new(e))),
                    (Err(e), _) => result = Some(Err(e)),
                    (_, Err((_, e))) => result = Some(Err(e)),
                }
            }
            if ui
                .add_enabled(
                    named && own_file.is_some(),
                    egui::Button::new(word("preset-rename")),
                )
                .clicked()
                && let Some(file) = own_file
            {
                result = Some(preset_library::rename(file, &name).map(Some));
            }
            if ui
                .add_enabled(
                    named && selected.is_some(),
                    egui::Button::new(word("preset-duplicate")),
                )
                .clicked()
                && let Some((_, e)) = self.presets.get(self.selected)
            {
                let folder = self.target_folder();
                result = Some(preset_library::duplicate(e, &folder, &name).map(Some));
            }
            if let Some(deleted) = self.delete_button(ui, selected.as_deref(), own_file) {
                result = Some(deleted);
            }
        });
        result
    }

    /// Delete, in two clicks ("Really delete?"); what it did, once it deleted or failed.
    fn delete_button(
        &mut self,
        ui: &mut Ui,
        selected: Option<&str>,
        own_file: Option<&Path>,
    ) -> Option<Result<Option<PathBuf>, String>> {
        let confirming = self.library.confirm_delete.is_some()
            && self.library.confirm_delete.as_deref() == selected;
        let delete_label = tr(
            self.language,
            if confirming {
                "preset-really-delete"
            } else {
                "preset-delete"
            },
        );
        let clicked = ui
            .add_enabled(
                own_file.is_some() && !self.running,
                egui::Button::new(delete_label),
            )
            .clicked();
        let file = own_file.filter(|_| clicked)?;
        if !confirming {
            self.library.confirm_delete = selected.map(str::to_owned);
            return None;
        }
        self.library.confirm_delete = None;
        Some(
            preset_library::delete(file, &self.library.data_dir).map(|to| {
                self.log(format!(
                    "preset {} moved to {}",
                    file.display(),
                    to.display()
                ));
                None
            }),
        )
    }

    /// The folder new presets go to.
    fn target_folder(&self) -> PathBuf {
        let patient = self
            .library
            .patient
            .as_deref()
            .filter(|_| self.library.for_patient);
        preset_folder(&self.library.data_dir, patient)
    }

    /// Name, save, rename, duplicate, delete (see [`super::preset_library`]).
    pub(super) fn preset_library_ui(&mut self, ui: &mut Ui, actions: &mut Vec<ConsoleAction>) {
        let language = self.language;
        ui.horizontal(|ui| {
            let label = ui.label(tr(language, "preset-name")).id;
            ui.add(egui::TextEdit::singleline(&mut self.library.name).desired_width(180.0))
                .labelled_by(label);
            if let Some(p) = self.library.patient.clone() {
                let only = Phrase::new("preset-only-for").words("patient", p);
                ui.checkbox(&mut self.library.for_patient, phrase(language, &only));
            }
        });
        let selected = self.selected_preset_name().map(str::to_owned);
        let own_file = selected.as_ref().and_then(|n| {
            self.library
                .own
                .iter()
                .find(|(o, _)| o == n)
                .map(|(_, f)| f.clone())
        });
        let result = self.preset_buttons(ui, actions, selected.as_deref(), own_file.as_deref());
        match result {
            Some(Ok(path)) => {
                self.library.error = None;
                match path {
                    Some(path) => self.preset_saved(&path),
                    None => self.reload_presets(),
                }
                let first = self.selected_preset_name().map(str::to_owned);
                if let Some(n) = first {
                    self.select(&n);
                }
            }
            Some(Err(e)) => {
                self.log(format!("preset: {e}"));
                self.library.error = Some(e);
            }
            None => {}
        }
        if let Some(e) = &self.library.error {
            ui.label(RichText::new(e).color(Color32::from_rgb(200, 40, 40)));
        }
        let folder = Phrase::new("preset-folder")
            .words("folder", self.target_folder().display().to_string());
        ui.label(RichText::new(phrase(language, &folder)).weak());
    }
}

/// Writes an exercise preset as TOML, creating the folder; errors name the file.
pub fn save_preset(path: &Path, exercise: &Exercise) -> Result<(), String> {
    let text = toml::to_string_pretty(exercise)
        .map_err(|e| format!("{}: encoding the preset: {e}", path.display()))?;
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    // Write beside and rename, so a crash never leaves half a preset.
    let tmp = path.with_extension("toml.partial");
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))?;
    Exercise::from_file(path)
        .map(|_| ())
        .map_err(|e| e.to_string())
}
