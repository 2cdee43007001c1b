//! The words people read and hear, in their language: one translation layer (Fluent) for the
//! patient's screen, the games' lines, the virtual assistant and the therapist's console.
//!
//! The texts are Fluent files in `assets/locales/<code>/` (`patient.ftl`: what the patient reads
//! and hears; `console.ftl`: the therapist's console), compiled into the binary so a fresh
//! machine needs nothing beside it. English is the source; every message exists in every
//! language (a test fails on one missing). A game never formats its own words: it says *which*
//! message with which values ([`Phrase`]), and the screen that shows it translates it into the
//! language it was set to — the patient's for the patient view and the assistant's voice, the
//! therapist's for the console. A recording therefore keeps what was said, in no language, and
//! replays in any.
//!
//! The exercise parameters' catalogue (`crate::parameters`: every label, help line and choice the
//! console's forms show) keeps its English in the catalogue itself, the one place the docs are
//! written from; another language translates each of its texts in its `parameters.ftl`, under an
//! id made of the English words ([`catalogue_id`]: `cat-how-far-the-targets-are-from-the-centre`),
//! so a changed English text has no translation until it is given one again (a test lists what
//! is missing and what is stale).
//!
//! Numbers reach the messages already written in the language's way ([`Language::number`]: a
//! decimal comma in Italian), so Fluent's own number formatting (not locale-aware in
//! `fluent-bundle`) is never used for a decimal; counts stay numbers for plural rules.

mod phrase;

pub use phrase::{Phrase, PhraseArg};

use fluent_bundle::concurrent::FluentBundle;
use fluent_bundle::{FluentArgs, FluentResource, FluentValue};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// A language the texts exist in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Language {
    /// English (the source of every text).
    #[default]
    #[serde(rename = "en")]
    English,
    /// Italian (most of the seed papers' clinics are Italian).
    #[serde(rename = "it")]
    Italian,
}

impl Language {
    /// Every language, in the order a chooser lists them.
    pub const ALL: [Self; 2] = [Self::English, Self::Italian];

    /// The language's code (BCP 47: `en`, `it`), as files and flags write it.
    pub fn code(self) -> &'static str {
        match self {
            Self::English => "en",
            Self::Italian => "it",
        }
    }

    /// The language of a code (`en`, `it`; a region such as `it-IT` is accepted and ignored).
    pub fn from_code(code: &str) -> Option<Self> {
        let primary = code.split(['-', '_']).next().unwrap_or_default();
        Self::ALL
            .into_iter()
            .find(|l| l.code().eq_ignore_ascii_case(primary))
    }

    /// The language's name in itself (what a chooser shows: "English", "Italiano").
    pub fn native_name(self) -> &'static str {
        match self {
            Self::English => "English",
            Self::Italian => "Italiano",
        }
    }

    /// The espeak-ng voice that speaks it.
    pub fn voice(self) -> &'static str {
        match self {
            Self::English => "en",
            Self::Italian => "it",
        }
    }

    /// The mark between the whole and the fractional part of a decimal.
    pub fn decimal_separator(self) -> char {
        match self {
            Self::English => '.',
            Self::Italian => ',',
        }
    }

    /// `value` with `decimals` decimals in this language's way (`12.5` / `12,5`); no grouping of
    /// thousands (the values on these screens are small). Not finite: "–".
    pub fn number(self, value: f64, decimals: u8) -> String {
        if !value.is_finite() {
            return "–".into();
        }
        self.with_decimal_mark(format!("{value:.*}", usize::from(decimals)))
    }

    /// A number written the Rust way (`12.5`, by `format!` or egui) with this language's decimal
    /// mark instead of the point.
    pub fn with_decimal_mark(self, number: String) -> String {
        match self.decimal_separator() {
            '.' => number,
            mark => number.replace('.', &mark.to_string()),
        }
    }

    /// A calendar date (`2026-12-22` in English, as the records write it; `22/12/2026` in
    /// Italian). A text that is not `YYYY-MM-DD…` is returned as it is.
    pub fn date(self, iso: &str) -> String {
        let day = iso.get(..10).unwrap_or(iso);
        let parts: Vec<&str> = day.split('-').collect();
        match (self, parts.as_slice()) {
            (Self::Italian, [y, m, d]) if y.len() == 4 && m.len() == 2 && d.len() == 2 => {
                format!("{d}/{m}/{y}{}", iso.get(10..).unwrap_or_default())
            }
            _ => iso.to_owned(),
        }
    }

    /// The language's Fluent files, by name.
    fn sources(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::English => &[
                (
                    "en/patient.ftl",
                    include_str!("../../../assets/locales/en/patient.ftl"),
                ),
                (
                    "en/console.ftl",
                    include_str!("../../../assets/locales/en/console.ftl"),
                ),
                (
                    "en/report.ftl",
                    include_str!("../../../assets/locales/en/report.ftl"),
                ),
            ],
            Self::Italian => &[
                (
                    "it/patient.ftl",
                    include_str!("../../../assets/locales/it/patient.ftl"),
                ),
                (
                    "it/console.ftl",
                    include_str!("../../../assets/locales/it/console.ftl"),
                ),
                (
                    "it/report.ftl",
                    include_str!("../../../assets/locales/it/report.ftl"),
                ),
                (
                    "it/parameters.ftl",
                    include_str!("../../../assets/locales/it/parameters.ftl"),
                ),
            ],
        }
    }
}

