//! EMG indicators on sampled signals (004 ch. 6; spec `metrics.md`). Needs ≥ 1 kHz sampling.
//!
//! Processing chain: rectify → normalise to MVC → 3rd-order Butterworth low-pass at 10 Hz for the
//! envelope; a 10–500 Hz band-pass (3rd-order Butterworth high-pass at 10 Hz cascaded with a
//! 3rd-order low-pass at 500 Hz, the usual practical form) before spectra. Filters are designed by
//! the bilinear transform with pre-warping and run forward and backward (zero phase), as EMG
//! envelopes are normally computed offline.

use super::MetricError;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// A second-order section `b0 + b1 z⁻¹ + b2 z⁻²` over `1 + a1 z⁻¹ + a2 z⁻²`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    fn run(&self, x: &mut [f64]) {
        let (mut z1, mut z2) = (0.0, 0.0);
        for v in x.iter_mut() {
            // Transposed direct form II.
            let y = self.b[0] * *v + z1;
            z1 = self.b[1] * *v - self.a[0] * y + z2;
            z2 = self.b[2] * *v - self.a[1] * y;
            *v = y;
        }
    }

    fn response(&self, w: f64) -> Complex<f64> {
        let z1 = Complex::from_polar(1.0, -w);
        let z2 = z1 * z1;
        (self.b[0] + self.b[1] * z1 + self.b[2] * z2) / (1.0 + self.a[0] * z1 + self.a[1] * z2)
    }
}

/// Low-pass or high-pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterKind {
    /// Low-pass.
    LowPass,
    /// High-pass.
    HighPass,
}

/// A 3rd-order Butterworth filter: a first-order section and a second-order one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth3 {
    sections: [Section; 2],
}

impl Butterworth3 {
    /// Designs the filter for cut-off `cutoff` (Hz) at sample rate `fs` (Hz).
    pub fn new(kind: FilterKind, cutoff: f64, fs: f64) -> Result<Self, MetricError> {
        if !(fs.is_finite() && fs > 0.0 && cutoff.is_finite() && cutoff > 0.0 && cutoff < 0.5 * fs)
        {
            return Err(MetricError::Parameter(format!(
                "Butterworth: cut-off {cutoff} Hz must lie in (0, fs/2 = {} Hz)",
                0.5 * fs
            )));
        }
        // Pre-warped analogue cut-off; bilinear transform s = 2fs(1 − z⁻¹)/(1 + z⁻¹).
        let k = (std::f64::consts::PI * cutoff / fs).tan();
        // Prototype poles of order 3: s = −1 and s² + s + 1.
        let first = {
            let norm = 1.0 / (1.0 + k);
            match kind {
                FilterKind::LowPass => Section {
                    b: [k * norm, k * norm, 0.0],
                    a: [(k - 1.0) * norm, 0.0],
                },
                FilterKind::HighPass => Section {
                    b: [norm, -norm, 0.0],
                    a: [(k - 1.0) * norm, 0.0],
                },
            }
        };
        let second = {
            let q_inv = 1.0; // s² + s + 1 → 1/Q = 1
            let norm = 1.0 / (1.0 + k * q_inv + k * k);
            let a = [2.0 * (k * k - 1.0) * norm, (1.0 - k * q_inv + k * k) * norm];
            match kind {
                FilterKind::LowPass => Section {
                    b: [k * k * norm, 2.0 * k * k * norm, k * k * norm],
                    a,
                },
                FilterKind::HighPass => Section {
                    b: [norm, -2.0 * norm, norm],
                    a,
                },
            }
        };
        Ok(Self {
            sections: [first, second],
        })
    }

    /// Filters forward only (causal).
    pub fn filter(&self, x: &mut [f64]) {
        for s in &self.sections {
            s.run(x);
        }
    }

    /// Filters forward and backward: zero phase, squared magnitude.
    pub fn filtfilt(&self, x: &mut [f64]) {
        self.filter(x);
        x.reverse();
        self.filter(x);
        x.reverse();
    }

    /// |H| at frequency `f` (Hz) for sample rate `fs`.
    pub fn magnitude(&self, f: f64, fs: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f / fs;
        self.sections
            .iter()
            .map(|s| s.response(w))
            .product::<Complex<f64>>()
            .norm()
    }
}

/// Full-wave rectification.
pub fn rectify(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v.abs()).collect()
}

