//! The haptic thread's part of the sound: the cues of the game's events and NeReBot's rhythm on
//! the haptic clock ([`CueSequencer`]), a target on the patient's neglected side heard from that
//! side, each cue recorded (`/audio/cues`, with the volume and mute in force) and handed to the
//! UI, which plays it. The console's settings come in through [`SoundControls`] (atomics: the
//! thread never waits for the UI).

use super::*;
use rehab_games::body::Side;
use rehab_games::cue::{CuePlay, CueSequencer, SoundCue};
use std::sync::atomic::{AtomicU8, AtomicU32};

/// A target this far (m) or more to one side of the task's middle is on that side.
pub const SIDE_MARGIN: f64 = 0.01;

/// The console's sound settings, shared with the haptic thread.
#[derive(Debug)]
pub struct SoundControls {
    volume_bits: AtomicU32,
    muted: AtomicBool,
    rhythm: AtomicBool,
    /// 0 none, 1 left, 2 right.
    neglect: AtomicU8,
}

impl Default for SoundControls {
    fn default() -> Self {
        Self {
            volume_bits: AtomicU32::new(0.7_f32.to_bits()),
            muted: AtomicBool::new(false),
            rhythm: AtomicBool::new(false),
            neglect: AtomicU8::new(0),
        }
    }
}

impl SoundControls {
    /// Sets the volume (0–1, clamped) and mute.
    pub fn set_volume(&self, volume: f32, muted: bool) {
        let v = if volume.is_finite() {
            volume.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.volume_bits.store(v.to_bits(), Ordering::Relaxed);
        self.muted.store(muted, Ordering::Relaxed);
    }

    /// The volume (0–1) and mute.
    pub fn volume(&self) -> (f32, bool) {
        (
            f32::from_bits(self.volume_bits.load(Ordering::Relaxed)),
            self.muted.load(Ordering::Relaxed),
        )
    }

    /// Turns NeReBot's rhythm on or off.
    pub fn set_rhythm(&self, on: bool) {
        self.rhythm.store(on, Ordering::Relaxed);
    }

    /// Whether NeReBot's rhythm plays.
    pub fn rhythm(&self) -> bool {
        self.rhythm.load(Ordering::Relaxed)
    }

    /// The patient's neglected side (003 §1.3), if any.
    pub fn set_neglect(&self, side: Option<Side>) {
        let v = match side {
            None => 0,
            Some(Side::Left) => 1,
            Some(Side::Right) => 2,
        };
        self.neglect.store(v, Ordering::Relaxed);
    }

    /// The neglected side.
    pub fn neglect(&self) -> Option<Side> {
        match self.neglect.load(Ordering::Relaxed) {
            1 => Some(Side::Left),
            2 => Some(Side::Right),
            _ => None,
        }
    }
}

/// Whether a target `offset` (m, − left, + right) from the task's middle is on `side`.
pub fn on_side(offset: f64, side: Side) -> bool {
    match side {
        Side::Left => offset <= -SIDE_MARGIN,
        Side::Right => offset >= SIDE_MARGIN,
    }
}

/// The cues of one haptic thread.
#[derive(Debug, Default)]
pub(super) struct CueStage {
    sequencer: CueSequencer,
}

impl CueStage {
    /// A game starts: its rhythm starts accented.
    pub fn restart(&mut self) {
        self.sequencer.restart();
    }

    /// The cue of `event` (if it asks for one) and the rhythm's beat, recorded and handed over.
    pub fn step(
        &mut self,
        time: f64,
        events: &[GameEvent],
        core: &HapticCore,
        shared: &HapticShared,
        recorder: Option<&RecorderHandle>,
    ) {
        for e in events {
            if let Some(mut cue) = self.sequencer.on_event(time, e) {
                if cue.cue == SoundCue::TargetShown
                    && let Some(side) = shared.sound.neglect()
                    && core.target_offset_x().is_some_and(|x| on_side(x, side))
                {
                    cue.pan = if side == Side::Left { -1.0 } else { 1.0 };
                }
                emit(cue, shared, recorder);
            }
        }
        self.sequencer.set_rhythm(shared.sound.rhythm());
        if let Some(beat) = self
            .sequencer
            .tick(time, core.exercising(), core.repetition())
        {
            emit(beat, shared, recorder);
        }
    }
}

fn emit(cue: CuePlay, shared: &HapticShared, recorder: Option<&RecorderHandle>) {
    if let Some(r) = recorder {
        let (volume, muted) = shared.sound.volume();
        r.record(
            cue.time,
            Record::Cue(crate::recording::RecordedCue::new(&cue, volume, muted)),
        );
    }
    if shared.cues.force_push(cue).is_some() {
        shared.dropped.fetch_add(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_controls_carry_volume_mute_rhythm_and_neglect() {
        let c = SoundControls::default();
        c.set_volume(1.5, true);
        assert_eq!(c.volume(), (1.0, true));
        c.set_volume(f32::NAN, false);
        assert_eq!(c.volume(), (0.0, false));
        c.set_rhythm(true);
        assert!(c.rhythm());
        for side in [None, Some(Side::Left), Some(Side::Right)] {
            c.set_neglect(side);
            assert_eq!(c.neglect(), side);
        }
        assert!(on_side(-0.05, Side::Left) && !on_side(-0.05, Side::Right));
        assert!(!on_side(0.0, Side::Left) && !on_side(0.0, Side::Right));
    }
}
