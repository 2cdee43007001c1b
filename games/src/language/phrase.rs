//! What a game or the assistant says, before it is put into a language.

use serde::{Deserialize, Serialize};

/// One line of text for a person: a message of the Fluent files (its id and its values), put into
/// a language where it is shown ([`super::Translations::phrase`]). In a recording it is kept as
/// the id and the values (a scene of version 3 or later); a line of an older recording is the
/// English words themselves ([`Phrase::Words`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Phrase {
    /// A message and the values its placeables take.
    Message {
        /// The message's id (`clock-reach`).
        id: String,
        /// Its values, by placeable name, in the order they were given.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        args: Vec<(String, PhraseArg)>,
    },
    /// Words already in a language (lines of recordings older than scene version 3).
    Words(String),
}

/// A value of a [`Phrase`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhraseArg {
    /// A whole number (a count: plural rules choose by it).
    Count(i64),
    /// A measured value, written with `decimals` decimals in the language's way.
    Number {
        /// The value, in the unit the message names.
        value: f64,
        /// Decimals shown.
        decimals: u8,
    },
    /// Another message, put into the same language (a direction, a game's name).
    Message(String),
    /// Words that are the same in every language (a clock's `2:05`).
    Words(String),
}

impl Phrase {
    /// The message `id` with no values yet.
    pub fn new(id: &str) -> Self {
        Self::Message {
            id: id.to_owned(),
            args: Vec::new(),
        }
    }

    fn with(mut self, name: &str, arg: PhraseArg) -> Self {
        if let Self::Message { args, .. } = &mut self {
            args.push((name.to_owned(), arg));
        }
        self
    }

    /// The placeable `name` is the count `n`.
    pub fn count(self, name: &str, n: impl TryInto<i64>) -> Self {
        let n = n.try_into().unwrap_or(i64::MAX);
        self.with(name, PhraseArg::Count(n))
    }

    /// The placeable `name` is `value` with `decimals` decimals.
    pub fn number(self, name: &str, value: f64, decimals: u8) -> Self {
        self.with(name, PhraseArg::Number { value, decimals })
    }

    /// The placeable `name` is the message `id`, in the same language.
    pub fn message(self, name: &str, id: &str) -> Self {
        self.with(name, PhraseArg::Message(id.to_owned()))
    }

    /// The placeable `name` is `words`, the same in every language.
    pub fn words(self, name: &str, words: impl Into<String>) -> Self {
        self.with(name, PhraseArg::Words(words.into()))
    }

    /// The message's id (`None` for [`Phrase::Words`]).
    pub fn id(&self) -> Option<&str> {
        match self {
            Self::Message { id, .. } => Some(id),
            Self::Words(_) => None,
        }
    }

    /// The phrase in English (logs, tests, the docs).
    pub fn english(&self) -> String {
        super::phrase(super::Language::English, self)
    }
}
