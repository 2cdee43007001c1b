#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::exercise::Exercise;
use serde_json::Value;

/// `kind`'s exercise with every default, as its table.
fn default_table(kind: GameKind) -> Value {
    let exercise: Exercise =
        serde_json::from_value(serde_json::json!({ "game": kind.as_str() })).unwrap();
    serde_json::to_value(&exercise).unwrap()
}

fn slot<'a>(table: &'a mut Value, path: &str) -> &'a mut Value {
    path.split('.')
        .try_fold(table, |v, key| v.get_mut(key))
        .unwrap()
}

/// The error `validate` gives `table`, or a decoding error, as (field, message).
fn refusal(table: &Value) -> Option<(String, String)> {
    match serde_json::from_value::<Exercise>(table.clone()) {
        Err(e) => Some((String::new(), e.to_string())),
        Ok(Exercise::Activity(a)) => a.validate().err().map(|e| (e.field.to_owned(), e.message)),
        Ok(Exercise::Teach(t)) => t.validate().err().map(|e| (e.field.to_owned(), e.message)),
        Ok(Exercise::Plan(_)) => None,
    }
}

/// Sets a number (or every number of a list) at `path`, as the field's type writes it.
fn set_number(table: &mut Value, path: &str, x: f64) {
    let v = slot(table, path);
    let integer = |old: &Value| old.is_u64() || old.is_i64();
    let number = |old: &Value| {
        if integer(old) {
            Value::from(x.round() as i64)
        } else {
            Value::from(x)
        }
    };
    match v {
        Value::Array(items) if items.iter().all(Value::is_number) => {
            for item in items {
                *item = number(item);
            }
        }
        other => *other = number(other),
    }
}

#[test]
fn every_field_of_every_exercise_has_a_label_and_every_label_a_field() {
    for kind in GameKind::ALL {
        if kind == GameKind::Plan {
            continue;
        }
        let mut table = default_table(kind);
        let missing = undescribed(kind, &table);
        assert!(
            missing.is_empty(),
            "{}: {missing:?} have no entry in the parameter catalogue",
            kind.as_str()
        );
        for p in parameters(kind) {
            let leaf = p
                .path
                .split('.')
                .try_fold(&mut table, |v, key| v.get_mut(key));
            assert!(
                leaf.is_some_and(|v| !v.is_object()),
                "{}: the catalogue's `{}` is not a field",
                kind.as_str(),
                p.path
            );
        }
        for p in parameters(kind) {
            assert!(!p.label.is_empty() && !p.help.is_empty(), "{}", p.path);
        }
    }
}

#[test]
fn every_range_is_the_one_validate_enforces() {
    for kind in GameKind::ALL {
        for p in parameters(kind) {
            let Some((lo, hi)) = p.range else { continue };
            let table = default_table(kind);
            let is_integer = {
                let v = table.clone();
                let mut v = v;
                let s = slot(&mut v, p.path).clone();
                s.is_u64() || s.as_array().is_some_and(|a| a.iter().all(Value::is_u64))
            };
            let step = if is_integer { 1.0 } else { (hi - lo) * 0.01 };
            for outside in [lo - step, hi + step] {
                let mut t = table.clone();
                set_number(&mut t, p.path, outside);
                let (field, message) = refusal(&t).unwrap_or_else(|| {
                    panic!("{}: {} = {outside} was accepted", kind.as_str(), p.path)
                });
                if field.is_empty() {
                    // A count below zero does not decode as one: refused all the same.
                    assert!(is_integer && outside < 0.0, "{}: {message}", p.path);
                    continue;
                }
                assert!(
                    p.names_field(&field),
                    "{}: {} = {outside} refused for `{field}`: {message}",
                    kind.as_str(),
                    p.path
                );
                assert_eq!(
                    message,
                    format!("expected {lo} to {hi}"),
                    "{}: {}",
                    kind.as_str(),
                    p.path
                );
            }
        }
    }
}

