//! A session plan being played: the plan's clock ([`PlanSchedule`]) with the exercise of the
//! current cycle inside it, rest screens between cycles and a clear end. The inner exercise's
//! events pass through (its `Completed` becomes the cycle's [`EventKind::CycleEnded`], so the
//! session ends with the plan, not with its first exercise).

use super::{PlanPhase, PlanSchedule, PlanTransition, SessionPlan};
use crate::clock::ConfigError;
use crate::event::{EventKind, GameEvent};
use crate::game::{Game, GameKind, GameOutput, HandState};
use crate::scene::{CameraPreset, Colour, Phrase, Scene, SceneItem, Shape};

/// A plan in play.
pub struct PlanSession {
    schedule: PlanSchedule,
    current: Option<Box<dyn Game>>,
    dt: f64,
    inner_events: Vec<GameEvent>,
    time: f64,
    cycles_finished: usize,
}

impl std::fmt::Debug for PlanSession {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanSession")
            .field("phase", &self.schedule.phase())
            .field("time", &self.time)
            .finish()
    }
}

/// Minutes and seconds.
fn clock_text(seconds: f64) -> String {
    let s = seconds.max(0.0).ceil() as u64;
    format!("{}:{:02}", s / 60, s % 60)
}

impl PlanSession {
    /// Validates the plan and every exercise in it.
    pub fn new(plan: SessionPlan) -> Result<Self, ConfigError> {
        Ok(Self {
            dt: plan.dt,
            schedule: PlanSchedule::new(plan)?,
            current: None,
            inner_events: Vec::with_capacity(64),
            time: 0.0,
            cycles_finished: 0,
        })
    }

    /// The plan's clock.
    pub fn schedule(&self) -> &PlanSchedule {
        &self.schedule
    }

    /// The exercise of the current cycle, if one is running.
    pub fn current(&self) -> Option<&dyn Game> {
        self.current.as_deref()
    }

    fn end_cycle(&mut self, cycle: u32, events: &mut Vec<GameEvent>) {
        let Some(game) = self.current.take() else {
            return;
        };
        let finished = game.is_done();
        if finished {
            self.cycles_finished += 1;
        }
        let (done, total) = game.progress();
        events.push(GameEvent {
            time: self.time,
            kind: EventKind::CycleEnded {
                cycle,
                game: game.kind().as_str().into(),
                done,
                total,
                finished,
                duration: self.schedule.last_phase_duration(),
            },
        });
    }
}

impl Game for PlanSession {
    fn kind(&self) -> GameKind {
        GameKind::Plan
    }

    fn resting(&self) -> bool {
        self.current.as_deref().is_none_or(|g| g.resting())
    }

    /// One step of the plan's time step.
    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> GameOutput {
        self.time += self.dt;
        let exercise_done = self.current.as_ref().is_some_and(|g| g.is_done());
        match self.schedule.step(self.dt, exercise_done) {
            Some(PlanTransition::StartExercise(k)) => {
                let exercise = self.schedule.plan().exercise(k as usize);
                // Every exercise was validated with the plan.
                match exercise.start() {
                    Ok(game) => {
                        events.push(GameEvent {
                            time: self.time,
                            kind: EventKind::CycleStarted {
                                cycle: k,
                                game: game.kind().as_str().into(),
                            },
                        });
                        self.current = Some(game);
                    }
                    Err(e) => {
                        tracing::error!(cycle = k, error = %e, "a plan's exercise failed to build");
                    }
                }
            }
            Some(PlanTransition::StartRest(k)) => self.end_cycle(k, events),
            Some(PlanTransition::Finish) => {
                let cycles = self.schedule.plan().cycles;
                self.end_cycle(cycles - 1, events);
                events.push(GameEvent {
                    time: self.time,
                    kind: EventKind::Completed {
                        reached: self.cycles_finished,
                        total: cycles as usize,
                    },
                });
            }
            None => {}
        }
        let Some(game) = self.current.as_mut() else {
            return GameOutput::default();
        };
        let output = game.step(hand, &mut self.inner_events);
        for mut e in self.inner_events.drain(..) {
            if matches!(e.kind, EventKind::Completed { .. }) {
                continue;
            }
            e.time = self.time;
            events.push(e);
        }
        output
    }

    /// Whether the plan is over.
    fn is_done(&self) -> bool {
        self.schedule.phase() == PlanPhase::Done
    }

    /// (cycles done, cycles).
    fn progress(&self) -> (usize, usize) {
        let done = match self.schedule.phase() {
            PlanPhase::Exercise(k) => k as usize,
            PlanPhase::Rest(k) => k as usize + 1,
            PlanPhase::Done => self.schedule.plan().cycles as usize,
        };
        (done, self.schedule.plan().cycles as usize)
    }

    /// Where a virtual patient aims: the current exercise's aim, the hand's place while resting.
    fn patient_aim(&self, hand: &HandState, time: f64) -> Option<[f64; 3]> {
        self.current.as_ref()?.patient_aim(hand, time)
    }

    /// What to draw: the exercise's scene with the plan's timer, the rest screen, or the end.
    fn scene(&self, hand: &HandState) -> Scene {
        let plan = self.schedule.plan();
        match (self.schedule.phase(), self.current.as_ref()) {
            (PlanPhase::Exercise(k), Some(game)) => {
                let mut scene = game.scene(hand);
                scene.text.push(
                    Phrase::new("plan-cycle")
                        .count("current", k + 1)
                        .count("total", plan.cycles)
                        .words("left", clock_text(self.schedule.remaining())),
                );
                scene
            }
            (PlanPhase::Done, _) => Scene {
                items: Vec::new(),
                text: vec![
                    Phrase::new("plan-complete"),
                    Phrase::new("plan-cycles")
                        .count("done", self.cycles_finished)
                        .count("total", plan.cycles),
                ],
                camera: CameraPreset::Top,
            },
            (phase, _) => {
                let next = match phase {
                    PlanPhase::Rest(k) => Some(plan.exercise(k as usize + 1).kind()),
                    _ => None,
                };
                let mut text = vec![
                    Phrase::new("plan-rest").words("left", clock_text(self.schedule.remaining())),
                ];
                if let Some(next) = next {
                    text.push(Phrase::new("plan-next").message("game", &format!("game-{next}")));
                }
                Scene {
                    items: vec![SceneItem {
                        name: "hand".into(),
                        shape: Shape::Sphere { radius: 0.008 },
                        position: hand.position,
                        colour: Colour::INACTIVE,
                        material: Default::default(),
                    }],
                    text,
                    camera: CameraPreset::Top,
                }
            }
        }
    }
}
