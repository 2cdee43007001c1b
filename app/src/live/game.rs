//! The game being played, whichever it is: one interface for the haptic thread (step it from the
//! hand, get what the device renders) and for the patient view (its scene, its progress), built
//! from an [`Exercise`].

use rehab_device::control_loop::{AssistanceCommand, ProxyCommand};
use rehab_device::profile::MAX_DOF;
use rehab_games::circle::CircleAssessment;
use rehab_games::clock::{ClockGame, ConfigError, HandState};
use rehab_games::drinking::DrinkingTask;
use rehab_games::event::GameEvent;
use rehab_games::exercise::Exercise;
use rehab_games::maze::MazeGame;
use rehab_games::scene::Scene;
use rehab_games::therapy::{
    DiagnosticsSession, IsokineticExercise, IsometricExercise, IsotonicExercise, PathExercise,
    TeachSession,
};
use rehab_games::wiping::WipingTask;
use rehab_physics::HapticFrame;

use crate::live::plan_session::PlanSession;

/// What one haptic step asks of the device.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GameOutput {
    /// The proxy and its contact planes (haptic-world games).
    pub frame: Option<HapticFrame>,
    /// Assistance about a moving reference (the clock game).
    pub assistance: Option<AssistanceCommand>,
}

impl GameOutput {
    /// The proxy command for the device, if any.
    pub fn proxy_command(&self, sequence: u64) -> Option<ProxyCommand> {
        self.frame
            .as_ref()
            .map(|f| ProxyCommand::from_haptic_frame(f, sequence))
    }
}

/// The running game.
pub enum ActiveGame {
    /// The clock game.
    Clock(Box<ClockGame>),
    /// The circle assessment.
    Circle(Box<CircleAssessment>),
    /// The maze.
    Maze(Box<MazeGame>),
    /// The drinking task.
    Drinking(Box<DrinkingTask>),
    /// Wiping the table.
    Wiping(Box<WipingTask>),
    /// Isometric exercise.
    Isometric(Box<IsometricExercise>),
    /// Isokinetic exercise.
    Isokinetic(Box<IsokineticExercise>),
    /// Isotonic exercise.
    Isotonic(Box<IsotonicExercise>),
    /// Passive / active-assisted / active along a path.
    Path(Box<PathExercise>),
    /// Teaching a path.
    Teach(Box<TeachSession>),
    /// A session plan (cycles of the above with rests).
    Plan(Box<PlanSession>),
    /// Diagnostics: range of motion and maximum force.
    Diagnostics(Box<DiagnosticsSession>),
}

impl std::fmt::Debug for ActiveGame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

fn six(v: [f64; 3]) -> [f64; MAX_DOF] {
    let mut out = [0.0; MAX_DOF];
    out[..3].copy_from_slice(&v);
    out
}

impl ActiveGame {
    /// Builds the game of an exercise (validating it).
    pub fn new(exercise: &Exercise) -> Result<Self, ConfigError> {
        Ok(match exercise {
            Exercise::Clock(c) => Self::Clock(Box::new(ClockGame::new(c.clone())?)),
            Exercise::Circle(c) => Self::Circle(Box::new(CircleAssessment::new(c.clone())?)),
            Exercise::Maze(c) => Self::Maze(Box::new(MazeGame::new(c.clone())?)),
            Exercise::Drinking(c) => Self::Drinking(Box::new(DrinkingTask::new(c.clone())?)),
            Exercise::Wiping(c) => Self::Wiping(Box::new(WipingTask::new(c.clone())?)),
            Exercise::Isometric(c) => Self::Isometric(Box::new(IsometricExercise::new(*c)?)),
            Exercise::Isokinetic(c) => Self::Isokinetic(Box::new(IsokineticExercise::new(*c)?)),
            Exercise::Isotonic(c) => Self::Isotonic(Box::new(IsotonicExercise::new(*c)?)),
            Exercise::Path(c) => Self::Path(Box::new(PathExercise::new(c.clone())?)),
            Exercise::Teach(c) => Self::Teach(Box::new(TeachSession::new(*c)?)),
            Exercise::Plan(p) => Self::Plan(Box::new(PlanSession::new(p.clone())?)),
            Exercise::Diagnostics(c) => {
                Self::Diagnostics(Box::new(DiagnosticsSession::new(c.clone())?))
            }
        })
    }

