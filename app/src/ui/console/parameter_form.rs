//! An exercise's parameters as the therapist sets them, built from the games' catalogue
//! (`rehab_games::parameters`): by group (*Task*, *Help from the robot*, *Feel*, *Safety*), each
//! with its clinical label, its help on hover, its value in the unit a clinician reads (cm, °, %)
//! and a widget that fits (a slider over its range, a stepper for a count, a list for a choice,
//! a box for a switch); the engineering parameters under *Advanced*, collapsed, and locked while a
//! session runs. The exercise stays as its JSON table in SI: the form converts on the way in and
//! out. A field the catalogue does not describe (none should: a test holds every field to an
//! entry) is still shown, by its code name, under *Advanced*.

use egui::{Color32, RichText, Ui};
use rehab_games::game::GameKind;
use rehab_games::parameters::{Parameter, ParameterGroup, parameters, undescribed};
use serde_json::Value;

/// The value at `path` (`a.b` for a nested table).
fn slot<'a>(table: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    path.split('.').try_fold(table, |v, key| v.get_mut(key))
}

/// Draws the form of `kind`'s exercise `table`; `invalid`: the field that failed validation
/// (marked); `running`: a session runs (Advanced is locked); the groups' headings in `language`.
/// Returns whether a value changed.
pub(super) fn parameter_form(
    ui: &mut Ui,
    kind: GameKind,
    table: &mut Value,
    invalid: Option<&str>,
    running: bool,
    language: rehab_games::language::Language,
) -> bool {
    use crate::ui::tr;
    let mut changed = false;
    let list = parameters(kind);
    for group in ParameterGroup::ALL {
        if group == ParameterGroup::Advanced {
            continue;
        }
        let members: Vec<&Parameter> = list.iter().filter(|p| p.group == group).collect();
        if members.is_empty() {
            continue;
        }
        ui.label(RichText::new(tr(language, group.message_id())).strong());
        changed |= grid(ui, group.title(), &members, table, invalid, language);
    }
    let advanced: Vec<&Parameter> = list
        .iter()
        .filter(|p| p.group == ParameterGroup::Advanced)
        .collect();
    let others = undescribed(kind, table);
    if advanced.is_empty() && others.is_empty() {
        return changed;
    }
    // Open by itself when the field that failed is in it, so the therapist sees why.
    let failed_inside = invalid.is_some_and(|f| {
        others.iter().any(|o| o.as_str() == f) || advanced.iter().any(|p| p.names_field(f))
    });
    let title = tr(
        language,
        if running {
            "group-advanced-locked"
        } else {
            "group-advanced"
        },
    );
    egui::CollapsingHeader::new(RichText::new(title).strong())
        .id_salt("advanced parameters")
        .default_open(false)
        .open(failed_inside.then_some(true))
        .show(ui, |ui| {
            ui.add_enabled_ui(!running, |ui| {
                changed |= grid(ui, "Advanced", &advanced, table, invalid, language);
                if !others.is_empty()
                    && let Some(map) = table.as_object_mut()
                {
                    egui::Grid::new("undescribed parameters")
                        .num_columns(2)
                        .show(ui, |ui| {
                            for path in &others {
                                if let Some(v) = map.get_mut(path.as_str()) {
                                    let id = ui.label(path.as_str()).id;
                                    changed |= crate::ui::json_editor::edit_value(ui, v, path, id);
                                    ui.end_row();
                                }
                            }
                        });
                }
            });
        });
    changed
}

fn grid(
    ui: &mut Ui,
    id: &str,
    members: &[&Parameter],
    table: &mut Value,
    invalid: Option<&str>,
    language: rehab_games::language::Language,
) -> bool {
    let mut changed = false;
    egui::Grid::new(("parameter group", id))
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            for p in members {
                let Some(value) = slot(table, p.path) else {
                    continue;
                };
                let bad =
                    invalid.is_some_and(|f| f == p.path || p.path.rsplit('.').next() == Some(f));
                let text = RichText::new(p.label_in(language));
                let text = if bad {
                    text.color(Color32::from_rgb(200, 40, 40)).strong()
                } else {
                    text
                };
                let help = match p.range_text_in(language) {
                    Some(r) => format!("{} ({r})", p.help_in(language)),
                    None => p.help_in(language),
                };
                let label = ui.label(text).on_hover_text(help).id;
                changed |= widget(ui, p, value, label, language);
                ui.label(RichText::new(p.unit.symbol()).weak());
                ui.end_row();
            }
        });
    changed
}

