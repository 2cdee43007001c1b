//! What the patient and the therapist see: the window ([`window`]: patient view and console in
//! one eframe app), the therapist console ([`console`]) with its patient page
//! ([`patients_panel`]) and therapy program ([`program_panel`]), and the virtual assistant
//! ([`assistant`]) that talks to the patient.
//!
//! May use every other folder of the app except `cli`; nothing but `cli` uses it.

pub mod assistant;
pub mod console;
pub mod frame_profile;
mod json_editor;
pub mod patients_panel;
pub mod program_panel;
pub mod ward_console;
mod ward_live;
pub mod ward_view;
pub mod window;

/// The message `id` of the translation files in `language` (`rehab_games::language`): every word
/// the patient's screen and the console show goes through it.
pub(crate) fn tr(language: rehab_games::language::Language, id: &str) -> String {
    rehab_games::language::text(language, id)
}

/// A choice of language, each shown in its own name.
pub(crate) fn language_choice(
    ui: &mut egui::Ui,
    id_salt: &str,
    language: &mut rehab_games::language::Language,
) -> egui::Response {
    egui::ComboBox::from_id_salt(id_salt)
        .selected_text(language.native_name())
        .show_ui(ui, |ui| {
            for l in rehab_games::language::Language::ALL {
                ui.selectable_value(language, l, l.native_name());
            }
        })
        .response
}
