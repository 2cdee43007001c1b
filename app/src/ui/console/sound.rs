//! The console's sound and attention settings: the patient's volume and mute, NeReBot's rhythm
//! (on by default on a wire-driven robot), and the patient's neglected side (003 §1.3: an arrow at
//! the screen's edge and the target's cue from that side).

use crate::audio::SoundSettings;
use egui::Ui;
use rehab_games::body::Side;

/// What the therapist set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SoundPanel {
    /// Volume and mute.
    pub settings: SoundSettings,
    /// NeReBot's rhythm.
    pub rhythm: bool,
    /// The patient's neglected side, if any.
    pub neglect: Option<Side>,
    /// Where the sound goes, in words (set by the app).
    pub output: String,
}

impl SoundPanel {
    /// Draws the settings.
    pub fn ui(&mut self, ui: &mut Ui, language: rehab_games::language::Language) {
        use crate::ui::tr;
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.settings.muted, tr(language, "sound-mute"));
            let mut percent = (self.settings.volume * 100.0).round();
            ui.add_enabled(
                !self.settings.muted,
                egui::Slider::new(&mut percent, 0.0..=100.0)
                    .suffix(" %")
                    .text(tr(language, "sound-volume")),
            );
            self.settings.volume = percent / 100.0;
        });
        ui.checkbox(&mut self.rhythm, tr(language, "sound-rhythm"));
        ui.horizontal(|ui| {
            ui.label(tr(language, "sound-neglected-side"));
            crate::ui::patients_panel::neglect_choice(ui, &mut self.neglect, language);
        });
        if !self.output.is_empty() {
            ui.small(self.output.as_str());
        }
    }
}
