//! The console's settings of the patient's screen (issue 21's accessibility and languages): the
//! language of the screen and the assistant's voice, the text size and a high-contrast scheme,
//! for patients with low vision. The patient view reads them every frame.

use crate::ui::tr;
use egui::{Color32, Ui};
use rehab_games::language::Language;

/// How the patient's screen shows its words: their language (also the assistant's voice), the
/// text size and a high-contrast scheme (set in the console's "Patient's screen" section; the
/// language also from the patient's record).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatientViewStyle {
    /// The language of the patient's screen and of the assistant's voice.
    pub language: Language,
    /// Text size as a multiple of the normal (1, 1.25 or 1.5; the console offers those).
    pub text_scale: f32,
    /// White and yellow on black instead of dark blue on light grey.
    pub high_contrast: bool,
}

impl Default for PatientViewStyle {
    fn default() -> Self {
        Self {
            language: Language::English,
            text_scale: 1.0,
            high_contrast: false,
        }
    }
}

impl PatientViewStyle {
    /// The text sizes the console offers, with their names' message ids.
    pub const TEXT_SCALES: [(f32, &'static str); 3] = [
        (1.0, "screen-text-normal"),
        (1.25, "screen-text-large"),
        (1.5, "screen-text-larger"),
    ];

    /// A text size of the normal scheme, points, at this style's scale.
    pub fn size(&self, normal: f32) -> f32 {
        normal * self.text_scale.clamp(0.5, 2.0)
    }

    /// The console's "Patient's screen" section, in the console's `language`: the patient's
    /// language, the text size and the scheme.
    pub fn ui(&mut self, ui: &mut Ui, language: Language) {
        ui.horizontal(|ui| {
            let label = ui.label(tr(language, "screen-language")).id;
            crate::ui::language_choice(ui, "patient language", &mut self.language)
                .labelled_by(label);
        });
        ui.horizontal(|ui| {
            ui.label(tr(language, "screen-text-size"));
            for (scale, name) in Self::TEXT_SCALES {
                ui.radio_value(&mut self.text_scale, scale, tr(language, name));
            }
        });
        ui.checkbox(
            &mut self.high_contrast,
            tr(language, "screen-high-contrast"),
        );
    }

    /// The view's background.
    pub fn background(&self) -> Color32 {
        if self.high_contrast {
            Color32::BLACK
        } else {
            Color32::from_rgb(225, 232, 240)
        }
    }

    /// The headline's and the instructions' colour.
    pub fn text(&self) -> Color32 {
        if self.high_contrast {
            Color32::WHITE
        } else {
            Color32::from_rgb(20, 30, 50)
        }
    }

    /// A warning's colour (stopped, not answering).
    pub fn warning(&self) -> Color32 {
        if self.high_contrast {
            Color32::from_rgb(255, 110, 90)
        } else {
            Color32::from_rgb(190, 30, 30)
        }
    }

    /// The assistant's words.
    pub fn assistant(&self) -> Color32 {
        if self.high_contrast {
            Color32::from_rgb(255, 230, 60)
        } else {
            Color32::from_rgb(30, 90, 160)
        }
    }
}