    /// The game's name.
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

    /// One haptic step from the hand.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput {
        match self {
            Self::Clock(g) => {
                g.step(hand, events);
                GameOutput {
                    frame: None,
                    assistance: g.assistance_spec().map(|s| AssistanceCommand {
                        sequence: 0,
                        reference_position: six(s.reference_position),
                        reference_velocity: six(s.reference_velocity),
                        start: six(s.start),
                        target: six(s.target),
                        stiffness: s.stiffness,
                        damping: s.damping,
                        side_stiffness: six(s.side_stiffness),
                    }),
                }
            }
            Self::Circle(g) => {
                g.step(hand, events);
                GameOutput::default()
            }
            Self::Maze(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Drinking(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Wiping(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Isometric(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Isokinetic(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Isotonic(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            Self::Path(g) => GameOutput {
                frame: Some(g.step(hand, events)),
                assistance: None,
            },
            // Transparent: heartbeats only, the device's own admittance.
            Self::Teach(g) => {
                g.step(hand, events);
                GameOutput::default()
            }
            Self::Plan(p) => p.step(hand, events),
            Self::Diagnostics(g) => GameOutput {
                frame: g.step(hand, events),
                assistance: None,
            },
        }
    }

    /// What to draw.
    pub fn scene(&self, hand: &HandState) -> Scene {
        match self {
            Self::Clock(g) => g.scene(hand),
            Self::Circle(g) => g.scene(hand),
            Self::Maze(g) => g.scene(),
            Self::Drinking(g) => g.scene(),
            Self::Wiping(g) => g.scene(),
            Self::Isometric(g) => g.scene(hand),
            Self::Isokinetic(g) => g.scene(hand),
            Self::Isotonic(g) => g.scene(hand),
            Self::Path(g) => g.scene(hand),
            Self::Teach(g) => g.scene(hand),
            Self::Plan(p) => p.scene(hand),
            Self::Diagnostics(g) => g.scene(hand),
        }
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        match self {
            Self::Clock(g) => g.is_done(),
            Self::Circle(g) => g.is_done(),
            Self::Maze(g) => g.is_done(),
            Self::Drinking(g) => g.is_done(),
            Self::Wiping(g) => g.is_done(),
            Self::Isometric(g) => g.is_done(),
            Self::Isokinetic(g) => g.is_done(),
            Self::Isotonic(g) => g.is_done(),
            Self::Path(g) => g.is_done(),
            Self::Teach(g) => g.is_done(),
            Self::Plan(p) => p.is_done(),
            Self::Diagnostics(g) => g.is_done(),
        }
    }

    /// Whether the patient is meant to rest or be moved now (a rest between cycles or
    /// contractions, a passive repetition, teaching): no effort is expected, so the assistant
    /// does not take stillness for a lack of cooperation.
    pub fn resting(&self) -> bool {
        use rehab_games::therapy::{IsokineticPhase, IsometricPhase, PathMode, PathPhase};
        match self {
            Self::Isometric(g) => matches!(g.phase(), IsometricPhase::Ready | IsometricPhase::Rest),
            Self::Isokinetic(g) => {
                matches!(g.phase(), IsokineticPhase::Rest | IsokineticPhase::Ready)
            }
            Self::Isotonic(g) => g.getting_ready(),
            Self::Path(g) => {
                matches!(
                    g.phase(),
                    PathPhase::Rest | PathPhase::Break | PathPhase::Approach
                ) || g.mode() == PathMode::Passive
            }
            Self::Teach(_) => true,
            Self::Plan(p) => p.current().is_none_or(ActiveGame::resting),
            _ => false,
        }
    }

    /// Progress as (done, total) for the patient view.
    pub fn progress(&self) -> (usize, usize) {
        match self {
            Self::Clock(g) => (g.reached(), g.total_reaches()),
            Self::Circle(g) => (g.completed(), g.config().repetitions as usize),
            Self::Maze(g) => (usize::from(g.is_done()), 1),
            Self::Drinking(g) => (
                (g.phase() as usize).min(5),
                rehab_games::drinking::DrinkingPhase::Done as usize,
            ),
            Self::Wiping(g) => {
                let total = g.dirt().len();
                (total - g.dirty_patches().len(), total)
            }
            Self::Isometric(g) => g.progress(),
            Self::Isokinetic(g) => g.progress(),
            Self::Isotonic(g) => g.progress(),
            Self::Path(g) => g.progress(),
            Self::Teach(g) => g.progress(),
            Self::Plan(p) => p.progress(),
            Self::Diagnostics(g) => g.progress(),
        }
    }

    /// Where a virtual patient playing this game should aim now (m), given the proxy or hand.
    pub fn patient_aim(&self, hand: &HandState, time: f64) -> Option<[f64; 3]> {
        match self {
            Self::Clock(g) => g.assistance_spec().map(|s| s.target),
            Self::Circle(g) => {
                let c = g.config();
                // A point a quarter turn ahead of the hand on the circle.
                let dx = hand.position[0] - c.centre[0];
                let dy = hand.position[1] - c.centre[1];
                let mirror = if c.side == rehab_games::clock::Side::Left {
                    -1.0
                } else {
                    1.0
                };
                let a = dy.atan2(mirror * dx) + 0.6;
                Some([
                    c.centre[0] + mirror * c.radius * a.cos(),
                    c.centre[1] + c.radius * a.sin(),
                    c.centre[2],
                ])
            }
            Self::Maze(g) => {
                let p = g.frame().proxy_position;
                let mirror = if g.maze().config().side == rehab_games::clock::Side::Left {
                    -1.0
                } else {
                    1.0
                };
                let here = g.maze().cell_at([mirror * p[0], p[1]]);
                let next = g.maze().next_toward_goal(here.0, here.1);
                let c = g.maze().cell_centre(next.0, next.1);
                Some([mirror * c[0], c[1], g.maze().config().plane_height])
            }
            Self::Drinking(g) => Some(g.hand_target()),
            Self::Wiping(g) => {
                let c = g.config();
                let (i, j) = g.dirty_patches().first().copied()?;
                let p = c.patch_centre(i, j);
                // Back and forth across the patch every 1.5 s, pressing 1.2 cm into the table.
                let side = if (time / 1.5) as i64 % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
                let half = c.area_size[0] / f64::from(c.patches[0]);
                Some([p[0] + side * half, p[1], c.hand_height() - 0.012])
            }
            Self::Isometric(g) => Some(g.patient_aim()),
            Self::Isokinetic(g) => Some(g.patient_aim()),
            Self::Isotonic(g) => Some(g.patient_aim()),
            Self::Path(g) => Some(g.patient_aim()),
            // The therapist moves the limb.
            Self::Teach(_) => None,
            Self::Plan(p) => p.patient_aim(hand, time),
            Self::Diagnostics(g) => Some(g.patient_aim()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn every_shipped_preset_builds_a_game_that_steps() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let exercise = Exercise::from_file(&path).unwrap();
            let mut game = ActiveGame::new(&exercise).unwrap();
            let mut events = Vec::new();
            let hand = HandState::default();
            for _ in 0..10 {
                game.step(&hand, &mut events);
            }
            assert!(!game.scene(&hand).items.is_empty(), "{path:?}");
            assert!(!events.is_empty(), "{path:?} emitted nothing");
        }
    }
}
