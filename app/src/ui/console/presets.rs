//! The console's presets: choosing one (offering only what the connected device can play),
//! loading one from a file, and saving the edited exercise as one.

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
    /// the list (one of a shipped preset's name replaces it), and Save preset writes there.
    pub fn use_data_dir(&mut self, data_dir: &Path) {
        let dir = data_dir.join("presets");
        self.save_path = dir.join("my_exercise.toml").display().to_string();
        let (own, broken) = load_presets(&dir);
        for (name, e) in own {
            self.presets.retain(|(n, _)| *n != name);
            self.presets.push((name, e));
        }
        self.add_broken(broken);
        self.patients.program.presets = self.presets.clone();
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
                    self.presets.push((stem.clone(), e));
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
            let label = ui.label("Exercise").id;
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
