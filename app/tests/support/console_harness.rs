//! The therapist console in an egui_kittest harness, for the console's UI tests
//! (`console_ui`, `console_languages`, `parameter_form_ui`): its state is the console and the actions it returned.

use egui_kittest::Harness;
use rehab_app::ui::console::{ConsoleAction, ConsolePanel};

/// The console and the actions it returned so far.
pub type State = (ConsolePanel, Vec<ConsoleAction>);

/// The console drawn in a tall harness (every section laid out), its actions collected and its
/// panels' requests applied after each frame, as the window does.
pub fn harness(console: ConsolePanel) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(700.0, 2400.0))
        .build_ui_state(
            |ui, state: &mut State| {
                let actions = state.0.ui(ui);
                state.0.apply_requests();
                state.1.extend(actions);
            },
            (console, Vec::new()),
        )
}

/// The console over the shipped presets with the planar clock selected, as the embedded
/// simulator's (what most console tests start from).
#[allow(
    dead_code,
    reason = "not every test file that includes the harness uses it"
)]
pub fn clock_console() -> ConsolePanel {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
    let mut c = ConsolePanel::new(&dir, "planar", "healthy");
    assert!(c.select("clock_planar"));
    c.device.embedded = true;
    c
}