impl std::fmt::Display for Language {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.code())
    }
}

impl std::str::FromStr for Language {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_code(s).ok_or_else(|| {
            format!(
                "unknown language `{s}`, expected one of {}",
                Self::ALL.map(Self::code).join(", ")
            )
        })
    }
}

/// One language's compiled texts.
struct Bundle {
    bundle: FluentBundle<FluentResource>,
    /// Every message id, in file order.
    ids: Vec<String>,
    /// What did not parse or load (empty for the shipped files; a test holds them to it).
    problems: Vec<String>,
}

impl Bundle {
    fn load(language: Language) -> Self {
        let id = language
            .code()
            .parse()
            .unwrap_or_else(|_| unic_langid::LanguageIdentifier::default());
        let mut bundle = FluentBundle::new_concurrent(vec![id]);
        // No Unicode isolation marks around values: egui draws them as boxes.
        bundle.set_use_isolating(false);
        let mut ids = Vec::new();
        let mut problems = Vec::new();
        for (name, source) in language.sources() {
            let resource = match FluentResource::try_new((*source).to_owned()) {
                Ok(r) => r,
                Err((r, errors)) => {
                    problems.extend(errors.iter().map(|e| format!("{name}: {e:?}")));
                    r
                }
            };
            for entry in resource.entries() {
                if let fluent_syntax::ast::Entry::Message(m) = entry {
                    ids.push(m.id.name.to_owned());
                }
            }
            if let Err(errors) = bundle.add_resource(resource) {
                problems.extend(errors.iter().map(|e| format!("{name}: {e}")));
            }
        }
        for p in &problems {
            tracing::error!(language = language.code(), problem = %p, "translation file");
        }
        Self {
            bundle,
            ids,
            problems,
        }
    }

    fn format(&self, id: &str, args: Option<&FluentArgs<'_>>) -> Option<String> {
        let pattern = self.bundle.get_message(id)?.value()?;
        let mut errors = Vec::new();
        let text = self.bundle.format_pattern(pattern, args, &mut errors);
        Some(text.into_owned())
    }
}

/// Every language's texts, loaded once.
pub struct Translations {
    bundles: Vec<(Language, Bundle)>,
}