#[test]
fn a_value_out_of_range_is_refused_in_clinical_words() {
    let reach = parameter(GameKind::Clock, "reach").unwrap();
    assert_eq!(reach.range_text().unwrap(), "between 2 cm and 40 cm");
    assert_eq!(
        reach.out_of_range(0.5).unwrap(),
        "Reach must be between 2 cm and 40 cm (50 cm was set)"
    );
    assert_eq!(reach.out_of_range(0.14), None);
    let fill = parameter(GameKind::Drinking, "fill").unwrap();
    assert_eq!(fill.unit.show(0.9), "90%");
    let angle = parameter(GameKind::Gates, "amplitude").unwrap();
    assert_eq!(angle.unit.show(0.25), "14.32°");
    assert_eq!(Unit::Second.show(7.5), "7.5 s");
    assert_eq!(Unit::NewtonPerMetre.show(300.0), "300 N/m");
}

#[test]
fn difficulty_presets_set_what_they_say_and_each_level_is_valid() {
    for kind in GameKind::ALL {
        for level in Difficulty::ALL {
            let mut table = default_table(kind);
            let set = apply_difficulty(&mut table, kind, level).unwrap();
            assert_eq!(set.len(), difficulty(kind, level).len());
            for (path, value) in difficulty(kind, level) {
                assert_eq!(slot(&mut table, path), &value.to_json(), "{path}");
                assert!(parameter(kind, path).is_some(), "{path} is described");
            }
            assert_eq!(refusal(&table), None, "{} {level:?}", kind.as_str());
        }
    }
    // Harder is harder where it says so: the clock's reach grows, its help shrinks.
    let reach = |level| {
        difficulty(GameKind::Clock, level)
            .iter()
            .find(|(p, _)| *p == "reach")
            .map(|(_, v)| *v)
    };
    assert!(matches!(
        (reach(Difficulty::Easy), reach(Difficulty::Hard)),
        (Some(PresetValue::Number(e)), Some(PresetValue::Number(h))) if e < h
    ));
}

#[test]
fn a_preset_naming_no_field_is_an_error() {
    let mut table = serde_json::json!({ "game": "clock" });
    let err = apply_difficulty(&mut table, GameKind::Clock, Difficulty::Easy).unwrap_err();
    assert!(err.contains("clock has no parameter"), "{err}");
}

#[test]
fn the_parameter_docs_are_written_from_the_catalogue() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/exercise_parameters.md");
    let now = markdown();
    if std::env::var_os("REHAB_BLESS").is_some() {
        std::fs::write(&path, &now).unwrap();
    }
    let file = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        file == now,
        "{} is stale: REHAB_BLESS=1 cargo test -p rehab-games parameters",
        path.display()
    );
}

/// Every label, help line and choice of the catalogue (each once), in catalogue order.
fn catalogue_texts() -> Vec<&'static str> {
    let mut texts = Vec::new();
    let mut push = |t: &'static str| {
        if !texts.contains(&t) {
            texts.push(t);
        }
    };
    for kind in GameKind::ALL {
        for p in parameters(kind) {
            push(p.label);
            push(p.help);
            for (_, label) in p.choices {
                push(label);
            }
        }
    }
    texts
}

/// The console's forms in every language: each text of the catalogue has its translation, and
/// none is left for a text the catalogue no longer has (its English changed).
#[test]
fn every_parameter_text_is_translated_and_no_translation_is_stale() {
    use crate::language::{Language, Translations, catalogue_id};
    let texts = catalogue_texts();
    assert!(texts.len() > 250, "{} texts", texts.len());
    let wanted: std::collections::BTreeSet<String> =
        texts.iter().map(|t| catalogue_id(t)).collect();
    for l in Language::ALL
        .into_iter()
        .filter(|l| *l != Language::English)
    {
        let have: std::collections::BTreeSet<String> = Translations::get()
            .ids(l)
            .iter()
            .filter(|id| id.starts_with("cat-"))
            .cloned()
            .collect();
        let missing: Vec<String> = texts
            .iter()
            .filter(|t| !have.contains(&catalogue_id(t)))
            .map(|t| format!("{} = {t}", catalogue_id(t)))
            .collect();
        let stale: Vec<&String> = have.difference(&wanted).collect();
        assert!(
            missing.is_empty(),
            "{l}: {} catalogue texts untranslated:\n{}",
            missing.len(),
            missing.join("\n")
        );
        assert!(
            stale.is_empty(),
            "{l}: translations of no catalogue text: {stale:?}"
        );
    }
}
