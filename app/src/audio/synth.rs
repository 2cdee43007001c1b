//! The cues' sounds, synthesised in code (no sound files ship): short tones with a soft attack
//! and an exponential decay, a chime, a rising triad, an arpeggio, a splash of filtered noise and
//! a wood-block tick. Deterministic: the same cue is the same samples every time.

use rehab_games::cue::SoundCue;

/// Sample rate of the synthesised cues, Hz (the mixer converts to the device's).
pub const SAMPLE_RATE: u32 = 44_100;

/// A note: frequency (Hz), start (s), length (s), decay time constant (s), amplitude.
#[derive(Clone, Copy)]
struct Note {
    frequency: f64,
    start: f64,
    length: f64,
    decay: f64,
    amplitude: f64,
}

const fn note(frequency: f64, start: f64, length: f64, decay: f64, amplitude: f64) -> Note {
    Note {
        frequency,
        start,
        length,
        decay,
        amplitude,
    }
}

/// Attack time of every note, s (no click).
const ATTACK: f64 = 0.005;

/// The cue's samples, mono, at [`SAMPLE_RATE`], peak at most 1.
pub fn waveform(cue: SoundCue) -> Vec<f32> {
    // C5, E5, G5, A5, C6 (Hz).
    let (c5, e5, g5, a5, c6) = (523.25, 659.25, 783.99, 880.0, 1046.5);
    match cue {
        SoundCue::TargetShown => tones(&[
            note(e5, 0.0, 0.12, 0.06, 0.5),
            note(a5, 0.09, 0.2, 0.08, 0.5),
        ]),
        SoundCue::TargetReached => tones(&[
            note(c6, 0.0, 0.5, 0.15, 0.55),
            note(c6 * 1.5, 0.0, 0.4, 0.1, 0.25),
            note(c6 * 2.0, 0.0, 0.3, 0.06, 0.12),
        ]),
        SoundCue::PartDone => tones(&[
            note(c5, 0.0, 0.2, 0.1, 0.45),
            note(e5, 0.1, 0.2, 0.1, 0.45),
            note(g5, 0.2, 0.35, 0.15, 0.45),
        ]),
        SoundCue::SessionDone => tones(&[
            note(c5, 0.0, 0.25, 0.12, 0.4),
            note(e5, 0.14, 0.25, 0.12, 0.4),
            note(g5, 0.28, 0.25, 0.12, 0.4),
            note(c6, 0.42, 0.9, 0.35, 0.45),
            note(e5, 0.42, 0.9, 0.35, 0.2),
        ]),
        SoundCue::Spill => splash(0.3),
        SoundCue::Rhythm => tones(&[
            note(800.0, 0.0, 0.06, 0.012, 0.7),
            note(1600.0, 0.0, 0.03, 0.006, 0.2),
        ]),
    }
}

/// Notes summed (sine with a little second harmonic), normalised to a peak of at most 0.9.
fn tones(notes: &[Note]) -> Vec<f32> {
    let end = notes.iter().map(|n| n.start + n.length).fold(0.0, f64::max);
    let n = (end * f64::from(SAMPLE_RATE)).ceil() as usize;
    let mut out = vec![0.0_f64; n];
    for note in notes {
        let first = (note.start * f64::from(SAMPLE_RATE)) as usize;
        let count = (note.length * f64::from(SAMPLE_RATE)) as usize;
        for (k, sample) in out.iter_mut().skip(first).take(count).enumerate() {
            let t = k as f64 / f64::from(SAMPLE_RATE);
            let phase = std::f64::consts::TAU * note.frequency * t;
            // Fades in over the attack, decays, and ends at zero over its last 5 ms.
            let envelope = (t / ATTACK).min(1.0)
                * (-t / note.decay).exp()
                * ((note.length - t) / ATTACK).clamp(0.0, 1.0);
            *sample += note.amplitude * envelope * (phase.sin() + 0.15 * (2.0 * phase).sin());
        }
    }
    normalise(&out)
}

/// Water on the table: noise from a fixed-seed generator, low-passed, swelling and fading.
fn splash(length: f64) -> Vec<f32> {
    let n = (length * f64::from(SAMPLE_RATE)) as usize;
    let mut state: u32 = 0x2545_f491;
    let (mut low, mut out) = (0.0_f64, Vec::with_capacity(n));
    for k in 0..n {
        // xorshift32: the same splash every time.
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        let white = f64::from(state) / f64::from(u32::MAX) * 2.0 - 1.0;
        low += 0.08 * (white - low);
        let t = k as f64 / n as f64;
        out.push(low * (t * 8.0).min(1.0) * (1.0 - t).powi(2));
    }
    normalise(&out)
}

fn normalise(samples: &[f64]) -> Vec<f32> {
    let peak = samples.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    let k = if peak > 0.0 { 0.9 / peak } else { 0.0 };
    samples.iter().map(|s| (s * k) as f32).collect()
}

/// Interleaved stereo of `mono` at `gain` (0–1), panned by `pan` (−1: left only, 0: centre, 1:
/// right only) with equal power.
pub fn stereo(mono: &[f32], gain: f32, pan: f32) -> Vec<f32> {
    let angle = (pan.clamp(-1.0, 1.0) + 1.0) * std::f32::consts::FRAC_PI_4;
    let (left, right) = (angle.cos() * gain, angle.sin() * gain);
    mono.iter().flat_map(|s| [s * left, s * right]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cue_sounds_briefly_without_clipping_or_clicks() {
        for cue in SoundCue::ALL {
            let w = waveform(cue);
            let seconds = w.len() as f64 / f64::from(SAMPLE_RATE);
            assert!((0.05..1.5).contains(&seconds), "{cue:?}: {seconds} s");
            let peak = w.iter().fold(0.0_f32, |m, s| m.max(s.abs()));
            assert!(peak > 0.5 && peak <= 0.9 + 1e-6, "{cue:?}: peak {peak}");
            // Starts and ends near silence.
            assert!(w[0].abs() < 0.05 && w[w.len() - 1].abs() < 0.05, "{cue:?}");
            assert_eq!(w, waveform(cue), "{cue:?} is deterministic");
        }
        assert_ne!(
            waveform(SoundCue::TargetShown),
            waveform(SoundCue::TargetReached)
        );
    }

    #[test]
    fn panning_puts_the_sound_on_one_side() {
        let mono = [0.5_f32; 4];
        let left = stereo(&mono, 1.0, -1.0);
        assert!(left[0] > 0.49 && left[1].abs() < 1e-6);
        let centre = stereo(&mono, 1.0, 0.0);
        assert!((centre[0] - centre[1]).abs() < 1e-6);
        // Equal power: the two sides' squares sum to the source's.
        assert!((centre[0].powi(2) + centre[1].powi(2) - 0.25).abs() < 1e-6);
        let quiet = stereo(&mono, 0.2, 1.0);
        assert!(quiet[0].abs() < 1e-6 && (quiet[1] - 0.1).abs() < 1e-6);
    }
}