/// The widget of one parameter, in its shown unit.
fn widget(
    ui: &mut Ui,
    p: &Parameter,
    value: &mut Value,
    label: egui::Id,
    language: rehab_games::language::Language,
) -> bool {
    let per_si = p.unit.per_si();
    match value {
        Value::String(s) if !p.choices.is_empty() => {
            let mut chosen = s.clone();
            egui::ComboBox::from_id_salt(("choice", p.path))
                .selected_text(p.choice_label_in(language, s))
                .show_ui(ui, |ui| {
                    for (v, l) in p.choices {
                        let shown = rehab_games::language::catalogue_text(language, l);
                        ui.selectable_value(&mut chosen, (*v).to_owned(), shown);
                    }
                })
                .response
                .labelled_by(label);
            if chosen != *s {
                *s = chosen;
                return true;
            }
            false
        }
        Value::Bool(b) => ui.checkbox(b, "").labelled_by(label).changed(),
        // A count: the editor's stepper.
        Value::Number(n) if n.is_u64() => {
            crate::ui::json_editor::edit_value(ui, value, p.path, label)
        }
        Value::Number(_) => number_field(ui, p, value, label, language),
        Value::Array(items) if items.iter().all(Value::is_number) => {
            let mut changed = false;
            ui.horizontal(|ui| {
                for item in items.iter_mut() {
                    if item.is_u64() {
                        changed |= crate::ui::json_editor::edit_value(ui, item, p.path, label);
                        continue;
                    }
                    let mut shown = item.as_f64().unwrap_or(0.0) * per_si;
                    let r = ui
                        .add(
                            egui::DragValue::new(&mut shown)
                                .speed(0.1)
                                .max_decimals(3)
                                .custom_formatter(decimal_in(language))
                                .custom_parser(parse_decimal),
                        )
                        .labelled_by(label);
                    if r.changed() {
                        *item = serde_json::Number::from_f64(shown / per_si)
                            .map_or(Value::Null, Value::Number);
                        changed = true;
                    }
                }
            });
            changed
        }
        other => crate::ui::json_editor::edit_value(ui, other, p.path, label),
    }
}

/// A measured value's field: a slider over its range (a value typed beyond it is kept, and
/// refused with the bound), or a drag field where it has none; in `p`'s shown unit.
fn number_field(
    ui: &mut Ui,
    p: &Parameter,
    value: &mut Value,
    label: egui::Id,
    language: rehab_games::language::Language,
) -> bool {
    let per_si = p.unit.per_si();
    let mut shown = value.as_f64().unwrap_or(0.0) * per_si;
    let r = match p.range {
        // A slider over the range; a value typed beyond it is kept (and refused with
        // the bound), never silently clamped.
        Some((lo, hi)) => ui.add(
            egui::Slider::new(&mut shown, lo * per_si..=hi * per_si)
                .clamping(egui::SliderClamping::Never)
                .max_decimals(4)
                .custom_formatter(decimal_in(language))
                .custom_parser(parse_decimal),
        ),
        None => ui.add(
            egui::DragValue::new(&mut shown)
                .max_decimals(4)
                .custom_formatter(decimal_in(language))
                .custom_parser(parse_decimal),
        ),
    }
    .labelled_by(label);
    if r.changed() {
        *value = serde_json::Number::from_f64(shown / per_si).map_or(Value::Null, Value::Number);
        return true;
    }
    false
}

/// A value field's number as `language` writes it (egui's own formatting, then its decimal
/// mark: `14,0` in Italian).
fn decimal_in(
    language: rehab_games::language::Language,
) -> impl Fn(f64, std::ops::RangeInclusive<usize>) -> String {
    move |value, decimals| {
        language.with_decimal_mark(egui::emath::format_with_decimals_in_range(value, decimals))
    }
}

/// A number typed with either decimal mark (`12.5` or `12,5`).
fn parse_decimal(text: &str) -> Option<f64> {
    text.trim().replace(',', ".").parse().ok()
}