/// Divides by the maximum voluntary contraction value (same unit as the signal).
pub fn normalise_to_mvc(x: &[f64], mvc: f64) -> Result<Vec<f64>, MetricError> {
    if !(mvc.is_finite() && mvc > 0.0) {
        return Err(MetricError::Parameter(format!(
            "MVC {mvc} must be positive"
        )));
    }
    Ok(x.iter().map(|v| v / mvc).collect())
}

/// The envelope: rectified, normalised to MVC, low-passed at 10 Hz (3rd-order Butterworth, zero phase).
pub fn envelope(raw: &[f64], fs: f64, mvc: f64) -> Result<Vec<f64>, MetricError> {
    let mut x = normalise_to_mvc(&rectify(raw), mvc)?;
    Butterworth3::new(FilterKind::LowPass, 10.0, fs)?.filtfilt(&mut x);
    Ok(x)
}

/// The 10–500 Hz band-pass (zero phase). Needs fs > 1 kHz.
pub fn band_pass(raw: &[f64], fs: f64) -> Result<Vec<f64>, MetricError> {
    let mut x = raw.to_vec();
    Butterworth3::new(FilterKind::HighPass, 10.0, fs)?.filtfilt(&mut x);
    Butterworth3::new(FilterKind::LowPass, 500.0, fs)?.filtfilt(&mut x);
    Ok(x)
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

/// One-sided periodogram: (frequency Hz, power) per bin, DC excluded, scaled so that the powers
/// sum to the mean square of the (mean-removed) signal (Parseval).
fn power_spectrum(x: &[f64], fs: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let n2 = (n * n) as f64;
    (1..=n / 2)
        .map(|k| {
            let both_sides = if 2 * k == n { 1.0 } else { 2.0 };
            (
                k as f64 * fs / n as f64,
                both_sides * buf[k].norm_sqr() / n2,
            )
        })
        .collect()
}

/// Total power of the signal's spectrum, signal unit²: the sum of the one-sided periodogram, equal
/// to the mean square of the mean-removed signal.
pub fn total_power(x: &[f64], fs: f64) -> Result<f64, MetricError> {
    if x.len() < 8 {
        return Err(MetricError::TooFewSamples {
            metric: "total power",
            needed: 8,
            got: x.len(),
        });
    }
    Ok(power_spectrum(x, fs).iter().map(|(_, p)| p).sum())
}

/// Median frequency: the frequency dividing the spectrum's power in two halves, Hz.
pub fn median_frequency(x: &[f64], fs: f64) -> Result<f64, MetricError> {
    if x.len() < 8 {
        return Err(MetricError::TooFewSamples {
            metric: "median frequency",
            needed: 8,
            got: x.len(),
        });
    }
    let spectrum = power_spectrum(x, fs);
    let total: f64 = spectrum.iter().map(|(_, p)| p).sum();
    if total <= 0.0 {
        return Err(MetricError::NoMovement(
            "median frequency: the signal has no power".into(),
        ));
    }
    let mut acc = 0.0;
    for (f, p) in &spectrum {
        acc += p;
        if acc >= 0.5 * total {
            return Ok(*f);
        }
    }
    Ok(spectrum.last().map_or(0.0, |(f, _)| *f))
}

/// Co-contraction index of two muscle envelopes, per sample `0.5·(Lower/Higher)·(Lower + Higher)`,
/// averaged over the samples (0 when both are silent).
pub fn co_contraction_index(a: &[f64], b: &[f64]) -> Result<f64, MetricError> {
    if a.len() != b.len() || a.is_empty() {
        return Err(MetricError::TooFewSamples {
            metric: "co-contraction index",
            needed: 1,
            got: a.len().min(b.len()),
        });
    }
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            let (lo, hi) = (x.abs().min(y.abs()), x.abs().max(y.abs()));
            if hi > 0.0 {
                0.5 * (lo / hi) * (lo + hi)
            } else {
                0.0
            }
        })
        .sum();
    Ok(sum / a.len() as f64)
}

