//! One session's outcome for the records, from its game events: the same rules whether it ran in
//! the window or headless. Active time is the time in exercise: a plan's cycles without its rests;
//! any other game's time up to its completion (or to its end when it did not complete).

use crate::clinic::records::therapy::{SessionOutcome, SessionStatus};
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;

/// What a session's events say so far.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionLog {
    kind: GameKind,
    cycles_planned: u32,
    cycles_done: u32,
    cycle_seconds: f64,
    completed_at: Option<f64>,
    measurements: Vec<(String, f64)>,
}

impl SessionLog {
    /// A session of `exercise` starting.
    pub fn new(exercise: &Exercise) -> Self {
        Self {
            kind: exercise.kind(),
            cycles_planned: match exercise {
                Exercise::Plan(p) => p.cycles,
                _ => 1,
            },
            cycles_done: 0,
            cycle_seconds: 0.0,
            completed_at: None,
            measurements: Vec::new(),
        }
    }

    /// One event of the game.
    pub fn on_event(&mut self, e: &GameEvent) {
        match &e.kind {
            EventKind::CycleEnded {
                finished, duration, ..
            } => {
                self.cycles_done += u32::from(*finished);
                self.cycle_seconds += duration;
            }
            EventKind::Completed { .. } => {
                self.completed_at = Some(e.time);
                if self.kind != GameKind::Plan {
                    self.cycles_done = 1;
                }
            }
            EventKind::Measurement { what, value, .. } => {
                self.measurements.push((what.clone(), *value));
            }
            _ => {}
        }
    }

    /// Which game.
    pub fn kind(&self) -> GameKind {
        self.kind
    }

    /// Whether the game completed.
    pub fn completed(&self) -> bool {
        self.completed_at.is_some()
    }

    /// The measurements the game reported, in order: (what, value).
    pub fn measurements(&self) -> &[(String, f64)] {
        &self.measurements
    }

    /// The outcome after `elapsed` s of game time, stopped by the therapist when `stopped`,
    /// failed with the reason when its recording could not be written. No indicators (they come
    /// from the recording's analysis).
    pub fn outcome(&self, elapsed: f64, stopped: bool, failure: Option<String>) -> SessionOutcome {
        SessionOutcome {
            status: if failure.is_some() {
                SessionStatus::Failed
            } else if self.completed() && !stopped {
                SessionStatus::Completed
            } else {
                SessionStatus::Stopped
            },
            failure,
            active_seconds: if self.kind == GameKind::Plan {
                self.cycle_seconds
            } else {
                self.completed_at.unwrap_or(elapsed).max(0.0)
            },
            cycles_done: self.cycles_done,
            cycles_planned: self.cycles_planned,
            indicators: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::activity::Activity;
    use rehab_games::plan::SessionPlan;

    fn event(time: f64, kind: EventKind) -> GameEvent {
        GameEvent { time, kind }
    }

    #[test]
    fn a_plan_counts_its_cycles_and_their_time_without_the_rests() {
        let plan = Exercise::Plan(SessionPlan {
            cycles: 3,
            exercises: vec![Activity::Clock(Default::default())],
            ..SessionPlan::default()
        });
        let mut log = SessionLog::new(&plan);
        for (cycle, finished) in [(0, true), (1, false)] {
            log.on_event(&event(
                100.0 * f64::from(cycle + 1),
                EventKind::CycleEnded {
                    cycle,
                    game: "clock".into(),
                    done: 8,
                    total: 8,
                    finished,
                    duration: 40.0,
                },
            ));
        }
        let o = log.outcome(250.0, true, None);
        assert_eq!(o.status, SessionStatus::Stopped);
        assert_eq!((o.cycles_done, o.cycles_planned), (1, 3));
        assert_eq!(o.active_seconds, 80.0);
    }

    #[test]
    fn a_game_is_active_until_it_completes_and_a_failure_wins() {
        let clock = Exercise::Activity(Activity::Clock(Default::default()));
        let mut log = SessionLog::new(&clock);
        assert_eq!(log.outcome(12.0, false, None).active_seconds, 12.0);
        log.on_event(&event(
            61.5,
            EventKind::Completed {
                reached: 8,
                total: 8,
            },
        ));
        let o = log.outcome(62.4, false, None);
        assert_eq!(o.status, SessionStatus::Completed);
        assert_eq!((o.active_seconds, o.cycles_done), (61.5, 1));
        let o = log.outcome(62.4, false, Some("disk full".into()));
        assert_eq!(o.status, SessionStatus::Failed);
    }
}
