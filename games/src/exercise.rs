//! Exercise configuration: one serde type for every game's parameters, validated, loadable from
//! TOML (presets in `assets/exercises/`). The `game` key selects the game:
//!
//! ```toml
//! game = "clock"
//! layout = "planar"
//! rounds = 2
//! ```

use crate::activity::Activity;
use crate::clock::ConfigError;
use crate::game::{Game, GameKind};
use crate::plan::{PlanSession, SessionPlan};
use crate::therapy::{TeachConfig, TeachSession};
use serde::de::Error as _;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// An exercise: which game, with its parameters. In a file, one table whose `game` key selects the
/// game (`game = "clock"`), whichever variant holds it.
#[derive(Debug, Clone, PartialEq)]
pub enum Exercise {
    /// A game or exercise type (what a plan can hold too).
    Activity(Activity),
    /// Learning mode: teach a path by moving the limb.
    Teach(TeachConfig),
    /// A session plan: cycles of activities with rests.
    Plan(SessionPlan),
}

/// The two exercises a plan cannot hold, as their files write them.
#[derive(Serialize, Deserialize)]
#[serde(tag = "game", rename_all = "snake_case")]
enum Outer<T, P> {
    Teach(T),
    Plan(P),
}

impl Serialize for Exercise {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Activity(a) => a.serialize(serializer),
            Self::Teach(t) => Outer::<_, &SessionPlan>::Teach(t).serialize(serializer),
            Self::Plan(p) => Outer::<&TeachConfig, _>::Plan(p).serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for Exercise {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        // The table is read once into a value, then into the variant its `game` key names: the
        // errors stay those of the variant's own fields.
        let value = serde_json::Value::deserialize(deserializer)?;
        let game = value.get("game").and_then(serde_json::Value::as_str);
        match game.map(GameKind::from_name) {
            None => Err(D::Error::missing_field("game")),
            Some(None) => Err(D::Error::custom(format!(
                "unknown game `{}`, expected one of {}",
                game.unwrap_or_default(),
                GameKind::ALL.map(GameKind::as_str).join(", ")
            ))),
            Some(Some(GameKind::Teach | GameKind::Plan)) => {
                Outer::<TeachConfig, SessionPlan>::deserialize(value)
                    .map(|o| match o {
                        Outer::Teach(t) => Self::Teach(t),
                        Outer::Plan(p) => Self::Plan(p),
                    })
                    .map_err(D::Error::custom)
            }
            Some(Some(_)) => Activity::deserialize(value)
                .map(Self::Activity)
                .map_err(D::Error::custom),
        }
    }
}

/// Errors loading an exercise.
#[derive(Debug, thiserror::Error)]
pub enum ExerciseError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The TOML is malformed or does not match.
    #[error("{path}: {message}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Cause, with line and column.
        message: String,
    },
    /// A value is out of range.
    #[error("{path}: {source}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// Which field.
        source: ConfigError,
    },
}

impl Exercise {
    /// Parses and validates TOML; `path` names the source in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ExerciseError> {
        let exercise: Self = toml::from_str(text).map_err(|e| ExerciseError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        exercise
            .validate()
            .map_err(|source| ExerciseError::Invalid {
                path: path.to_owned(),
                source,
            })?;
        Ok(exercise)
    }

    /// Reads a file.
    pub fn from_file(path: &Path) -> Result<Self, ExerciseError> {
        let text = std::fs::read_to_string(path).map_err(|source| ExerciseError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::Activity(a) => a.validate(),
            Self::Teach(c) => c.validate(),
            Self::Plan(p) => p.validate(),
        }
    }

    /// Which game.
    pub fn kind(&self) -> GameKind {
        match self {
            Self::Activity(a) => a.kind(),
            Self::Teach(_) => GameKind::Teach,
            Self::Plan(_) => GameKind::Plan,
        }
    }

    /// The game's name, as the recordings and the records write it.
    pub fn name(&self) -> &'static str {
        self.kind().as_str()
    }

    /// Builds the game (validating it).
    pub fn start(&self) -> Result<Box<dyn Game>, ConfigError> {
        Ok(match self {
            Self::Activity(a) => a.start()?,
            Self::Teach(c) => Box::new(TeachSession::new(*c)?),
            Self::Plan(p) => Box::new(PlanSession::new(p.clone())?),
        })
    }

    /// The patient's arm as the exercise gives it (the drinking and wiping tasks' `[arm]`), if it
    /// does.
    pub fn arm(&self) -> Option<crate::body::ArmGeometry> {
        match self.activity()? {
            Activity::Drinking(c) => Some(c.arm.clone()),
            Activity::Wiping(c) => Some(c.arm.clone()),
            _ => None,
        }
    }

    /// The activity, if this is one (not teaching, not a plan).
    pub fn activity(&self) -> Option<&Activity> {
        match self {
            Self::Activity(a) => Some(a),
            _ => None,
        }
    }
}

impl From<Activity> for Exercise {
    fn from(a: Activity) -> Self {
        Self::Activity(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_preset_loads() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                Exercise::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
                n += 1;
            }
        }
        assert!(n >= 7, "{n} presets");
    }

    #[test]
    fn nested_tables_and_bad_gains_are_checked() {
        let e = Exercise::from_toml(
            "game = \"drinking\"\n[arm]\nside = \"left\"\nupper_arm_length = 0.9",
            Path::new("d.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("upper_arm_length = 0.9"), "{e}");
        let e = Exercise::from_toml(
            "game = \"maze\"\ncoupling_stiffness = 90000.0",
            Path::new("m.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("coupling_stiffness = 90000"), "{e}");
        // The clock's target count follows its layout (8 planar, 4 in 3D): zero reaches is
        // `rounds = 0`.
        let e = Exercise::from_toml("game = \"clock\"\nrounds = 0", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.toml") && e.contains("rounds = 0"), "{e}");
    }

    #[test]
    fn errors_name_file_and_field() {
        let e = Exercise::from_toml("game = \"clock\"\nreach = -0.1", Path::new("x.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.toml") && e.contains("reach = -0.1"), "{e}");
        let e = Exercise::from_toml("game = \"darts\"", Path::new("y.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("y.toml") && e.contains("darts"), "{e}");
    }
}
