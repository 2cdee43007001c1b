//! Session plans (NeReBot's session structure, 001 §V; spec `games-and-exercises.md`, "Session
//! structure"): cycles × (exercise time + rest time), repetitions per cycle, the exercise order.
//! Cycle k plays the plan's exercises in order, `exercises[k mod n]`, until that exercise is over
//! or the exercise time is up; then the rest; after the last cycle a clear end.
//!
//! [`PlanSchedule`] is the clock of a plan (pure, stepped on the plan's time step);
//! [`PlanSession`] plays it, running each cycle's activity inside it.

mod session;

pub use session::PlanSession;

use crate::activity::Activity;
use crate::clock::ConfigError;
use serde::{Deserialize, Serialize};

/// A session plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SessionPlan {
    /// A name for the therapist ("arm, week 1").
    pub name: String,
    /// Cycles (1–20). Default 5 (001: 5–7).
    pub cycles: u32,
    /// Exercise time per cycle, s (10–3 600). Default 180 s (001: 3 min).
    pub exercise_time: f64,
    /// Rest after each cycle but the last, s (0–1 800). Default 60 s (001: 1 min).
    pub rest_time: f64,
    /// Repetitions per cycle (0–100; 0: each exercise's own). Default 0 (001: about 20). Applied
    /// to the exercises' repetition counts (the clock's rounds of targets, rounded up).
    pub repetitions_per_cycle: u32,
    /// The exercises, in order (1–20; a plan holds activities: no plan, no teaching).
    pub exercises: Vec<Activity>,
    /// Time step of the plan's clock, s (1e-4–0.01). Default 0.001 (the haptic thread's rate).
    pub dt: f64,
}

impl Default for SessionPlan {
    fn default() -> Self {
        Self {
            name: "session".into(),
            cycles: 5,
            exercise_time: 180.0,
            rest_time: 60.0,
            repetitions_per_cycle: 0,
            exercises: Vec::new(),
            dt: 1e-3,
        }
    }
}

const GAME: &str = "plan";

impl SessionPlan {
    /// Checks every field and every exercise.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("cycles", f64::from(self.cycles), 1.0, 20.0)?;
        range("exercise_time", self.exercise_time, 10.0, 3_600.0)?;
        range("rest_time", self.rest_time, 0.0, 1_800.0)?;
        range(
            "repetitions_per_cycle",
            f64::from(self.repetitions_per_cycle),
            0.0,
            100.0,
        )?;
        range("exercises", self.exercises.len() as f64, 1.0, 20.0)?;
        if self.name.is_empty() || self.name.len() > 64 {
            return Err(ConfigError {
                game: GAME,
                field: "name",
                value: self.name.clone(),
                message: "expected 1 to 64 characters".into(),
            });
        }
        range("dt", self.dt, 1e-4, 0.01)?;
        for i in 0..self.exercises.len() {
            self.exercise(i).validate()?;
        }
        Ok(())
    }

    /// The exercise of cycle `cycle` (0-based), with the plan's repetitions applied.
    pub fn exercise(&self, cycle: usize) -> Activity {
        let n = self.exercises.len().max(1);
        let mut e = self
            .exercises
            .get(cycle % n)
            .cloned()
            .unwrap_or(Activity::Diagnostics(Default::default()));
        if self.repetitions_per_cycle > 0 {
            e.set_repetitions(self.repetitions_per_cycle);
        }
        e
    }

    /// Planned length, s (every exercise running its full time).
    pub fn planned_duration(&self) -> f64 {
        f64::from(self.cycles) * self.exercise_time
            + f64::from(self.cycles.saturating_sub(1)) * self.rest_time
    }
}

/// Where a plan is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanPhase {
    /// Cycle `0`'s exercise (0-based).
    Exercise(u32),
    /// The rest after cycle `0`.
    Rest(u32),
    /// Over.
    Done,
}

/// What the caller does after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanTransition {
    /// Start cycle `0`'s exercise.
    StartExercise(u32),
    /// The exercise is over (done or out of time); rest now.
    StartRest(u32),
    /// The plan is over.
    Finish,
}

/// The plan's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSchedule {
    plan: SessionPlan,
    phase: PlanPhase,
    phase_time: f64,
    started: bool,
    /// Time spent in exercises (not rest), s.
    active_time: f64,
    last_phase_duration: f64,
}

impl PlanSchedule {
    /// Validates the plan.
    pub fn new(plan: SessionPlan) -> Result<Self, ConfigError> {
        plan.validate()?;
        Ok(Self {
            plan,
            phase: PlanPhase::Exercise(0),
            phase_time: 0.0,
            started: false,
            active_time: 0.0,
            last_phase_duration: 0.0,
        })
    }