impl std::fmt::Debug for Translations {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Translations")
            .field(
                "languages",
                &self.bundles.iter().map(|(l, _)| *l).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl Translations {
    /// The texts of every language (parsed on the first call).
    pub fn get() -> &'static Self {
        static TRANSLATIONS: OnceLock<Translations> = OnceLock::new();
        TRANSLATIONS.get_or_init(|| Self {
            bundles: Language::ALL.map(|l| (l, Bundle::load(l))).into(),
        })
    }

    fn bundle(&self, language: Language) -> Option<&Bundle> {
        self.bundles
            .iter()
            .find(|(l, _)| *l == language)
            .map(|(_, b)| b)
    }

    /// The message `id` in `language` with no arguments. One missing there falls back to
    /// English, then to the id itself in brackets (and a test fails on either).
    pub fn text(&self, language: Language, id: &str) -> String {
        self.format(language, id, None)
    }

    /// A phrase (a message with its values) in `language`.
    pub fn phrase(&self, language: Language, phrase: &Phrase) -> String {
        match phrase {
            Phrase::Words(words) => words.clone(),
            Phrase::Message { id, args } => {
                let mut fluent = FluentArgs::new();
                for (name, arg) in args {
                    let value = match arg {
                        PhraseArg::Count(n) => FluentValue::from(*n),
                        PhraseArg::Number { value, decimals } => {
                            FluentValue::from(language.number(*value, *decimals))
                        }
                        PhraseArg::Message(inner) => FluentValue::from(self.text(language, inner)),
                        PhraseArg::Words(w) => FluentValue::from(w.clone()),
                    };
                    fluent.set(name.clone(), value);
                }
                self.format(language, id, Some(&fluent))
            }
        }
    }

    fn format(&self, language: Language, id: &str, args: Option<&FluentArgs<'_>>) -> String {
        [language, Language::English]
            .into_iter()
            .find_map(|l| self.bundle(l)?.format(id, args))
            .unwrap_or_else(|| format!("[{id}]"))
    }

    /// Every message id of `language`, in file order.
    pub fn ids(&self, language: Language) -> &[String] {
        self.bundle(language).map_or(&[], |b| &b.ids)
    }

    /// What did not parse or load in `language`'s files (nothing, for the shipped ones).
    pub fn problems(&self, language: Language) -> &[String] {
        self.bundle(language).map_or(&[], |b| &b.problems)
    }
}

/// The id under which a language other than English translates a text of the parameters'
/// catalogue: `cat-` and its English words, lower case, joined by dashes (every character that
/// is not an ASCII letter or digit a dash).
pub fn catalogue_id(english: &str) -> String {
    let mut id = String::from("cat");
    let mut dash = true;
    for c in english.chars() {
        if c.is_ascii_alphanumeric() {
            if dash {
                id.push('-');
            }
            id.push(c.to_ascii_lowercase());
            dash = false;
        } else {
            dash = true;
        }
    }
    id
}

/// A text of the parameters' catalogue (a label, a help line, a choice) in `language`: the
/// catalogue's English itself, or its translation ([`catalogue_id`]); English where one is
/// missing (a test fails on it).
pub fn catalogue_text(language: Language, english: &str) -> String {
    if language == Language::English {
        return english.to_owned();
    }
    Translations::get()
        .bundle(language)
        .and_then(|b| b.format(&catalogue_id(english), None))
        .unwrap_or_else(|| english.to_owned())
}

/// The message `id` in `language` (see [`Translations::text`]).
pub fn text(language: Language, id: &str) -> String {
    Translations::get().text(language, id)
}

/// The message `id` in `language` (English where that language lacks it), or `None` where no
/// language has it: for names made at run time (an indicator's parts), which have words of their
/// own to fall back on.
pub fn text_if_known(language: Language, id: &str) -> Option<String> {
    let t = Translations::get();
    [language, Language::English]
        .into_iter()
        .find_map(|l| t.bundle(l)?.format(id, None))
}

/// A phrase in `language` (see [`Translations::phrase`]).
pub fn phrase(language: Language, phrase: &Phrase) -> String {
    Translations::get().phrase(language, phrase)
}

#[cfg(test)]
mod tests;
