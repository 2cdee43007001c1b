//! One interface for every game and exercise type: [`Game`], what the haptic thread steps at its
//! rate and the patient view draws, built from an [`crate::exercise::Exercise`] by
//! [`crate::exercise::Exercise::start`]. The app holds a `Box<dyn Game>` and knows no game by
//! name: adding a game touches `rehab-games` and one arm of [`crate::activity::Activity::start`].

use crate::event::GameEvent;
use crate::scene::Scene;
use rehab_physics::HapticFrame;
use serde::{Deserialize, Serialize};

/// The hand as the game sees it at a haptic tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandState {
    /// Position, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Interaction force: what the limb applies to the handle, as the force sensor reads it, N
    /// (the isometric, isokinetic and isotonic exercises and the passive exercise's resistance).
    pub force: [f64; 3],
}

/// The assistance of the current reach, for a device that renders the dead-band law itself from
/// its fresh position (the protocol's `cmd/assistance`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssistanceSpec {
    /// Minimum-jerk reference now, m.
    pub reference_position: [f64; 3],
    /// Its velocity, m/s.
    pub reference_velocity: [f64; 3],
    /// Start of the reach, m.
    pub start: [f64; 3],
    /// Target of the reach, m.
    pub target: [f64; 3],
    /// k, N/m.
    pub stiffness: f64,
    /// d, N·s/m.
    pub damping: f64,
    /// Side-spring stiffness per axis, N/m.
    pub side_stiffness: [f64; 3],
}

/// What one haptic step asks of the device.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GameOutput {
    /// The proxy and its contact planes (haptic-world games and the exercise types).
    pub frame: Option<HapticFrame>,
    /// Assistance about a moving reference, rendered by the device (the clock game).
    pub assistance: Option<AssistanceSpec>,
}

impl GameOutput {
    /// A step that renders a haptic frame.
    pub fn frame(frame: HapticFrame) -> Self {
        Self {
            frame: Some(frame),
            assistance: None,
        }
    }
}

/// Which game: the name recordings and records write (`as_str`), and what the app may ask of a
/// game without knowing it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GameKind {
    /// The clock game.
    Clock,
    /// The circle-drawing assessment.
    Circle,
    /// The maze.
    Maze,
    /// The drinking task.
    Drinking,
    /// Wiping the table.
    Wiping,
    /// Isometric exercise.
    Isometric,
    /// Isokinetic exercise.
    Isokinetic,
    /// Isotonic exercise.
    Isotonic,
    /// Passive / active-assisted / active along a path.
    Path,
    /// Teaching a path.
    Teach,
    /// A session plan.
    Plan,
    /// Diagnostics: range of motion and maximum force.
    Diagnostics,
    /// Pushing a block to a mark (one axis).
    Block,
    /// A brick breaker with the foot as the paddle (one axis).
    Bricks,
    /// Steering through gates with one wrist joint.
    Gates,
}

impl GameKind {
    /// Every game.
    pub const ALL: [Self; 15] = [
        Self::Clock,
        Self::Circle,
        Self::Maze,
        Self::Drinking,
        Self::Wiping,
        Self::Isometric,
        Self::Isokinetic,
        Self::Isotonic,
        Self::Path,
        Self::Teach,
        Self::Plan,
        Self::Diagnostics,
        Self::Block,
        Self::Bricks,
        Self::Gates,
    ];

    /// The name as the exercise files, recordings and records write it (`game = "clock"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Clock => "clock",
            Self::Circle => "circle",
            Self::Maze => "maze",
            Self::Drinking => "drinking",
            Self::Wiping => "wiping",
            Self::Isometric => "isometric",
            Self::Isokinetic => "isokinetic",
            Self::Isotonic => "isotonic",
            Self::Path => "path",
            Self::Teach => "teach",
            Self::Plan => "plan",
            Self::Diagnostics => "diagnostics",
            Self::Block => "block",
            Self::Bricks => "bricks",
            Self::Gates => "gates",
        }
    }

    /// The game of a name (`None` for an unknown one).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }

    /// What the patient is told the game asks of them, in one sentence or two (the assistant's
    /// rules): the message `rules-<game>` of the translation files.
    pub fn rules(self) -> crate::language::Phrase {
        crate::language::Phrase::new(&format!("rules-{}", self.as_str()))
    }
}

impl std::fmt::Display for GameKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The therapist's actions while teaching a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TeachAction {
    /// Mark a via point where the hand is.
    MarkViaPoint,
    /// Finish the path.
    Finish,
}

/// A game or exercise being played, stepped on its fixed time step from the hand's state.
pub trait Game: Send {
    /// Which game.
    fn kind(&self) -> GameKind;

    /// One haptic step from the hand: what the device renders; events go into `events`.
    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput;

    /// What to draw.
    fn scene(&self, hand: &HandState) -> Scene;

    /// Whether it is over.
    fn is_done(&self) -> bool;

    /// Progress as (done, total) for the patient view.
    fn progress(&self) -> (usize, usize);

    /// Where the game is in its repetitions as (finished, total), whether each was achieved or
    /// not (a reach that timed out is finished too): what NeReBot's rhythm accents the last of.
    /// The same as [`Self::progress`] unless the game says otherwise.
    fn repetition(&self) -> (usize, usize) {
        self.progress()
    }

    /// Whether the patient is meant to rest or be moved now (a rest between cycles or
    /// contractions, a passive repetition, teaching): no effort is expected, so stillness is not
    /// a lack of cooperation.
    fn resting(&self) -> bool {
        false
    }

    /// The patient's arm as this game knows it (limb lengths, shoulder, side), for the arm's
    /// reconstruction; `None`: the game has none of its own (the default arm is used).
    fn arm(&self) -> Option<&crate::body::ArmGeometry> {
        None
    }

    /// Where a virtual patient playing this game should aim now (m), given the hand and the
    /// haptic time `time` (s); `None` when nobody but the therapist moves the limb.
    fn patient_aim(&self, hand: &HandState, time: f64) -> Option<[f64; 3]>;

    /// The therapist's teaching action at haptic time `time` (s); games that do not teach ignore
    /// it. A refusal becomes a feedback event.
    fn teach(&mut self, _action: TeachAction, _time: f64, _events: &mut Vec<GameEvent>) {}
}

impl std::fmt::Debug for dyn Game {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.kind().as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::language::{Language, Translations};

    #[test]
    fn every_game_has_its_rules_and_its_name_in_every_language() {
        for l in Language::ALL {
            for k in GameKind::ALL {
                for id in [format!("rules-{k}"), format!("game-{k}")] {
                    assert!(
                        Translations::get().ids(l).contains(&id),
                        "{l}: no message {id}"
                    );
                }
            }
        }
    }
}
