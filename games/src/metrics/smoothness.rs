//! Smoothness of a speed profile (Balasubramanian, Melendez-Calderon, Roby-Brami, Burdet 2015,
//! "On the analysis of movement smoothness", JNER 12:112; reference code siva82kb/SPARC).

use super::MetricError;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// SPARC parameters (the reference implementation's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparcParams {
    /// Zero-padding level: nfft = 2^(ceil(log2 N) + padding_level). Default 4.
    pub padding_level: u32,
    /// Cut-off frequency fc, Hz. Default 10 Hz.
    pub cutoff: f64,
    /// Amplitude threshold on the normalised spectrum. Default 0.05.
    pub amplitude_threshold: f64,
}

impl Default for SparcParams {
    fn default() -> Self {
        Self {
            padding_level: 4,
            cutoff: 10.0,
            amplitude_threshold: 0.05,
        }
    }
}

/// A thread's SPARC work space, kept between calls: the FFT plans (rustfft's planner caches them
/// by size) and the transform's buffers. A game scores each reach on the haptic thread; built
/// anew there, the plan and ~1.3 MB of buffers mapped, zeroed and unmapped cost ~1.4 ms a reach
/// (the session_metrics bench over 300 reaches, before and after), a missed 1 kHz tick
/// (BENCHMARKS.md, issue 22). Kept, a reach's SPARC allocates
/// nothing once the thread has scored one as long.
struct SparcWork {
    planner: FftPlanner<f64>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

thread_local! {
    static SPARC_WORK: std::cell::RefCell<SparcWork> = std::cell::RefCell::new(SparcWork {
        planner: FftPlanner::new(),
        buffer: Vec::new(),
        scratch: Vec::new(),
    });
}

/// Spectral arc length of the speed profile `speed` sampled at `fs` Hz (more negative = less smooth).
pub fn sparc(speed: &[f64], fs: f64, params: SparcParams) -> Result<f64, MetricError> {
    if speed.len() < 2 {
        return Err(MetricError::TooFewSamples {
            metric: "SPARC",
            needed: 2,
            got: speed.len(),
        });
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(MetricError::Parameter(format!(
            "SPARC: sample rate {fs} Hz must be positive"
        )));
    }
    let nfft = transform_len(speed.len(), params);
    SPARC_WORK.with_borrow_mut(|work| {
        let fft = work.planner.plan_fft_forward(nfft);
        work.buffer.clear();
        work.buffer
            .extend(speed.iter().map(|&v| Complex::new(v, 0.0)));
        work.buffer.resize(nfft, Complex::new(0.0, 0.0));
        work.scratch
            .resize(fft.get_inplace_scratch_len(), Complex::new(0.0, 0.0));
        fft.process_with_scratch(&mut work.buffer, &mut work.scratch);
        // The input is real, so the spectrum is symmetric (|X(k)| = |X(nfft − k)|): its peak is
        // in the first half.
        let half = work.buffer.get(..=nfft / 2).unwrap_or(&work.buffer);
        arc_length(half, fs / nfft as f64, params)
    })
}

/// SPARC's transform length for `samples` samples: 2^(ceil(log2 N) + padding level).
fn transform_len(samples: usize, params: SparcParams) -> usize {
    let bits = (samples.max(1) as f64).log2().ceil() as u32 + params.padding_level;
    1_usize << bits.min(30)
}

/// Plans SPARC's transforms for speed profiles of 2 to `longest` samples and sizes its buffers,
/// on the calling thread: a thread that scores reaches inside a real-time loop calls it before
/// the loop, so that no reach up to that length plans a transform (its twiddle factors) or
/// allocates in a tick.
pub fn prepare_sparc(longest: usize, params: SparcParams) {
    let top = transform_len(longest.max(2), params);
    SPARC_WORK.with_borrow_mut(|work| {
        let mut n = transform_len(2, params);
        let mut scratch = 0;
        while n <= top {
            scratch = scratch.max(work.planner.plan_fft_forward(n).get_inplace_scratch_len());
            n <<= 1;
        }
        work.buffer.reserve(top.saturating_sub(work.buffer.len()));
        work.scratch
            .reserve(scratch.saturating_sub(work.scratch.len()));
    });
}

/// The arc length of the normalised spectrum `spectrum` (bins `df` Hz apart, from 0 Hz) between
/// its first and last bins at or above the amplitude threshold, up to the cut-off.
fn arc_length(spectrum: &[Complex<f64>], df: f64, params: SparcParams) -> Result<f64, MetricError> {
    // The peak bin found by its squared magnitude (no square root per bin), then measured.
    let peak = spectrum
        .iter()
        .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
        .map_or(0.0, |c| c.norm());
    if peak <= 0.0 {
        return Err(MetricError::NoMovement(
            "SPARC: the speed profile is zero".into(),
        ));
    }
    let magnitude = |c: &Complex<f64>| c.norm() / peak;
    // Bins with f ≤ fc.
    let within = spectrum
        .iter()
        .enumerate()
        .take_while(|(i, _)| *i as f64 * df <= params.cutoff)
        .count();
    let within = spectrum.get(..within).unwrap_or(spectrum);
    let above = |c: &Complex<f64>| magnitude(c) >= params.amplitude_threshold;
    let (Some(first), Some(last)) = (
        within.iter().position(above),
        within.iter().rposition(above),
    ) else {
        return Err(MetricError::NoMovement(
            "SPARC: no spectrum above the amplitude threshold".into(),
        ));
    };
    let frequency = |i: usize| i as f64 * df;
    let span = frequency(last) - frequency(first);
    if span <= 0.0 {
        return Ok(0.0);
    }
    let band = within.get(first..=last).unwrap_or_default();
    Ok(-band
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let dfn = (frequency(first + k + 1) - frequency(first + k)) / span;
            let dm = magnitude(&w[1]) - magnitude(&w[0]);
            (dfn * dfn + dm * dm).sqrt()
        })
        .sum::<f64>())
}