    /// The plan.
    pub fn plan(&self) -> &SessionPlan {
        &self.plan
    }

    /// The phase.
    pub fn phase(&self) -> PlanPhase {
        self.phase
    }

    /// Seconds into the phase.
    pub fn phase_time(&self) -> f64 {
        self.phase_time
    }

    /// Seconds left in the phase.
    pub fn remaining(&self) -> f64 {
        let length = match self.phase {
            PlanPhase::Exercise(_) => self.plan.exercise_time,
            PlanPhase::Rest(_) => self.plan.rest_time,
            PlanPhase::Done => 0.0,
        };
        (length - self.phase_time).max(0.0)
    }

    /// How long the phase before the last transition lasted, s.
    pub fn last_phase_duration(&self) -> f64 {
        self.last_phase_duration
    }

    /// Time in exercises so far, s.
    pub fn active_time(&self) -> f64 {
        self.active_time
    }

    /// Advances by `dt`; `exercise_done` says whether the current exercise is over.
    pub fn step(&mut self, dt: f64, exercise_done: bool) -> Option<PlanTransition> {
        if !self.started {
            self.started = true;
            return Some(PlanTransition::StartExercise(0));
        }
        self.phase_time += dt;
        let last = self.plan.cycles - 1;
        match self.phase {
            PlanPhase::Exercise(k) => {
                self.active_time += dt;
                if exercise_done || self.phase_time >= self.plan.exercise_time {
                    self.last_phase_duration = self.phase_time;
                    self.phase_time = 0.0;
                    if k >= last {
                        self.phase = PlanPhase::Done;
                        return Some(PlanTransition::Finish);
                    }
                    self.phase = PlanPhase::Rest(k);
                    return Some(PlanTransition::StartRest(k));
                }
                None
            }
            PlanPhase::Rest(k) if self.phase_time >= self.plan.rest_time => {
                self.last_phase_duration = self.phase_time;
                self.phase_time = 0.0;
                self.phase = PlanPhase::Exercise(k + 1);
                Some(PlanTransition::StartExercise(k + 1))
            }
            PlanPhase::Rest(_) | PlanPhase::Done => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::therapy::IsometricConfig;

    fn plan() -> SessionPlan {
        SessionPlan {
            cycles: 3,
            exercise_time: 10.0,
            rest_time: 2.0,
            repetitions_per_cycle: 4,
            exercises: vec![
                Activity::Isometric(IsometricConfig::default()),
                Activity::Clock(Default::default()),
            ],
            ..SessionPlan::default()
        }
    }

    #[test]
    fn cycles_alternate_the_exercises_with_rests_between() {
        let mut s = PlanSchedule::new(plan()).unwrap();
        let mut transitions = Vec::new();
        let mut t = 0.0;
        for _ in 0..100_000 {
            // The second cycle's exercise finishes early, at 5 s in.
            let done = s.phase() == PlanPhase::Exercise(1) && s.phase_time() >= 5.0;
            if let Some(tr) = s.step(0.001, done) {
                transitions.push((tr, (t * 1000.0_f64).round() / 1000.0));
            }
            if s.phase() == PlanPhase::Done {
                break;
            }
            t += 0.001;
        }
        use PlanTransition::*;
        let kinds: Vec<_> = transitions.iter().map(|(k, _)| *k).collect();
        assert_eq!(
            kinds,
            [
                StartExercise(0),
                StartRest(0),
                StartExercise(1),
                StartRest(1),
                StartExercise(2),
                Finish
            ]
        );
        // 10 + 2 + 5 + 2 + 10 s.
        assert!((t - 29.0).abs() < 0.01, "{t}");
        assert!((s.active_time() - 25.0).abs() < 0.01);
        assert!(matches!(s.plan().exercise(1), Activity::Clock(_)));
        assert!(matches!(s.plan().exercise(2), Activity::Isometric(c) if c.repetitions == 4));
        assert_eq!(plan().planned_duration(), 34.0);
    }

    #[test]
    fn nested_plans_teaching_in_plans_and_empty_plans_are_refused() {
        use crate::exercise::Exercise;
        use std::path::Path;
        for inner in ["plan", "teach"] {
            let text = format!("game = \"plan\"\n[[exercises]]\ngame = \"{inner}\"\n");
            let e = Exercise::from_toml(&text, Path::new("p.toml"))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("p.toml") && e.contains(&format!("`{inner}`")),
                "{e}"
            );
        }
        let p = SessionPlan::default();
        assert_eq!(PlanSchedule::new(p).unwrap_err().field, "exercises");
    }
}
