#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use std::collections::BTreeSet;
use std::path::Path;

#[test]
fn every_file_parses_and_every_message_exists_in_every_language() {
    let t = Translations::get();
    for l in Language::ALL {
        assert!(t.problems(l).is_empty(), "{l}: {:?}", t.problems(l));
        assert!(
            t.ids(l).len() > 100,
            "{l}: only {} messages",
            t.ids(l).len()
        );
        // Every id has a dash (its part of the screen first): the source scan below relies on it.
        let plain: Vec<_> = t.ids(l).iter().filter(|id| !id.contains('-')).collect();
        assert!(plain.is_empty(), "{l}: ids without a dash: {plain:?}");
    }
    // The catalogue's translations (`cat-…`) have no English messages: the catalogue is their
    // English (`parameters::tests` holds every language to it).
    let english: BTreeSet<&String> = t.ids(Language::English).iter().collect();
    for l in Language::ALL {
        let ids: BTreeSet<&String> = t
            .ids(l)
            .iter()
            .filter(|id| !id.starts_with("cat-"))
            .collect();
        let missing: Vec<_> = english.difference(&ids).collect();
        let extra: Vec<_> = ids.difference(&english).collect();
        assert!(missing.is_empty(), "missing in {l}: {missing:?}");
        assert!(extra.is_empty(), "in {l} but not in English: {extra:?}");
        let all: BTreeSet<&String> = t.ids(l).iter().collect();
        assert_eq!(all.len(), t.ids(l).len(), "{l}: a message defined twice");
    }
}

#[test]
fn catalogue_ids_are_the_english_words() {
    assert_eq!(
        catalogue_id("How far the targets are from the centre"),
        "cat-how-far-the-targets-are-from-the-centre"
    );
    assert_eq!(
        catalogue_id("0 pronation/supination, 1 abduction/adduction"),
        "cat-0-pronation-supination-1-abduction-adduction"
    );
    assert_eq!(
        catalogue_id("The game's physics step"),
        "cat-the-game-s-physics-step"
    );
    assert_eq!(catalogue_text(Language::English, "Reach"), "Reach");
}

#[test]
fn a_missing_message_is_shown_as_its_id_and_counted_by_the_test_above() {
    assert_eq!(
        text(Language::Italian, "no-such-message"),
        "[no-such-message]"
    );
}

#[test]
fn phrases_take_their_values_in_the_language_s_own_way() {
    let p = Phrase::new("isometric-progress")
        .number("force", 12.34, 1)
        .number("target", 20.0, 0)
        .number("held", 1.5, 1)
        .number("hold", 5.0, 0);
    assert_eq!(
        phrase(Language::English, &p),
        "Force 12.3 of 20 N — held 1.5 of 5 s"
    );
    assert_eq!(
        phrase(Language::Italian, &p),
        "Forza 12,3 di 20 N — mantenuta 1,5 di 5 s"
    );
    // Plural rules by count; a nested message in the same language.
    let one = Phrase::new("maze-solved")
        .number("score", 80.0, 0)
        .count("touches", 1);
    assert_eq!(
        phrase(Language::English, &one),
        "Well done! Score 80 %, one wall touch"
    );
    let many = Phrase::new("maze-solved")
        .number("score", 80.0, 0)
        .count("touches", 3);
    assert_eq!(
        phrase(Language::Italian, &many),
        "Bravo! Punteggio 80 %, 3 tocchi delle pareti"
    );
    let push = Phrase::new("diagnostics-push")
        .message("direction", "direction-left")
        .number("force", 4.0, 1);
    assert_eq!(
        phrase(Language::Italian, &push),
        "Spingi verso sinistra più forte che puoi — 4,0 N"
    );
    assert_eq!(Language::Italian.number(f64::NAN, 1), "–");
    assert_eq!(
        Language::Italian.date("2026-12-22T10:00"),
        "22/12/2026T10:00"
    );
    assert_eq!(Language::English.date("2026-12-22"), "2026-12-22");
    assert_eq!(Language::Italian.date("not a date"), "not a date");
}

#[test]
fn a_phrase_survives_a_recording_and_an_old_line_reads_as_words() {
    let p = Phrase::new("clock-reach")
        .count("current", 2)
        .count("total", 16);
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<Phrase>(&json).unwrap(), p);
    let old: Phrase = serde_json::from_str("\"Reach for the yellow target — 2 of 16\"").unwrap();
    assert_eq!(old.english(), "Reach for the yellow target — 2 of 16");
    assert_eq!(old.id(), None);
}

#[test]
fn languages_by_code() {
    assert_eq!(Language::from_code("it-IT"), Some(Language::Italian));
    assert_eq!("EN".parse::<Language>(), Ok(Language::English));
    let e = "de".parse::<Language>().unwrap_err();
    assert!(e.contains("en, it"), "{e}");
}

/// The message ids a source names: every string literal shaped like an id (`clock-reach`:
/// lower-case words joined by dashes) whose first word is one the translation files use
/// (`clock`, `device`, `plot`, …), in a file that speaks through the layer (it names `Phrase` or
/// the app's `ui::tr`).
fn used_ids(source: &str, prefixes: &BTreeSet<&str>) -> Vec<String> {
    if !source.contains("Phrase") && !source.contains("ui::tr") {
        return Vec::new();
    }
    // Between quotes, odd pieces are literals (escaped quotes do not occur in ids' files'
    // literals that matter here: a broken pairing only shifts which pieces are checked).
    source
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|lit| {
            lit.contains('-')
                && !lit.starts_with('-')
                && !lit.ends_with('-')
                && !lit.contains("--")
                && lit
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
                && lit
                    .split('-')
                    .next()
                    .is_some_and(|first| prefixes.contains(first))
        })
        .map(str::to_owned)
        .collect()
}

#[test]
fn every_message_the_sources_name_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let known: BTreeSet<&String> = Translations::get().ids(Language::English).iter().collect();
    let prefixes: BTreeSet<&str> = known.iter().filter_map(|id| id.split('-').next()).collect();
    let mut files = Vec::new();
    for dir in ["games/src", "app/src"] {
        collect_rs(&root.join(dir), &mut files);
    }
    assert!(files.len() > 50, "{} source files", files.len());
    let mut used = 0;
    for f in files {
        let source = std::fs::read_to_string(&f).unwrap();
        for id in used_ids(&source, &prefixes) {
            used += 1;
            assert!(
                known.contains(&id),
                "{}: message {id} is in no translation file",
                f.display()
            );
        }
    }
    assert!(used > 60, "only {used} message uses found");
}

fn collect_rs(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect_rs(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn the_source_scan_finds_what_it_should() {
    let prefixes = BTreeSet::from(["clock", "direction", "patient", "try"]);
    let ids = used_ids(
        r#"Phrase::new("clock-reach").count("current", 1); x.message("direction", "direction-up");
           tr(lang, "patient-welcome"); ui.text("Volume"); tr(lang, "try-again");
           let key = "rehab-device"; let flag = "--spin-us"; "clock-"; "Clock-x""#,
        &prefixes,
    );
    assert_eq!(
        ids,
        [
            "clock-reach",
            "direction-up",
            "patient-welcome",
            "try-again"
        ]
    );
    assert!(used_ids(r#"let a = "clock-reach";"#, &prefixes).is_empty());
}
