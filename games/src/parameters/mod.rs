//! Exercise parameters as a clinician reads them: for every field of every exercise type, a label,
//! a one-line help, the unit it is shown in, its range, and the group the therapist looks for it
//! in (*Task*, *Help from the robot*, *Feel*, *Safety*, and the engineering ones under
//! *Advanced*). One place: the console builds its forms from it and `docs/exercise_parameters.md`
//! is written from it ([`markdown`]; a test fails when the file is stale); a test holds every
//! range to the bound `validate` enforces, and every field of every exercise to an entry here.
//!
//! Values stay in SI in the files and the games (m, s, N, kg, rad); a [`Unit`] only says how a
//! person reads one (a reach of 0.14 m as 14 cm, an angle in degrees, a fraction in per cent).
//!
//! Difficulty presets ([`difficulty`]): easy / medium / hard per game, each a few parameters set
//! at once (the console shows which).

// A table, one parameter a line: rustfmt would give each five.
#[rustfmt::skip]
mod catalogue;

pub use catalogue::{difficulty, parameters};

use crate::game::GameKind;
use crate::language::{Language, Phrase, catalogue_text, phrase};
use serde::Serialize;

/// Where a parameter is shown, in the order the console shows the groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterGroup {
    /// What the patient does: targets, reach, repetitions, time.
    Task,
    /// Help from the robot: assistance level, guidance, adaptation.
    Help,
    /// What the patient feels: walls, weights, surfaces.
    Feel,
    /// Force and speed limits (within the device's own).
    Safety,
    /// Engineering: time step, coupling gains, proxy radius, seeds. Collapsed; never editable
    /// while a session runs.
    Advanced,
}

impl ParameterGroup {
    /// Every group, in the console's order.
    pub const ALL: [Self; 5] = [
        Self::Task,
        Self::Help,
        Self::Feel,
        Self::Safety,
        Self::Advanced,
    ];

    /// The group's heading in the translation files (`group-task`, …).
    pub fn message_id(self) -> &'static str {
        match self {
            Self::Task => "group-task",
            Self::Help => "group-help",
            Self::Feel => "group-feel",
            Self::Safety => "group-safety",
            Self::Advanced => "group-advanced",
        }
    }

    /// The group's heading (English: the docs).
    pub fn title(self) -> &'static str {
        match self {
            Self::Task => "Task",
            Self::Help => "Help from the robot",
            Self::Feel => "Feel",
            Self::Safety => "Safety",
            Self::Advanced => "Advanced",
        }
    }
}

/// How a person reads a value stored in SI: the unit's symbol and the factor from SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// A count or a plain number.
    None,
    /// A length, shown in cm.
    Centimetre,
    /// A small length, shown in mm.
    Millimetre,
    /// A time, s.
    Second,
    /// A speed, shown in cm/s.
    CentimetrePerSecond,
    /// An acceleration, shown in cm/s².
    CentimetrePerSecondSquared,
    /// A force, N.
    Newton,
    /// A stiffness, N/m.
    NewtonPerMetre,
    /// A damping, N·s/m.
    NewtonSecondPerMetre,
    /// A mass, kg.
    Kilogram,
    /// An angle stored in rad, shown in degrees.
    Degree,
    /// A fraction stored 0–1, shown in per cent.
    Percent,
    /// A rate, 1/s.
    PerSecond,
    /// Times a reference (a multiplier).
    Times,
}

impl Unit {
    /// The symbol shown after a value ("" for none).
    pub fn symbol(self) -> &'static str {
        match self {
            Self::None => "",
            Self::Centimetre => "cm",
            Self::Millimetre => "mm",
            Self::Second => "s",
            Self::CentimetrePerSecond => "cm/s",
            Self::CentimetrePerSecondSquared => "cm/s²",
            Self::Newton => "N",
            Self::NewtonPerMetre => "N/m",
            Self::NewtonSecondPerMetre => "N·s/m",
            Self::Kilogram => "kg",
            Self::Degree => "°",
            Self::Percent => "%",
            Self::PerSecond => "1/s",
            Self::Times => "×",
        }
    }

    /// The shown value per SI unit (100 for cm).
    pub fn per_si(self) -> f64 {
        match self {
            Self::Centimetre | Self::CentimetrePerSecond | Self::CentimetrePerSecondSquared => {
                100.0
            }
            Self::Millimetre => 1000.0,
            Self::Percent => 100.0,
            Self::Degree => 180.0 / std::f64::consts::PI,
            _ => 1.0,
        }
    }

    /// `si` as shown, with its unit ("14 cm").
    pub fn show(self, si: f64) -> String {
        self.show_in(Language::English, si)
    }

    /// `si` as [`Self::show`] writes it, in `language`'s way (a decimal comma in Italian).
    pub fn show_in(self, language: Language, si: f64) -> String {
        let shown = si * self.per_si();
        let number = language.with_decimal_mark(format_number(shown));
        match self {
            Self::None => number,
            Self::Times => format!("{number}×"),
            Self::Percent | Self::Degree => format!("{number}{}", self.symbol()),
            _ => format!("{number} {}", self.symbol()),
        }
    }
}