/// Fatigue index: the least-squares slope of median frequency (Hz) against repetition time (s), Hz/s.
pub fn fatigue_index(times: &[f64], median_frequencies: &[f64]) -> Result<f64, MetricError> {
    if times.len() != median_frequencies.len() || times.len() < 2 {
        return Err(MetricError::TooFewSamples {
            metric: "fatigue index (repetitions)",
            needed: 2,
            got: times.len().min(median_frequencies.len()),
        });
    }
    let n = times.len() as f64;
    let (mt, mf) = (
        times.iter().sum::<f64>() / n,
        median_frequencies.iter().sum::<f64>() / n,
    );
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, f) in times.iter().zip(median_frequencies) {
        sxy += (t - mt) * (f - mf);
        sxx += (t - mt) * (t - mt);
    }
    if sxx <= 0.0 {
        return Err(MetricError::Parameter(
            "fatigue index: repetition times are all equal".into(),
        ));
    }
    Ok(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const FS: f64 = 2000.0;

    fn sines(components: &[(f64, f64)], seconds: f64) -> Vec<f64> {
        let n = (seconds * FS) as usize;
        (0..n)
            .map(|i| {
                let t = i as f64 / FS;
                components
                    .iter()
                    .map(|(f, a)| a * (2.0 * PI * f * t).sin())
                    .sum()
            })
            .collect()
    }

    #[test]
    fn butterworth_is_butterworth() {
        let lp = Butterworth3::new(FilterKind::LowPass, 10.0, FS).unwrap();
        assert!((lp.magnitude(0.0, FS) - 1.0).abs() < 1e-12);
        assert!(
            (lp.magnitude(10.0, FS) - 0.5_f64.sqrt()).abs() < 1e-9,
            "−3 dB at fc"
        );
        // 3rd order: −60 dB per decade.
        let db = 20.0 * lp.magnitude(100.0, FS).log10();
        assert!((db + 60.0).abs() < 1.0, "{db} dB at 10 fc");
        let hp = Butterworth3::new(FilterKind::HighPass, 10.0, FS).unwrap();
        assert!((hp.magnitude(10.0, FS) - 0.5_f64.sqrt()).abs() < 1e-9);
        assert!(hp.magnitude(0.5, FS) < 1e-3 && (hp.magnitude(500.0, FS) - 1.0).abs() < 1e-3);
        assert!(Butterworth3::new(FilterKind::LowPass, 1500.0, FS).is_err());
    }

    #[test]
    fn known_median_frequency_and_power() {
        // Powers 1 : 2 : 1 at 50, 100, 150 Hz (amplitudes 1, √2, 1): median 100 Hz.
        let x = sines(&[(50.0, 1.0), (100.0, 2.0_f64.sqrt()), (150.0, 1.0)], 2.0);
        assert!((median_frequency(&x, FS).unwrap() - 100.0).abs() < 1.0);
        // A pure 80 Hz sine, after the band-pass: median 80 Hz, RMS 1/√2, power A²/2 per sample.
        let s = sines(&[(80.0, 1.0)], 2.0);
        let b = band_pass(&s, FS).unwrap();
        assert!((median_frequency(&b[400..3600], FS).unwrap() - 80.0).abs() < 1.0);
        assert!((rms(&s) - 0.5_f64.sqrt()).abs() < 1e-3);
        // Power of a unit sine: ½ (= RMS²).
        assert!((total_power(&s, FS).unwrap() - 0.5).abs() < 1e-6);
    }

    #[test]
    fn envelope_of_a_modulated_burst() {
        // 100 Hz carrier, amplitude 0.5 mV, MVC 1 mV: rectified mean of a sine is 2/π · A.
        let raw = sines(&[(100.0, 0.5)], 2.0);
        let env = envelope(&raw, FS, 1.0).unwrap();
        let mid = env[1000..3000].iter().sum::<f64>() / 2000.0;
        assert!((mid - 0.5 * 2.0 / PI).abs() < 0.01, "{mid}");
    }

    #[test]
    fn co_contraction_and_fatigue() {
        let cci = co_contraction_index(&[0.2; 100], &[0.6; 100]).unwrap();
        assert!((cci - 0.5 * (0.2 / 0.6) * 0.8).abs() < 1e-12);
        assert_eq!(co_contraction_index(&[0.0; 4], &[0.0; 4]).unwrap(), 0.0);
        // Median frequency falling 0.5 Hz per second of exercise.
        let times: Vec<f64> = (0..10).map(|i| f64::from(i) * 6.0).collect();
        let mf: Vec<f64> = times.iter().map(|t| 90.0 - 0.5 * t).collect();
        assert!((fatigue_index(&times, &mf).unwrap() + 0.5).abs() < 1e-12);
    }
}
