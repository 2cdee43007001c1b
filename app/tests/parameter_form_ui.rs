//! The console's parameter forms as a therapist uses them (egui_kittest, AccessKit queries):
//! every exercise type's form shows its parameters by their clinical labels with their units,
//! keeps the engineering ones under a collapsed *Advanced* that is locked while a session runs,
//! refuses a value out of range with the bound in clinical words (and blocks Start), and the
//! difficulty presets set what they say.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable};
use rehab_app::ui::console::{ConsoleAction, ConsolePanel};
use rehab_games::activity::Activity;
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;
use rehab_games::parameters::{ParameterGroup, Unit, parameters};
use std::path::{Path, PathBuf};

#[path = "support/console_harness.rs"]
mod console_harness;
use console_harness::{State, harness};

/// Whether a node named `label` is there (a label, or a widget it names).
fn shown(h: &Harness<'static, State>, label: &str) -> bool {
    h.query_all_by_label(label).next().is_some()
}

fn presets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises")
}

/// A console editing `kind`'s exercise with every default.
fn console_for(kind: GameKind) -> ConsolePanel {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("parameter_forms");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{}.toml", kind.as_str()));
    std::fs::write(&file, format!("game = \"{}\"\n", kind.as_str())).unwrap();
    let mut c = ConsolePanel::new(&presets(), "planar", "healthy");
    assert!(c.select(file.to_str().unwrap()), "{}", kind.as_str());
    c
}

#[test]
fn each_exercise_types_form_shows_labels_and_units_and_hides_advanced() {
    for kind in GameKind::ALL {
        if kind == GameKind::Plan {
            continue;
        }
        let mut h = harness(console_for(kind));
        h.run();
        for p in parameters(kind) {
            let is_shown = shown(&h, p.label);
            if p.group == ParameterGroup::Advanced {
                // A label also used by a shown parameter (none today) would be found anyway.
                let also_shown = parameters(kind)
                    .iter()
                    .any(|q| q.group != ParameterGroup::Advanced && q.label == p.label);
                assert!(
                    !is_shown || also_shown,
                    "{}: `{}` ({}) is shown though Advanced is collapsed",
                    kind.as_str(),
                    p.label,
                    p.path
                );
            } else {
                assert!(is_shown, "{}: no `{}` ({})", kind.as_str(), p.label, p.path);
                if p.unit != Unit::None && p.unit != Unit::Times {
                    assert!(
                        h.query_all_by_label(p.unit.symbol()).next().is_some(),
                        "{}: no unit `{}` beside {}",
                        kind.as_str(),
                        p.unit.symbol(),
                        p.label
                    );
                }
            }
            // Never the code name as a label.
            if p.label != p.path {
                assert!(
                    !shown(&h, p.path),
                    "{}: the code name `{}` is shown",
                    kind.as_str(),
                    p.path
                );
            }
        }
        let has_advanced = parameters(kind)
            .iter()
            .any(|p| p.group == ParameterGroup::Advanced);
        assert_eq!(shown(&h, "Advanced"), has_advanced, "{}", kind.as_str());
    }
}

#[test]
fn a_value_out_of_range_is_refused_with_its_bound_in_clinical_words_and_blocks_start() {
    let mut c = ConsolePanel::new(&presets(), "planar", "healthy");
    assert!(c.select("clock_planar"));
    c.set_parameter("reach", serde_json::json!(0.5));
    let mut h = harness(c);
    h.run();
    assert!(
        h.query_by_label("Cannot start: Reach must be between 2 cm and 40 cm (50 cm was set)")
            .is_some(),
        "the refusal in clinical words"
    );
    h.get_by_label("Start").click();
    h.run();
    assert!(
        !h.state()
            .1
            .iter()
            .any(|a| matches!(a, ConsoleAction::Start(_))),
        "Start is blocked"
    );
    // An Advanced value out of range opens Advanced to show it.
    h.state_mut().0.set_parameter("dt", serde_json::json!(0.5));
    h.state_mut()
        .0
        .set_parameter("reach", serde_json::json!(0.14));
    h.run();
    h.run();
    assert!(
        h.query_by_label_contains("Time step must be between 0.0001 s and 0.01 s")
            .is_some()
    );
    assert!(shown(&h, "Time step"), "Advanced opened");
}

#[test]
fn advanced_is_locked_while_a_session_runs() {
    let mut c = console_for(GameKind::Maze);
    c.set_running(true);
    let mut h = harness(c);
    h.run();
    h.get_by_label("Advanced (locked while the session runs)")
        .click();
    h.run();
    h.run();
    assert!(shown(&h, "Hand radius"), "Advanced opened");
    let disabled = h
        .query_all_by_role(egui::accesskit::Role::Slider)
        .filter(|n| n.accesskit_node().is_disabled())
        .count();
    assert!(
        disabled > 0,
        "Advanced's sliders take no input while running"
    );
    // Not running: the same slider takes input.
    h.state_mut().0.set_running(false);
    h.run();
    h.run();
    assert!(shown(&h, "Hand radius"), "still open");
    assert!(
        h.query_all_by_role(egui::accesskit::Role::Slider)
            .all(|n| !n.accesskit_node().is_disabled()),
        "unlocked when the session is over"
    );
}

#[test]
fn a_difficulty_preset_sets_what_it_says() {
    let mut c = ConsolePanel::new(&presets(), "planar", "healthy");
    assert!(c.select("clock_planar"));
    let mut h = harness(c);
    h.run();
    h.get_by_label("Easy").click();
    h.run();
    h.run();
    assert!(
        h.query_by_label_contains("Easy sets Reach 10 cm, Target size 2 cm")
            .is_some(),
        "the console says what the preset set"
    );
    match h.state().0.exercise() {
        Ok(Exercise::Activity(Activity::Clock(c))) => {
            assert_eq!((c.reach, c.target_tolerance, c.rounds), (0.10, 0.02, 1));
            assert_eq!(
                (c.initial_stiffness, c.initial_movement_time),
                (600.0, 10.0)
            );
        }
        other => panic!("{other:?}"),
    }
    h.get_by_label("Hard").click();
    h.run();
    match h.state().0.exercise() {
        Ok(Exercise::Activity(Activity::Clock(c))) => assert_eq!(c.reach, 0.18),
        other => panic!("{other:?}"),
    }
}
