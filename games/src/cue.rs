//! The sounds a game asks for, independent of how (or whether) they are played: a cue for a
//! target shown, reached, a part done, the session done, the glass spilling, and NeReBot's
//! rhythm (001 §V: "a repetitive sound signal ... not related to the patient's effort; sound level
//! was increased to indicate the start and the end of the exercise"). [`CueSequencer`] turns a
//! game's events and its clock into [`CuePlay`]s on the haptic thread's time, so a recording and
//! its replay hear the same cues; the app synthesises and plays them.
//!
//! Chosen where 001 gives no numbers: the rhythm beats once a second, at full level for the first
//! three beats of an exercise and through its last repetition, at 35 % in between.

use crate::event::{EventKind, GameEvent};
use serde::{Deserialize, Serialize};

/// A sound cue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SoundCue {
    /// A new target is shown.
    TargetShown,
    /// A target was reached.
    TargetReached,
    /// A part of the task is done (a phase of an activity, a cycle of a session plan).
    PartDone,
    /// The game or session is over.
    SessionDone,
    /// Liquid spilled from the glass.
    Spill,
    /// A beat of NeReBot's rhythm.
    Rhythm,
}

impl SoundCue {
    /// Every cue.
    pub const ALL: [Self; 6] = [
        Self::TargetShown,
        Self::TargetReached,
        Self::PartDone,
        Self::SessionDone,
        Self::Spill,
        Self::Rhythm,
    ];

    /// Its name in recordings (`target_shown`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::TargetShown => "target_shown",
            Self::TargetReached => "target_reached",
            Self::PartDone => "part_done",
            Self::SessionDone => "session_done",
            Self::Spill => "spill",
            Self::Rhythm => "rhythm",
        }
    }

    /// The cue of a name (`None` for an unknown one).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.as_str() == name)
    }

    /// The cue a game event asks for, if any.
    pub fn for_event(kind: &EventKind) -> Option<Self> {
        match kind {
            EventKind::TargetShown { .. } => Some(Self::TargetShown),
            EventKind::TargetReached { .. } => Some(Self::TargetReached),
            EventKind::PhaseChanged { phase, .. } if phase != "done" => Some(Self::PartDone),
            EventKind::CycleEnded { .. } => Some(Self::PartDone),
            EventKind::Completed { .. } => Some(Self::SessionDone),
            EventKind::Spill { .. } => Some(Self::Spill),
            _ => None,
        }
    }
}

/// A cue to play at a haptic time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CuePlay {
    /// Haptic time, s.
    pub time: f64,
    /// Which cue.
    pub cue: SoundCue,
    /// Its level before the patient's volume, 0–1.
    pub level: f32,
    /// Where it comes from: −1 left, 0 centre, 1 right (a target on a neglected side is heard
    /// from that side).
    pub pan: f32,
}

/// NeReBot's rhythm: the period between beats, s.
pub const RHYTHM_PERIOD: f64 = 1.0;
/// Beats at full level at an exercise's start.
pub const RHYTHM_ACCENTED_BEATS: u32 = 3;
/// The rhythm's level between the start and the end, 0–1.
pub const RHYTHM_QUIET_LEVEL: f32 = 0.35;

/// Turns events and the game's clock into cues.
#[derive(Debug, Clone, Default)]
pub struct CueSequencer {
    rhythm: bool,
    /// Beats since the exercise (a game, or a plan's cycle) started, and the next beat's time.
    beats: u32,
    next_beat: Option<f64>,
}

impl CueSequencer {
    /// A sequencer; `rhythm`: whether NeReBot's rhythm plays (the app turns it on for the
    /// wire-driven profile, or where the therapist asks).
    pub fn new(rhythm: bool) -> Self {
        Self {
            rhythm,
            ..Self::default()
        }
    }

    /// Whether the rhythm plays.
    pub fn rhythm(&self) -> bool {
        self.rhythm
    }

    /// Turns the rhythm on or off.
    pub fn set_rhythm(&mut self, on: bool) {
        self.rhythm = on;
    }

    /// A new exercise starts: the rhythm starts again, accented.
    pub fn restart(&mut self) {
        self.beats = 0;
        self.next_beat = None;
    }

    /// The cue of an event at haptic time `time` (s); a plan's new cycle restarts the rhythm.
    pub fn on_event(&mut self, time: f64, event: &GameEvent) -> Option<CuePlay> {
        if matches!(event.kind, EventKind::CycleStarted { .. }) {
            self.restart();
        }
        SoundCue::for_event(&event.kind).map(|cue| CuePlay {
            time,
            cue,
            level: 1.0,
            pan: 0.0,
        })
    }

