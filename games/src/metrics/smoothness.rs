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
    let bits = (speed.len() as f64).log2().ceil() as u32 + params.padding_level;
    let nfft = 1_usize << bits.min(30);
    let mut buffer: Vec<Complex<f64>> = speed.iter().map(|&v| Complex::new(v, 0.0)).collect();
    buffer.resize(nfft, Complex::new(0.0, 0.0));
    FftPlanner::new()
        .plan_fft_forward(nfft)
        .process(&mut buffer);
    let magnitude: Vec<f64> = buffer.iter().map(|c| c.norm()).collect();
    let peak = magnitude.iter().cloned().fold(0.0, f64::max);
    if peak <= 0.0 {
        return Err(MetricError::NoMovement(
            "SPARC: the speed profile is zero".into(),
        ));
    }
    let df = fs / nfft as f64;
    // Bins with f ≤ fc, normalised.
    let selected: Vec<(f64, f64)> = magnitude
        .iter()
        .enumerate()
        .map(|(i, m)| (i as f64 * df, m / peak))
        .take_while(|(f, _)| *f <= params.cutoff)
        .collect();
    let first = selected
        .iter()
        .position(|(_, m)| *m >= params.amplitude_threshold);
    let last = selected
        .iter()
        .rposition(|(_, m)| *m >= params.amplitude_threshold);
    let (Some(first), Some(last)) = (first, last) else {
        return Err(MetricError::NoMovement(
            "SPARC: no spectrum above the amplitude threshold".into(),
        ));
    };
    let band = &selected[first..=last];
    let span = band[band.len() - 1].0 - band[0].0;
    if span <= 0.0 {
        return Ok(0.0);
    }
    Ok(-band
        .windows(2)
        .map(|w| {
            let dfn = (w[1].0 - w[0].0) / span;
            let dm = w[1].1 - w[0].1;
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