/// A number as a person writes it: at most four significant digits, no trailing zeros.
fn format_number(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let magnitude = if x == 0.0 {
        0
    } else {
        x.abs().log10().floor() as i32
    };
    let decimals = (3 - magnitude).clamp(0, 6) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// One parameter of an exercise type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Parameter {
    /// The field in the exercise's table: `rounds`, or `arm.side` inside a nested table.
    pub path: &'static str,
    /// Its name for a clinician.
    pub label: &'static str,
    /// One line of help: what it changes for the patient.
    pub help: &'static str,
    /// How it is shown.
    pub unit: Unit,
    /// The range `validate` accepts, SI (each component of a list); `None`: any value the type
    /// takes (a choice, a switch, a seed).
    pub range: Option<(f64, f64)>,
    /// The group it is shown in.
    pub group: ParameterGroup,
    /// For a choice: each value as the file writes it, with its label.
    pub choices: &'static [(&'static str, &'static str)],
}

impl Parameter {
    /// The range in clinical words: "between 2 cm and 40 cm".
    pub fn range_text(&self) -> Option<String> {
        self.range_text_in(Language::English)
    }

    /// The range in clinical words in `language` ("tra 2 cm e 40 cm").
    pub fn range_text_in(&self, language: Language) -> Option<String> {
        self.range.map(|(lo, hi)| {
            let range = Phrase::new("parameter-range")
                .words("low", self.unit.show_in(language, lo))
                .words("high", self.unit.show_in(language, hi));
            phrase(language, &range)
        })
    }

    /// Why `si` is refused, in clinical words ("Reach must be between 2 cm and 40 cm (50 cm
    /// was set)"); `None` when it is within the range.
    pub fn out_of_range(&self, si: f64) -> Option<String> {
        self.out_of_range_in(Language::English, si)
    }

    /// Why `si` is refused, in clinical words in `language`.
    pub fn out_of_range_in(&self, language: Language, si: f64) -> Option<String> {
        let (lo, hi) = self.range?;
        if si.is_finite() && (lo..=hi).contains(&si) {
            return None;
        }
        let refused = Phrase::new("parameter-refused")
            .words("label", self.label_in(language))
            .words("range", self.range_text_in(language).unwrap_or_default())
            .words("value", self.unit.show_in(language, si));
        Some(phrase(language, &refused))
    }

    /// The label in `language` (the catalogue's English, or its translation).
    pub fn label_in(&self, language: Language) -> String {
        catalogue_text(language, self.label)
    }

    /// The help line in `language`.
    pub fn help_in(&self, language: Language) -> String {
        catalogue_text(language, self.help)
    }

    /// Whether a validation error's `field` is this parameter (a nested table's errors name
    /// the field without its table: `upper_arm_length` for `arm.upper_arm_length`).
    pub fn names_field(&self, field: &str) -> bool {
        self.path == field || self.path.rsplit('.').next() == Some(field)
    }

    /// The label of a choice's value, or the value itself.
    pub fn choice_label(&self, value: &str) -> String {
        self.choice_label_in(Language::English, value)
    }

    /// The label of a choice's value in `language`, or the value itself.
    pub fn choice_label_in(&self, language: Language, value: &str) -> String {
        self.choices
            .iter()
            .find(|(v, _)| *v == value)
            .map_or_else(|| value.to_owned(), |(_, l)| catalogue_text(language, l))
    }
}

/// The parameter at `path` of `kind`'s exercises.
pub fn parameter(kind: GameKind, path: &str) -> Option<&'static Parameter> {
    parameters(kind).iter().find(|p| p.path == path)
}

/// Every leaf field of `table` (an exercise's table as JSON; nested tables walked, as `a.b`
/// paths) that `kind`'s catalogue lacks: none, for the exercises this crate defines.
pub fn undescribed(kind: GameKind, table: &serde_json::Value) -> Vec<String> {
    fn walk(kind: GameKind, table: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        let serde_json::Value::Object(map) = table else {
            return;
        };
        for (key, value) in map {
            if key == "game" {
                continue;
            }
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            if value.is_object() {
                walk(kind, value, &path, out);
            } else if parameter(kind, &path).is_none() {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(kind, table, "", &mut out);
    out
}

/// How hard a difficulty preset makes a game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Difficulty {
    /// For a first session or a severely impaired arm.
    Easy,
    /// The seeds' defaults or near them.
    Medium,
    /// For a patient who finds medium easy.
    Hard,
}

impl Difficulty {
    /// The three levels.
    pub const ALL: [Self; 3] = [Self::Easy, Self::Medium, Self::Hard];

    /// Its name on a button.
    pub fn label(self) -> &'static str {
        match self {
            Self::Easy => "Easy",
            Self::Medium => "Medium",
            Self::Hard => "Hard",
        }
    }

    /// The level's name in the translation files (`difficulty-easy`, …).
    pub fn message_id(self) -> &'static str {
        match self {
            Self::Easy => "difficulty-easy",
            Self::Medium => "difficulty-medium",
            Self::Hard => "difficulty-hard",
        }
    }
}

