//! [`Activity`]: one game or exercise type that a plan can hold — every exercise but a plan and
//! teaching, so a plan inside a plan cannot be written — and the one factory that starts its
//! [`Game`].

use crate::block::{BlockConfig, BlockGame};
use crate::bricks::{BricksConfig, BricksGame};
use crate::circle::{CircleAssessment, CircleConfig};
use crate::clock::{ClockConfig, ClockGame, ConfigError};
use crate::drinking::{DrinkingConfig, DrinkingTask};
use crate::game::{Game, GameKind};
use crate::gates::{GatesConfig, GatesGame};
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
    /// Pushing a block to a mark (one linear axis: the bedside robot).
    Block(BlockConfig),
    /// A brick breaker with the foot as the paddle (one linear axis: the bedside robot).
    Bricks(BricksConfig),
    /// Steering through gates with one wrist joint (the wrist robot).
    Gates(GatesConfig),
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
            Self::Block(c) => c.validate(),
            Self::Bricks(c) => c.validate(),
            Self::Gates(c) => c.validate(),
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
            Self::Block(_) => GameKind::Block,
            Self::Bricks(_) => GameKind::Bricks,
            Self::Gates(_) => GameKind::Gates,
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
            Self::Block(c) => Box::new(BlockGame::new(c.clone())?),
            Self::Bricks(c) => Box::new(BricksGame::new(c.clone())?),
            Self::Gates(c) => Box::new(GatesGame::new(c.clone())?),
        })
    }

    /// What the activity asks of the robot (forces, speeds, distances, stiffnesses), for a check
    /// against the device before it starts: its own bounds here know nothing of the robot, so an
    /// isometric target of 100 N passes them and would only trip a 15 N force stop mid-session.
    /// Games that only follow the hand ask nothing.
    pub fn demands(&self) -> Vec<DeviceDemand> {
        let d = |field, amount| DeviceDemand { field, amount };
        match self {
            Self::Isometric(c) => vec![d("target_force", Demand::Force(c.target_force))],
            Self::Isokinetic(c) => vec![
                d("speed", Demand::Speed(c.speed)),
                d("force_threshold", Demand::Force(c.force_threshold)),
                d("distance", Demand::Distance(c.distance, c.direction)),
            ],
            Self::Isotonic(c) => vec![
                d("load", Demand::Force(c.load)),
                d("distance", Demand::Distance(c.distance, c.direction)),
            ],
            Self::Path(c) => vec![
                d("speed", Demand::Speed(c.speed)),
                d("assist_stiffness", Demand::Stiffness(c.assist_stiffness)),
            ],
            Self::Clock(_)
            | Self::Circle(_)
            | Self::Maze(_)
            | Self::Drinking(_)
            | Self::Wiping(_)
            | Self::Diagnostics(_)
            | Self::Bricks(_)
            | Self::Gates(_) => Vec::new(),
            Self::Block(c) => vec![d("block_mass", Demand::Force(c.sliding_force()))],
        }
    }

    /// The device axes the activity moves (by index, each linear or rotary): a device without
    /// them cannot play it (the console offers the activity only where it fits, and a start on
    /// another device is refused). Axes past the device's are not moved (a planar robot's z).
    /// Path, diagnostics and teaching adapt to the device's axes and need none in particular.
    pub fn axes_needed(&self) -> Vec<(usize, AxisUse)> {
        let linear = |n: usize| (0..n).map(|i| (i, AxisUse::Linear)).collect::<Vec<_>>();
        let along = |direction: [f64; 3]| {
            (0..3)
                .filter(|&i| direction[i] != 0.0)
                .map(|i| (i, AxisUse::Linear))
                .collect::<Vec<_>>()
        };
        match self {
            Self::Clock(c) => match c.layout {
                crate::clock::ClockLayout::Planar => linear(2),
                crate::clock::ClockLayout::Spatial => linear(3),
            },
            Self::Circle(_) | Self::Maze(_) => linear(2),
            Self::Drinking(_) | Self::Wiping(_) => linear(3),
            Self::Isometric(c) => along(c.direction),
            Self::Isokinetic(c) => along(c.direction),
            Self::Isotonic(c) => along(c.direction),
            Self::Block(_) | Self::Bricks(_) => linear(1),
            Self::Gates(c) => vec![(c.axis, AxisUse::Rotary)],
            Self::Path(_) | Self::Diagnostics(_) => Vec::new(),
        }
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
            Self::Block(c) => c.repetitions = n,
            Self::Gates(c) => c.gates = n,
            Self::Maze(_)
            | Self::Drinking(_)
            | Self::Wiping(_)
            | Self::Diagnostics(_)
            | Self::Bricks(_) => {}
        }
    }
}

/// One thing an activity asks of the robot: a parameter and the amount.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceDemand {
    /// The activity's parameter, as written in its configuration.
    pub field: &'static str,
    /// What it asks.
    pub amount: Demand,
}

/// An amount the robot must be able to give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// A force the patient is asked to push or is loaded with, N: below the force stop.
    Force(f64),
    /// A speed the handle is moved at, m/s: within the speed stop.
    Speed(f64),
    /// A distance, m, along a world direction: within the free travel that way.
    Distance(f64, [f64; 3]),
    /// A coupling stiffness, N/m: within the device's gain limit.
    Stiffness(f64),
}

/// How an activity uses a device axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisUse {
    /// Positions in m, forces in N.
    Linear,
    /// Angles in rad, torques in N·m.
    Rotary,
}

impl std::fmt::Display for AxisUse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Linear => "linear",
            Self::Rotary => "rotary",
        })
    }
}
