//! The therapist's own presets from the console (egui_kittest, AccessKit queries, the real
//! files): saved under `--data-dir`, for everyone or for the patient the sessions are for,
//! renamed, duplicated (a shipped one too) and deleted (moved aside, never lost); a name that
//! exists or cannot name a file is refused with the reason; a broken preset of a patient's is
//! listed with its error.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rehab_app::ui::console::{ConsoleAction, ConsolePanel, save_preset};
use rehab_games::activity::Activity;
use rehab_games::exercise::Exercise;
use std::path::{Path, PathBuf};

type State = (ConsolePanel, Vec<ConsoleAction>);

/// The console in a harness that does what the window does with a Save preset.
fn harness(console: ConsolePanel) -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(700.0, 2400.0))
        .build_ui_state(
            |ui, state: &mut State| {
                for a in state.0.ui(ui) {
                    if let ConsoleAction::SavePreset(path, e) = &a {
                        save_preset(path, e).unwrap();
                        state.0.preset_saved(path);
                    }
                    state.1.push(a);
                }
                state.0.apply_requests();
            },
            (console, Vec::new()),
        )
}

fn data_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn console(data: &Path) -> ConsolePanel {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
    let mut c = ConsolePanel::new(&shipped, "planar", "healthy");
    c.use_data_dir(data);
    assert!(c.select("clock_planar"));
    c
}

/// Types `name` into the preset name field (AccessKit's set value, as a screen reader would).
fn type_name(h: &mut Harness<'static, State>, name: &str) {
    h.get_by_label("Preset name").set_text_value_accesskit(name);
    h.run();
}

#[test]
fn save_rename_duplicate_and_delete_through_the_console() {
    let data = data_dir("preset_library_ui");
    let mut h = harness(console(&data));
    h.run();
    // Save the edited exercise as the therapist's own.
    h.state_mut()
        .0
        .set_parameter("reach", serde_json::json!(0.12));
    type_name(&mut h, "Mrs B clock");
    h.get_by_label("Save preset").click();
    h.run();
    h.run();
    let saved = data.join("presets/Mrs B clock.toml");
    match Exercise::from_file(&saved).unwrap() {
        Exercise::Activity(Activity::Clock(c)) => assert_eq!(c.reach, 0.12),
        other => panic!("{other:?}"),
    }
    assert_eq!(h.state().0.selected_preset_name(), Some("Mrs B clock"));
    // A name that exists is refused, with the file named.
    h.get_by_label("Duplicate").click();
    h.run();
    assert!(
        h.query_all_by_label_contains("already exists: choose another name")
            .next()
            .is_some()
    );
    // Renamed.
    type_name(&mut h, "Mrs B reach");
    h.get_by_label("Rename").click();
    h.run();
    h.run();
    assert!(!saved.exists());
    assert!(data.join("presets/Mrs B reach.toml").exists());
    assert_eq!(h.state().0.selected_preset_name(), Some("Mrs B reach"));
    // A shipped preset duplicated becomes the therapist's own; the shipped file is untouched.
    assert!(h.state_mut().0.select("clock_planar"));
    type_name(&mut h, "clock copy");
    h.run();
    h.get_by_label("Duplicate").click();
    h.run();
    assert_eq!(
        Exercise::from_file(&data.join("presets/clock copy.toml")).unwrap(),
        Exercise::from_file(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises/clock_planar.toml")
        )
        .unwrap()
    );
    // Deleted, after a second click: moved aside, not lost.
    assert!(h.state_mut().0.select("Mrs B reach"));
    h.run();
    h.get_by_label("Delete").click();
    h.run();
    assert!(
        data.join("presets/Mrs B reach.toml").exists(),
        "one click deletes nothing"
    );
    h.get_by_label("Really delete?").click();
    h.run();
    h.run();
    assert!(!data.join("presets/Mrs B reach.toml").exists());
    let bin: Vec<PathBuf> = std::fs::read_dir(data.join("presets/deleted"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(bin.len(), 1, "{bin:?}");
    assert!(Exercise::from_file(&bin[0]).is_ok());
    assert_ne!(h.state().0.selected_preset_name(), Some("Mrs B reach"));
    // A name that cannot name a file.
    type_name(&mut h, "../escape");
    h.get_by_label("Duplicate").click();
    h.run();
    assert!(
        h.query_all_by_label_contains("cannot name a preset")
            .next()
            .is_some()
    );
}

#[test]
fn a_patients_presets_are_theirs_and_a_broken_one_is_listed_with_its_error() {
    let data = data_dir("preset_library_patient");
    let theirs = data.join("presets/patients/P-017");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(
        theirs.join("short reach.toml"),
        "game = \"clock\"\nreach = 0.08\n",
    )
    .unwrap();
    std::fs::write(theirs.join("typo.toml"), "game = \"clock\"\nreech = 0.1\n").unwrap();
    let mut c = console(&data);
    assert!(
        !c.select("P-017: short reach"),
        "not before the patient is chosen"
    );
    c.set_session_patient(Some("P-017".into()));
    assert!(c.select("P-017: short reach"), "listed once the patient is");
    let mut h = harness(c);
    h.run();
    assert!(
        h.query_all_by_label_contains("typo.toml does not load")
            .next()
            .is_some(),
        "the broken file is named with its error"
    );
    // Saved for the patient only.
    type_name(&mut h, "longer reach");
    h.get_by_label("only for P-017").click();
    h.run();
    h.get_by_label("Save preset").click();
    h.run();
    h.run();
    assert!(theirs.join("longer reach.toml").exists());
    assert!(!data.join("presets/longer reach.toml").exists());
    assert_eq!(
        h.state().0.selected_preset_name(),
        Some("P-017: longer reach")
    );
}