/// A value a difficulty preset sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PresetValue {
    /// A number (SI).
    Number(f64),
    /// A whole number.
    Count(u32),
    /// A choice, as the file writes it.
    Choice(&'static str),
}

impl PresetValue {
    /// As the exercise's JSON value.
    pub fn to_json(self) -> serde_json::Value {
        match self {
            Self::Number(x) => serde_json::Number::from_f64(x)
                .map_or(serde_json::Value::Null, serde_json::Value::Number),
            Self::Count(n) => serde_json::Value::from(n),
            Self::Choice(s) => serde_json::Value::from(s),
        }
    }
}

/// Sets `level`'s parameters of `kind` in `exercise` (its table as JSON); returns the paths it
/// set (what the console shows), or an error naming a path the table does not have.
pub fn apply_difficulty(
    exercise: &mut serde_json::Value,
    kind: GameKind,
    level: Difficulty,
) -> Result<Vec<&'static str>, String> {
    let mut set = Vec::new();
    for (path, value) in difficulty(kind, level) {
        let slot = path
            .split('.')
            .try_fold(&mut *exercise, |v, key| v.get_mut(key))
            .ok_or_else(|| format!("{} has no parameter `{path}`", kind.as_str()))?;
        *slot = value.to_json();
        set.push(*path);
    }
    Ok(set)
}

/// What `level` sets of `kind`, as a therapist reads it ("Reach 10 cm, Rounds 1").
pub fn difficulty_text(kind: GameKind, level: Difficulty) -> String {
    difficulty_text_in(Language::English, kind, level)
}

/// What `level` sets of `kind`, in `language` ("Ampiezza 10 cm, Giri 1").
pub fn difficulty_text_in(language: Language, kind: GameKind, level: Difficulty) -> String {
    difficulty(kind, level)
        .iter()
        .map(|(path, v)| {
            let p = parameter(kind, path);
            let shown = match (v, p) {
                (PresetValue::Number(x), Some(p)) => p.unit.show_in(language, *x),
                (PresetValue::Choice(c), Some(p)) => p.choice_label_in(language, c),
                (PresetValue::Count(n), _) => n.to_string(),
                (PresetValue::Number(x), None) => x.to_string(),
                (PresetValue::Choice(c), None) => (*c).to_owned(),
            };
            let label = p.map_or_else(|| (*path).to_owned(), |p| p.label_in(language));
            format!("{label} {shown}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every exercise type's parameters and difficulty presets as Markdown tables (what
/// `docs/exercise_parameters.md` holds).
pub fn markdown() -> String {
    use std::fmt::Write as _;
    let mut out = String::from(
        "# Exercise parameters\n\nWritten from `games/src/parameters` (the console's forms read \
         the same): each exercise type's parameters as the console shows them, by group, with \
         the range each accepts. Files keep SI units (m, s, N, kg, rad). Regenerate with \
         `REHAB_BLESS=1 cargo test -p rehab-games parameters`.\n",
    );
    for kind in GameKind::ALL {
        let list = parameters(kind);
        if list.is_empty() {
            continue;
        }
        let _ = write!(
            out,
            "\n## `{}`\n\n| group | parameter | field | unit | range | what |\n|---|---|---|---|---|---|\n",
            kind.as_str()
        );
        for group in ParameterGroup::ALL {
            for p in list.iter().filter(|p| p.group == group) {
                let range = p.range_text().unwrap_or_else(|| {
                    if p.choices.is_empty() {
                        "—".into()
                    } else {
                        p.choices
                            .iter()
                            .map(|(v, _)| format!("`{v}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                });
                let _ = writeln!(
                    out,
                    "| {} | {} | `{}` | {} | {range} | {} |",
                    group.title(),
                    p.label,
                    p.path,
                    p.unit.symbol(),
                    p.help
                );
            }
        }
        for level in Difficulty::ALL {
            let set = difficulty(kind, level);
            if set.is_empty() {
                continue;
            }
            let _ = writeln!(
                out,
                "\n*{}*: {}.",
                level.label(),
                difficulty_text(kind, level)
            );
        }
    }
    out
}

#[cfg(test)]
mod tests;
