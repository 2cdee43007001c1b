//! A recording's cues as a sound track: each cue's samples mixed in at its time, gain and pan, so
//! `rehab replay --audio` lets an engineer hear what the patient heard (the assistant's ducking
//! aside), written as 32-bit float stereo WAV through rodio's writer.

use super::synth;
use rehab_games::cue::SoundCue;
use std::collections::HashMap;
use std::num::NonZero;
use std::path::Path;

/// One cue of the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackCue {
    /// When it starts, s from the track's start.
    pub time: f64,
    /// Which cue.
    pub cue: SoundCue,
    /// Its gain, 0–1 (0: muted).
    pub gain: f32,
    /// −1 left, 0 centre, 1 right.
    pub pan: f32,
}

/// The cues mixed into `seconds` of interleaved stereo at [`synth::SAMPLE_RATE`] (cues before 0
/// or past the end are cut), clipped to ±1.
pub fn mix(cues: &[TrackCue], seconds: f64) -> Vec<f32> {
    let rate = f64::from(synth::SAMPLE_RATE);
    let frames = (seconds.max(0.0) * rate).ceil() as usize;
    let mut out = vec![0.0_f32; frames * 2];
    let mut waveforms: HashMap<SoundCue, Vec<f32>> = HashMap::new();
    for c in cues.iter().filter(|c| c.gain > 0.0 && c.time.is_finite()) {
        let mono = waveforms
            .entry(c.cue)
            .or_insert_with(|| synth::waveform(c.cue));
        let start = (c.time * rate).round();
        let stereo = synth::stereo(mono, c.gain, c.pan);
        for (k, pair) in stereo.chunks_exact(2).enumerate() {
            let frame = start + k as f64;
            if frame < 0.0 {
                continue;
            }
            let i = frame as usize * 2;
            let Some(slot) = out.get_mut(i..i + 2) else {
                break;
            };
            slot[0] += pair[0];
            slot[1] += pair[1];
        }
    }
    for s in &mut out {
        *s = s.clamp(-1.0, 1.0);
    }
    out
}

/// Writes interleaved stereo `samples` as a WAV file at `path`.
pub fn write_wav(path: &Path, samples: Vec<f32>) -> Result<(), String> {
    let (Some(channels), Some(rate)) = (NonZero::new(2), NonZero::new(synth::SAMPLE_RATE)) else {
        return Err("no channels".into());
    };
    rodio::wav_to_file(
        rodio::buffer::SamplesBuffer::new(channels, rate, samples),
        path,
    )
    .map_err(|e| format!("{}: writing the WAV: {e}", path.display()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn cues_land_at_their_time_side_and_gain_and_muted_ones_are_silent() {
        let cue = |time, gain, pan| TrackCue {
            time,
            cue: SoundCue::Rhythm,
            gain,
            pan,
        };
        let track = mix(
            &[cue(0.5, 1.0, -1.0), cue(1.5, 0.0, 0.0), cue(2.5, 0.5, 1.0)],
            3.0,
        );
        let rate = synth::SAMPLE_RATE as usize;
        assert_eq!(track.len(), 3 * rate * 2);
        let energy = |from: f64, to: f64, channel: usize| -> f32 {
            let (a, b) = ((from * rate as f64) as usize, (to * rate as f64) as usize);
            (a..b).map(|f| track[f * 2 + channel].powi(2)).sum()
        };
        assert_eq!(energy(0.0, 0.5, 0), 0.0, "silence before the first cue");
        assert!(
            energy(0.5, 0.6, 0) > 1.0 && energy(0.5, 0.6, 1) < 1e-9,
            "left"
        );
        assert_eq!(energy(1.5, 1.6, 0) + energy(1.5, 1.6, 1), 0.0, "muted");
        assert!(
            energy(2.5, 2.6, 1) > 0.2 && energy(2.5, 2.6, 0) < 1e-9,
            "right"
        );
        assert!(energy(2.5, 2.6, 1) < energy(0.5, 0.6, 0), "half the gain");
        let path = std::env::temp_dir().join(format!("rehab-track-{}.wav", std::process::id()));
        write_wav(&path, track).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..4], b"RIFF");
        assert!(bytes.len() > 3 * rate * 2 * 4, "{} bytes", bytes.len());
        let _ = std::fs::remove_file(&path);
    }
}
