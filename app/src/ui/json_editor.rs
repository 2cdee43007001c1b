//! The console's parameter editor: an exercise's parameters as their JSON value in a grid, one
//! widget per field (a drag value for a number, a check box for a switch, a text field, a row for
//! a list), nested tables under their name, the field that failed validation marked.

use egui::{Color32, RichText, Ui};

/// Edits the fields of a JSON object in a two-column grid; returns whether anything changed.
pub(crate) fn edit_object(
    ui: &mut Ui,
    map: &mut serde_json::Map<String, serde_json::Value>,
    invalid: Option<&str>,
    prefix: &str,
) -> bool {
    let mut changed = false;
    for (key, value) in map.iter_mut() {
        if key == "game" {
            continue;
        }
        let bad = invalid == Some(key.as_str());
        let label = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let text = if bad {
            RichText::new(&label)
                .color(Color32::from_rgb(200, 40, 40))
                .strong()
        } else {
            RichText::new(&label)
        };
        let label_id = ui.label(text).id;
        if let serde_json::Value::Object(inner) = value {
            ui.end_row();
            changed |= edit_object(ui, inner, invalid, &label);
            continue;
        }
        changed |= edit_value(ui, value, &label, label_id);
        ui.end_row();
    }
    changed
}

pub(crate) fn edit_value(
    ui: &mut Ui,
    value: &mut serde_json::Value,
    id: &str,
    label: egui::Id,
) -> bool {
    use serde_json::Value;
    match value {
        Value::Bool(b) => ui.checkbox(b, "").labelled_by(label).changed(),
        Value::Number(n) => {
            if let Some(i) = n.as_u64() {
                let mut v = i;
                let r = ui
                    .add(egui::DragValue::new(&mut v).speed(0.1))
                    .labelled_by(label);
                if r.changed() {
                    *value = Value::from(v);
                    return true;
                }
                false
            } else {
                let mut v = n.as_f64().unwrap_or(0.0);
                let speed = (v.abs() * 0.01).max(1e-4);
                let r = ui
                    .add(egui::DragValue::new(&mut v).speed(speed).max_decimals(5))
                    .labelled_by(label);
                if r.changed() {
                    *value = serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number);
                    return true;
                }
                false
            }
        }
        Value::String(s) => ui
            .add(egui::TextEdit::singleline(s).id_salt(id))
            .labelled_by(label)
            .changed(),
        Value::Array(items) => {
            let mut changed = false;
            ui.horizontal(|ui| {
                for (i, item) in items.iter_mut().enumerate() {
                    changed |= edit_value(ui, item, &format!("{id}[{i}]"), label);
                }
            });
            changed
        }
        Value::Null | Value::Object(_) => {
            ui.label("—");
            false
        }
    }
}
