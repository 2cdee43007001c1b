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

/// The message `id` in `language` with its values (each `(placeable, words)`, shown as they are):
/// an event-log line, whose values (a file, a device's reason) are not translated.
pub(crate) fn tr_with(
    language: rehab_games::language::Language,
    id: &str,
    values: &[(&str, String)],
) -> String {
    let phrase = values.iter().fold(
        rehab_games::language::Phrase::new(id),
        |p, (name, words)| p.words(name, words.clone()),
    );
    rehab_games::language::phrase(language, &phrase)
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

#[cfg(test)]
mod tests {
    use super::tr_with;
    use rehab_games::language::Language;

    #[test]
    fn an_event_log_line_is_in_the_consoles_language_with_its_values_as_they_came() {
        let error = ("error", "reach: expected 0.02 to 0.4".to_owned());
        assert_eq!(
            tr_with(
                Language::Italian,
                "log-cannot-start",
                std::slice::from_ref(&error)
            ),
            "Impossibile avviare: reach: expected 0.02 to 0.4"
        );
        assert_eq!(
            tr_with(Language::English, "log-cannot-start", &[error]),
            "Cannot start: reach: expected 0.02 to 0.4"
        );
        let state = [("state", "armed".into()), ("cause", "armed".into())];
        assert_eq!(
            tr_with(Language::Italian, "log-safety", &state),
            "Sicurezza: armed (armed)"
        );
    }
}