    /// The rhythm's beat at haptic time `time` (s), if one falls due: `playing` whether the
    /// patient is exercising now (a game runs, not paused, resting or over), `progress` its
    /// (finished, total) repetitions, timed-out ones too ([`crate::game::Game::repetition`]).
    pub fn tick(&mut self, time: f64, playing: bool, progress: (usize, usize)) -> Option<CuePlay> {
        if !self.rhythm || !playing {
            // A rest or a pause: the beat picks up where the exercise goes on.
            self.next_beat = None;
            return None;
        }
        let due = *self.next_beat.get_or_insert(time);
        if time + 1e-9 < due {
            return None;
        }
        self.next_beat = Some(due + RHYTHM_PERIOD);
        let (done, total) = progress;
        let ending = total > 0 && done + 1 >= total;
        let starting = self.beats < RHYTHM_ACCENTED_BEATS;
        self.beats = self.beats.saturating_add(1);
        Some(CuePlay {
            time,
            cue: SoundCue::Rhythm,
            level: if starting || ending {
                1.0
            } else {
                RHYTHM_QUIET_LEVEL
            },
            pan: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_ask_for_their_cues() {
        let e = |kind| GameEvent { time: 0.0, kind };
        let mut s = CueSequencer::new(false);
        let cue = |s: &mut CueSequencer, kind| s.on_event(1.0, &e(kind)).map(|c| c.cue);
        assert_eq!(
            cue(
                &mut s,
                EventKind::TargetShown {
                    reach: 0,
                    direction: "N".into()
                }
            ),
            Some(SoundCue::TargetShown)
        );
        assert_eq!(
            cue(
                &mut s,
                EventKind::Spill {
                    fraction: 0.1,
                    remaining: 0.9
                }
            ),
            Some(SoundCue::Spill)
        );
        assert_eq!(
            cue(
                &mut s,
                EventKind::PhaseChanged {
                    phase: "drink".into(),
                    previous_duration: 1.0
                }
            ),
            Some(SoundCue::PartDone)
        );
        // The last phase change comes with the completion, which has its own cue.
        assert_eq!(
            cue(
                &mut s,
                EventKind::PhaseChanged {
                    phase: "done".into(),
                    previous_duration: 1.0
                }
            ),
            None
        );
        assert_eq!(
            cue(
                &mut s,
                EventKind::Completed {
                    reached: 1,
                    total: 1
                }
            ),
            Some(SoundCue::SessionDone)
        );
        for c in SoundCue::ALL {
            assert_eq!(SoundCue::from_name(c.as_str()), Some(c));
        }
    }

    /// 001 §V: the rhythm is louder at the start and at the end of the exercise.
    #[test]
    fn the_rhythm_beats_each_second_louder_at_the_start_and_the_end() {
        let mut s = CueSequencer::new(true);
        let total = 10;
        let mut beats = Vec::new();
        for k in 0..10_000 {
            let time = f64::from(k) * 0.001;
            let done = (time as usize).min(total);
            if let Some(b) = s.tick(time, true, (done, total)) {
                beats.push(b);
            }
        }
        assert_eq!(beats.len(), 10);
        assert!((beats[1].time - beats[0].time - RHYTHM_PERIOD).abs() < 1e-9);
        let levels: Vec<f32> = beats.iter().map(|b| b.level).collect();
        assert_eq!(levels[..3], [1.0; 3]);
        assert!(
            levels[3..9]
                .iter()
                .all(|l| (*l - RHYTHM_QUIET_LEVEL).abs() < 1e-6),
            "{levels:?}"
        );
        assert_eq!(levels[9], 1.0, "the last repetition");
        // No beat while resting; none at all with the rhythm off.
        assert_eq!(s.tick(20.0, false, (0, total)), None);
        let mut off = CueSequencer::new(false);
        assert_eq!(off.tick(0.0, true, (0, total)), None);
        // A plan's next cycle starts accented again.
        s.on_event(
            21.0,
            &GameEvent {
                time: 0.0,
                kind: EventKind::CycleStarted {
                    cycle: 1,
                    game: "clock".into(),
                },
            },
        );
        assert_eq!(s.tick(21.0, true, (5, total)).map(|b| b.level), Some(1.0));
    }
}
