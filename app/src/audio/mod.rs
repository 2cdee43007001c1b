//! The patient's sounds: the cues the haptic thread sequences ([`rehab_games::cue`]) synthesised
//! in code ([`synth`]) and mixed on the default audio device through rodio (on cpal), at the
//! patient's volume, muted on the console's word, ducked while the assistant speaks. Where there
//! is no audio device (CI, a headless session, a PC without sound) the output is silent, never
//! an error; what was played is on the recording's `/audio/cues` channel either way (written by
//! the haptic thread).
//!
//! May use: nothing of the app but the games' cue names. The window and the headless session
//! own a [`SoundBoard`].

pub mod synth;
pub mod track;

use rehab_games::cue::{CuePlay, SoundCue};
use std::collections::HashMap;
use std::num::NonZero;

/// How much the cues are turned down while the assistant speaks.
pub const DUCKED_GAIN: f32 = 0.3;

/// Where the cues go.
pub enum SoundOutput {
    /// The default audio device.
    Device(rodio::MixerDeviceSink),
    /// Nowhere: no device, or sound turned off (`REHAB_AUDIO=off`, a headless session).
    Silent {
        /// Why, in words (for the console).
        reason: String,
    },
}

impl std::fmt::Debug for SoundOutput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe())
    }
}

impl SoundOutput {
    /// The default device, or silence with the reason when there is none or `REHAB_AUDIO` is
    /// `off`.
    pub fn open() -> Self {
        if std::env::var("REHAB_AUDIO").is_ok_and(|v| v == "off") {
            return Self::silent("sound is off (REHAB_AUDIO=off)");
        }
        match rodio::DeviceSinkBuilder::open_default_sink() {
            Ok(mut sink) => {
                sink.log_on_drop(false);
                Self::Device(sink)
            }
            Err(e) => {
                tracing::info!("no audio output, the cues are silent: {e}");
                Self::silent(&format!("no audio device ({e})"))
            }
        }
    }

    /// Silence, for `reason`.
    pub fn silent(reason: &str) -> Self {
        Self::Silent {
            reason: reason.to_owned(),
        }
    }

    /// What the output is, for the console.
    pub fn describe(&self) -> String {
        match self {
            Self::Device(sink) => format!(
                "sound on the audio device ({} Hz, {} channels)",
                sink.config().sample_rate(),
                sink.config().channel_count()
            ),
            Self::Silent { reason } => format!("silent: {reason}"),
        }
    }
}

/// The patient's volume and mute, as the console sets them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoundSettings {
    /// 0–1.
    pub volume: f32,
    /// No cue sounds.
    pub muted: bool,
}

impl Default for SoundSettings {
    fn default() -> Self {
        Self {
            volume: 0.7,
            muted: false,
        }
    }
}

impl SoundSettings {
    /// The gain a cue of `level` plays at (0 muted), ducked or not.
    pub fn gain(&self, level: f32, ducked: bool) -> f32 {
        if self.muted {
            return 0.0;
        }
        let duck = if ducked { DUCKED_GAIN } else { 1.0 };
        (self.volume.clamp(0.0, 1.0) * level.clamp(0.0, 1.0) * duck).clamp(0.0, 1.0)
    }
}

/// Plays cues: their samples made once, each play mixed in at its gain and pan.
#[derive(Debug)]
pub struct SoundBoard {
    output: SoundOutput,
    waveforms: HashMap<SoundCue, Vec<f32>>,
    /// Cues played (sounded or silent), for the console.
    pub played: u64,
}

impl SoundBoard {
    /// A board on `output`.
    pub fn new(output: SoundOutput) -> Self {
        Self {
            output,
            waveforms: HashMap::new(),
            played: 0,
        }
    }

    /// Where the cues go, in words.
    pub fn describe(&self) -> String {
        self.output.describe()
    }

    /// Plays `cue` with `settings`, ducked while the assistant speaks; returns the gain it
    /// played at.
    pub fn play(&mut self, cue: &CuePlay, settings: &SoundSettings, ducked: bool) -> f32 {
        self.played += 1;
        let gain = settings.gain(cue.level, ducked);
        let SoundOutput::Device(sink) = &self.output else {
            return gain;
        };
        if gain <= 0.0 {
            return gain;
        }
        let mono = self
            .waveforms
            .entry(cue.cue)
            .or_insert_with(|| synth::waveform(cue.cue));
        let samples = synth::stereo(mono, gain, cue.pan);
        if let (Some(channels), Some(rate)) = (NonZero::new(2), NonZero::new(synth::SAMPLE_RATE)) {
            sink.mixer()
                .add(rodio::buffer::SamplesBuffer::new(channels, rate, samples));
        }
        gain
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volume_mute_and_ducking_set_the_gain() {
        let s = SoundSettings {
            volume: 0.5,
            muted: false,
        };
        assert_eq!(s.gain(1.0, false), 0.5);
        assert_eq!(s.gain(0.5, false), 0.25);
        assert!((s.gain(1.0, true) - 0.5 * DUCKED_GAIN).abs() < 1e-6);
        let muted = SoundSettings { muted: true, ..s };
        assert_eq!(muted.gain(1.0, false), 0.0);
        let loud = SoundSettings {
            volume: 7.0,
            muted: false,
        };
        assert_eq!(loud.gain(1.0, false), 1.0, "clamped");
    }

    /// Without an audio device a board plays into silence and says so; nothing fails.
    #[test]
    fn a_silent_board_plays_without_a_device() {
        let mut board = SoundBoard::new(SoundOutput::silent("no audio device (test)"));
        let cue = CuePlay {
            time: 1.0,
            cue: SoundCue::TargetReached,
            level: 1.0,
            pan: 0.0,
        };
        assert_eq!(board.play(&cue, &SoundSettings::default(), false), 0.7);
        assert_eq!(board.played, 1);
        assert!(
            board.describe().starts_with("silent"),
            "{}",
            board.describe()
        );
    }
}
