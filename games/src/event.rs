//! What happens in a game, for the recording, the HUD and the therapist.

use serde::{Deserialize, Serialize};

/// A game event at a game time (s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GameEvent {
    /// Game time, s.
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
}

impl GameEvent {
    /// A score of `what`, 0–1, at `time` (s).
    pub fn score(time: f64, what: impl Into<String>, score: f64) -> Self {
        Self {
            time,
            kind: EventKind::Score {
                what: what.into(),
                score,
            },
        }
    }

    /// The game over at `time` (s), with `reached` of `total` done.
    pub fn completed(time: f64, reached: usize, total: usize) -> Self {
        Self {
            time,
            kind: EventKind::Completed { reached, total },
        }
    }

    /// A measurement of `value` (in `unit`, SI) at `time` (s).
    pub fn measurement(time: f64, what: impl Into<String>, value: f64, unit: &str) -> Self {
        Self {
            time,
            kind: EventKind::Measurement {
                what: what.into(),
                value,
                unit: unit.into(),
            },
        }
    }

    /// A change to `phase` at `time` (s), the previous phase having lasted `previous_duration` s.
    pub fn phase_changed(time: f64, phase: impl Into<String>, previous_duration: f64) -> Self {
        Self {
            time,
            kind: EventKind::PhaseChanged {
                phase: phase.into(),
                previous_duration,
            },
        }
    }
}

/// Kinds of event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventKind {
    /// A new target is shown.
    TargetShown {
        /// Reach number (0-based).
        reach: usize,
        /// Direction name (N, NE, …) or "centre".
        direction: String,
    },
    /// The target was reached.
    TargetReached {
        /// Reach number.
        reach: usize,
        /// Time from shown to reached, s.
        duration: f64,
    },
    /// The reach ran out of time.
    ReachTimedOut {
        /// Reach number.
        reach: usize,
    },
    /// Assistance for a direction changed after adaptation.
    AssistanceChanged {
        /// Direction name.
        direction: String,
        /// New stiffness, N/m.
        stiffness: f64,
        /// New movement time, s.
        movement_time: f64,
    },
    /// The hand (its proxy, or what it holds) started touching something.
    Collision {
        /// What was touched ("wall", "table", "glass", …).
        object: String,
    },
    /// Liquid spilled from a held container.
    Spill {
        /// Fraction of the full container lost in this spill, 0–1.
        fraction: f64,
        /// What remains, 0–1.
        remaining: f64,
    },
    /// A multi-phase task moved to its next phase.
    PhaseChanged {
        /// The phase now (snake_case name).
        phase: String,
        /// Time spent in the previous phase, s.
        previous_duration: f64,
    },
    /// A cue for the patient about how they move (shown and spoken by the app).
    Feedback {
        /// What to do ("press_harder", "press_lighter", …).
        cue: String,
    },
    /// A score for the game or a part of it, 0–1.
    Score {
        /// What is scored ("maze", "drinking", "wiping", a phase name).
        what: String,
        /// The score, 0–1.
        score: f64,
    },
    /// A quantity measured during an exercise (peak force, resistance, tracking error, …).
    Measurement {
        /// What (snake_case: "peak_force", "resistance_mean", …).
        what: String,
        /// The value, in `unit`.
        value: f64,
        /// SI unit ("N", "m", "s", "1").
        unit: String,
    },
    /// A via point was marked while teaching a path.
    ViaPointMarked {
        /// Its index (0: the rest position).
        index: usize,
        /// Where, m.
        position: [f64; 3],
    },
    /// A session plan's cycle started its exercise.
    CycleStarted {
        /// Cycle (0-based).
        cycle: u32,
        /// The exercise's game.
        game: String,
    },
    /// A session plan's cycle ended (its exercise finished, or its time was up).
    CycleEnded {
        /// Cycle (0-based).
        cycle: u32,
        /// The exercise's game.
        game: String,
        /// Repetitions (reaches, holds, strokes) done in the cycle.
        done: usize,
        /// Repetitions the exercise had.
        total: usize,
        /// Whether the exercise finished before its time was up.
        finished: bool,
        /// Time in the exercise, s.
        duration: f64,
    },
    /// The game is over.
    Completed {
        /// Reaches that reached their target.
        reached: usize,
        /// Reaches in total.
        total: usize,
    },
}
