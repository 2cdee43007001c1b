//! Exercise configuration: one serde type for every game's parameters, validated, loadable from
//! TOML (presets in `assets/exercises/`). The `game` key selects the game:
//!
//! ```toml
//! game = "clock"
//! layout = "planar"
//! rounds = 2
//! ```

use crate::circle::CircleConfig;
use crate::clock::{ClockConfig, ConfigError};
use crate::drinking::DrinkingConfig;
use crate::maze::MazeConfig;
use crate::plan::SessionPlan;
use crate::therapy::{
    DiagnosticsConfig, IsokineticConfig, IsometricConfig, IsotonicConfig, PathExerciseConfig,
    TeachConfig,
};
use crate::wiping::WipingConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// An exercise: which game, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "game", rename_all = "snake_case")]
pub enum Exercise {
    /// The clock game.
    Clock(ClockConfig),
    /// The circle-drawing assessment.
    Circle(CircleConfig),
    /// The maze.
    Maze(MazeConfig),
    /// The drinking task.
    Drinking(DrinkingConfig),
    /// Wiping the table.
    Wiping(WipingConfig),
    /// Isometric: push against a fixed handle to a target force.
    Isometric(IsometricConfig),
    /// Isokinetic: the handle moves at a constant speed while pushed.
    Isokinetic(IsokineticConfig),
    /// Isotonic: move against a constant load.
    Isotonic(IsotonicConfig),
    /// Passive, active-assisted or active along a (taught) path.
    Path(PathExerciseConfig),
    /// Learning mode: teach a path by moving the limb.
    Teach(TeachConfig),
    /// A session plan: cycles of exercises with rests.
    Plan(SessionPlan),
    /// Diagnostics: range of motion and maximum force per direction.
    Diagnostics(DiagnosticsConfig),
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
            Self::Clock(c) => c.validate(),
            Self::Circle(c) => c.validate(),
            Self::Maze(c) => c.validate(),
            Self::Drinking(c) => c.validate(),
            Self::Wiping(c) => c.validate(),
            Self::Isometric(c) => c.validate(),
            Self::Isokinetic(c) => c.validate(),
            Self::Isotonic(c) => c.validate(),
            Self::Path(c) => c.validate(),
            Self::Teach(c) => c.validate(),
            Self::Plan(p) => p.validate(),
            Self::Diagnostics(c) => c.validate(),
        }
    }

    /// The game's name, as the recordings and the records write it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Clock(_) => "clock",
            Self::Circle(_) => "circle",
            Self::Maze(_) => "maze",
            Self::Drinking(_) => "drinking",
            Self::Wiping(_) => "wiping",
            Self::Isometric(_) => "isometric",
            Self::Isokinetic(_) => "isokinetic",
            Self::Isotonic(_) => "isotonic",
            Self::Path(_) => "path",
            Self::Teach(_) => "teach",
            Self::Plan(_) => "plan",
            Self::Diagnostics(_) => "diagnostics",
        }
    }

    /// Sets how many repetitions the exercise runs (a plan's repetitions per cycle): the clock's
    /// rounds of targets (rounded up), the others' repetitions; games without repetitions (maze,
    /// drinking, wiping, teaching, plans) are left as they are.
    pub fn set_repetitions(&mut self, n: u32) {
        let n = n.max(1);
        match self {
            Self::Clock(c) => {
                let per_round = c.targets().len().max(1) as u32;
                c.rounds = n.div_ceil(per_round);
            }
            Self::Circle(c) => c.repetitions = n,
            Self::Isometric(c) => c.repetitions = n,
            Self::Isokinetic(c) => c.repetitions = n,
            Self::Isotonic(c) => c.repetitions = n,
            Self::Path(c) => c.repetitions = n,
            Self::Maze(_)
            | Self::Drinking(_)
            | Self::Wiping(_)
            | Self::Teach(_)
            | Self::Plan(_)
            | Self::Diagnostics(_) => {}
        }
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
