//! [`Activity`]: one game or exercise type that a plan can hold — every exercise but a plan and
//! teaching, so a plan inside a plan cannot be written — and the one factory that starts its
//! [`Game`].

use crate::circle::{CircleAssessment, CircleConfig};
use crate::clock::{ClockConfig, ClockGame, ConfigError};
use crate::drinking::{DrinkingConfig, DrinkingTask};
use crate::game::{Game, GameKind};
use crate::maze::{MazeConfig, MazeGame};
use crate::therapy::{
    DiagnosticsConfig, DiagnosticsSession, IsokineticConfig, IsokineticExercise, IsometricConfig,
    IsometricExercise, IsotonicConfig, IsotonicExercise, PathExercise, PathExerciseConfig,
};
use crate::wiping::{WipingConfig, WipingTask};
use serde::{Deserialize, Serialize};

/// A game or exercise type with its parameters (the `game` key selects it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "game", rename_all = "snake_case")]
pub enum Activity {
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
    /// Diagnostics: range of motion and maximum force per direction.
    Diagnostics(DiagnosticsConfig),
}

impl Activity {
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
            Self::Diagnostics(c) => c.validate(),
        }
    }

    /// Which game.
    pub fn kind(&self) -> GameKind {
        match self {
            Self::Clock(_) => GameKind::Clock,
            Self::Circle(_) => GameKind::Circle,
            Self::Maze(_) => GameKind::Maze,
            Self::Drinking(_) => GameKind::Drinking,
            Self::Wiping(_) => GameKind::Wiping,
            Self::Isometric(_) => GameKind::Isometric,
            Self::Isokinetic(_) => GameKind::Isokinetic,
            Self::Isotonic(_) => GameKind::Isotonic,
            Self::Path(_) => GameKind::Path,
            Self::Diagnostics(_) => GameKind::Diagnostics,
        }
    }

    /// The game's name, as the recordings and the records write it.
    pub fn name(&self) -> &'static str {
        self.kind().as_str()
    }

    /// Builds the game (validating the parameters): the one place that knows every game.
    pub fn start(&self) -> Result<Box<dyn Game>, ConfigError> {
        Ok(match self {
            Self::Clock(c) => Box::new(ClockGame::new(c.clone())?),
            Self::Circle(c) => Box::new(CircleAssessment::new(c.clone())?),
            Self::Maze(c) => Box::new(MazeGame::new(c.clone())?),
            Self::Drinking(c) => Box::new(DrinkingTask::new(c.clone())?),
            Self::Wiping(c) => Box::new(WipingTask::new(c.clone())?),
            Self::Isometric(c) => Box::new(IsometricExercise::new(*c)?),
            Self::Isokinetic(c) => Box::new(IsokineticExercise::new(*c)?),
            Self::Isotonic(c) => Box::new(IsotonicExercise::new(*c)?),
            Self::Path(c) => Box::new(PathExercise::new(c.clone())?),
            Self::Diagnostics(c) => Box::new(DiagnosticsSession::new(c.clone())?),
        })
    }

    /// Sets how many repetitions the activity runs (a plan's repetitions per cycle): the clock's
    /// rounds of targets (rounded up), the others' repetitions; games without repetitions (maze,
    /// drinking, wiping, diagnostics) are left as they are.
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
            Self::Maze(_) | Self::Drinking(_) | Self::Wiping(_) | Self::Diagnostics(_) => {}
        }
    }
}