/// Dimensionless jerk of a speed profile, as the reference code computes it:
/// `−(T³/v_peak²)·Σ(Δ²v/Δt²)²·Δt`, with `T = N·Δt`.
pub fn dimensionless_jerk(speed: &[f64], fs: f64) -> Result<f64, MetricError> {
    if speed.len() < 3 {
        return Err(MetricError::TooFewSamples {
            metric: "dimensionless jerk",
            needed: 3,
            got: speed.len(),
        });
    }
    let dt = 1.0 / fs;
    let peak = speed.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if peak <= 0.0 {
        return Err(MetricError::NoMovement(
            "dimensionless jerk: the speed profile is zero".into(),
        ));
    }
    let duration = speed.len() as f64 * dt;
    let jerk_sq: f64 = speed
        .windows(3)
        .map(|w| {
            let j = (w[2] - 2.0 * w[1] + w[0]) / (dt * dt);
            j * j
        })
        .sum();
    Ok(-(duration.powi(3) / (peak * peak)) * jerk_sq * dt)
}

/// Log dimensionless jerk, `−ln|DLJ|`.
pub fn log_dimensionless_jerk(speed: &[f64], fs: f64) -> Result<f64, MetricError> {
    Ok(-dimensionless_jerk(speed, fs)?.abs().ln())
}

/// Normalised jerk `√(½·∫|jerk|² dt · T⁵ / L²)` of a position trajectory (Teulings et al.), with
/// jerk from third differences of positions sampled every `1/fs` s and `L` the path length.
pub fn normalised_jerk(position: &[[f64; 3]], fs: f64) -> Result<f64, MetricError> {
    if position.len() < 4 {
        return Err(MetricError::TooFewSamples {
            metric: "normalised jerk",
            needed: 4,
            got: position.len(),
        });
    }
    let dt = 1.0 / fs;
    let mut integral = 0.0;
    for w in position.windows(4) {
        let mut j2 = 0.0;
        for k in 0..3 {
            let j = (w[3][k] - 3.0 * w[2][k] + 3.0 * w[1][k] - w[0][k]) / (dt * dt * dt);
            j2 += j * j;
        }
        integral += j2 * dt;
    }
    let length: f64 = position
        .windows(2)
        .map(|w| super::trajectory::norm(&super::trajectory::sub(&w[1], &w[0])))
        .sum();
    if length <= 0.0 {
        return Err(MetricError::NoMovement(
            "normalised jerk: the path has zero length".into(),
        ));
    }
    let duration = (position.len() - 1) as f64 * dt;
    Ok((0.5 * integral * duration.powi(5) / (length * length)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Golden values from the reference implementation's doctests (siva82kb/SPARC):
    /// v = exp(−5t²), t ∈ [−1, 1) step 0.01, fs = 100.
    fn gaussian_speed() -> Vec<f64> {
        (0..200)
            .map(|i| {
                let t = -1.0 + f64::from(i) * 0.01;
                (-5.0 * t * t).exp()
            })
            .collect()
    }

    #[test]
    fn golden_sparc() {
        let s = sparc(&gaussian_speed(), 100.0, SparcParams::default()).unwrap();
        assert!((s - -1.41403).abs() < 1e-4, "SPARC {s}");
    }

    #[test]
    fn the_kept_work_space_gives_what_a_fresh_one_does() {
        // A longer profile first leaves longer buffers behind; a shorter one after it must come
        // out bit for bit as on a thread that never scored anything.
        let long: Vec<f64> = (0..3000)
            .map(|i| (f64::from(i) * 0.003).sin().abs())
            .collect();
        let on_a_fresh_thread = std::thread::Builder::new()
            .spawn(|| sparc(&gaussian_speed(), 100.0, SparcParams::default()))
            .unwrap()
            .join()
            .unwrap()
            .unwrap();
        let long_first = sparc(&long, 1000.0, SparcParams::default()).unwrap();
        let after = sparc(&gaussian_speed(), 100.0, SparcParams::default()).unwrap();
        assert_eq!(after.to_bits(), on_a_fresh_thread.to_bits());
        let again = sparc(&long, 1000.0, SparcParams::default()).unwrap();
        assert_eq!(again.to_bits(), long_first.to_bits());
    }

    #[test]
    fn golden_dimensionless_jerk_and_ldlj() {
        let v = gaussian_speed();
        let dlj = dimensionless_jerk(&v, 100.0).unwrap();
        assert!((dlj - -335.74684).abs() < 1e-4, "DLJ {dlj}");
        let ldlj = log_dimensionless_jerk(&v, 100.0).unwrap();
        assert!((ldlj - -5.81636).abs() < 1e-4, "LDLJ {ldlj}");
    }

    #[test]
    fn a_jerky_profile_is_less_smooth() {
        let smooth = gaussian_speed();
        let jerky: Vec<f64> = smooth
            .iter()
            .enumerate()
            .map(|(i, v)| v * (1.0 + 0.3 * (f64::from(i as u32) * 0.5).sin()))
            .collect();
        assert!(
            sparc(&jerky, 100.0, SparcParams::default()).unwrap()
                < sparc(&smooth, 100.0, SparcParams::default()).unwrap()
        );
        assert!(
            log_dimensionless_jerk(&jerky, 100.0).unwrap()
                < log_dimensionless_jerk(&smooth, 100.0).unwrap()
        );
        assert!(sparc(&[0.0; 10], 100.0, SparcParams::default()).is_err());
        assert!(dimensionless_jerk(&[1.0, 2.0], 100.0).is_err());
    }
}
