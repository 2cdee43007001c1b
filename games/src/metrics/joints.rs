//! Joint-space indicators (004 §3.1.3; spec `metrics.md`): range of motion against an anatomical
//! range, inter-joint coordination, cycle repeatability (CMC of the continuous relative phase), and
//! manipulability of the arm from its Jacobian.

use super::MetricError;

/// ROM = |max − min| / anatomical range (same unit, e.g. rad). 1 = the whole anatomical range used.
pub fn range_of_motion(angles: &[f64], anatomical_range: f64) -> Result<f64, MetricError> {
    if angles.is_empty() {
        return Err(MetricError::TooFewSamples {
            metric: "ROM",
            needed: 1,
            got: 0,
        });
    }
    if !(anatomical_range.is_finite() && anatomical_range > 0.0) {
        return Err(MetricError::Parameter(format!(
            "ROM: anatomical range {anatomical_range} must be positive"
        )));
    }
    let (lo, hi) = angles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
            (lo.min(*a), hi.max(*a))
        });
    Ok((hi - lo).abs() / anatomical_range)
}

/// Inter-joint coordination `R(q_i, q_j)/√(R(q_i)·R(q_j))` with `R` the zero-lag correlation of the
/// mean-removed angles (so this is Pearson's coefficient), in [−1, 1]: 1 = the joints move together.
pub fn coordination(qi: &[f64], qj: &[f64]) -> Result<f64, MetricError> {
    if qi.len() != qj.len() || qi.len() < 2 {
        return Err(MetricError::TooFewSamples {
            metric: "inter-joint coordination",
            needed: 2,
            got: qi.len().min(qj.len()),
        });
    }
    let n = qi.len() as f64;
    let (mi, mj) = (qi.iter().sum::<f64>() / n, qj.iter().sum::<f64>() / n);
    let (mut rij, mut rii, mut rjj) = (0.0, 0.0, 0.0);
    for (a, b) in qi.iter().zip(qj) {
        let (x, y) = (a - mi, b - mj);
        rij += x * y;
        rii += x * x;
        rjj += y * y;
    }
    if rii <= 0.0 || rjj <= 0.0 {
        return Err(MetricError::NoMovement(
            "inter-joint coordination: a joint does not move".into(),
        ));
    }
    Ok(rij / (rii * rjj).sqrt())
}

/// Phase angle of a joint at each sample: `atan2(ω', θ')` with θ and ω normalised to [−1, 1] over
/// the cycle (the usual continuous-relative-phase construction), rad.
fn phase(angle: &[f64], dt: f64) -> Vec<f64> {
    let n = angle.len();
    let velocity: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (angle[b] - angle[a]) / ((b - a).max(1) as f64 * dt)
        })
        .collect();
    let scale = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(*x), h.max(*x))
            });
        let (mid, half) = (0.5 * (hi + lo), 0.5 * (hi - lo));
        v.iter()
            .map(|x| if half > 0.0 { (x - mid) / half } else { 0.0 })
            .collect::<Vec<f64>>()
    };
    let (a, w) = (scale(angle), scale(&velocity));
    a.iter().zip(w).map(|(x, y)| y.atan2(*x)).collect()
}

/// Continuous relative phase of joints i and j over one cycle, rad.
pub fn continuous_relative_phase(qi: &[f64], qj: &[f64], dt: f64) -> Vec<f64> {
    phase(qi, dt)
        .iter()
        .zip(phase(qj, dt))
        .map(|(a, b)| a - b)
        .collect()
}

fn resample(v: &[f64], n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let x = k as f64 * (v.len() - 1) as f64 / (n - 1) as f64;
            let i = (x.floor() as usize).min(v.len() - 2);
            let f = x - i as f64;
            v[i] * (1.0 - f) + v[i + 1] * f
        })
        .collect()
}

/// Coefficient of multiple correlation (Kadaba et al. 1989) of waveforms across repetitions, each
/// resampled to 101 points: 1 = every cycle the same. Used on the continuous relative phase for the
/// cycle repeatability of 004.
pub fn coefficient_of_multiple_correlation(cycles: &[Vec<f64>]) -> Result<f64, MetricError> {
    if cycles.len() < 2 {
        return Err(MetricError::TooFewSamples {
            metric: "CMC (cycles)",
            needed: 2,
            got: cycles.len(),
        });
    }
    if let Some(c) = cycles.iter().find(|c| c.len() < 2) {
        return Err(MetricError::TooFewSamples {
            metric: "CMC (samples per cycle)",
            needed: 2,
            got: c.len(),
        });
    }
    let t = 101;
    let y: Vec<Vec<f64>> = cycles.iter().map(|c| resample(c, t)).collect();
    let g = y.len() as f64;
    let tf = t as f64;
    let grand = y.iter().flatten().sum::<f64>() / (g * tf);
    let mut within = 0.0;
    let mut total = 0.0;
    for k in 0..t {
        let mean_t = y.iter().map(|c| c[k]).sum::<f64>() / g;
        for c in &y {
            within += (c[k] - mean_t).powi(2);
            total += (c[k] - grand).powi(2);
        }
    }
    if total <= 0.0 {
        return Ok(1.0);
    }
    let ratio = (within / (tf * (g - 1.0))) / (total / (tf * g - 1.0));
    Ok((1.0 - ratio).max(0.0).sqrt())
}

/// Manipulability of a Jacobian `J` (rows = task dimensions, row-major): `w1 = √det(J·Jᵀ)` (Yoshikawa)
/// and `w2 = √(1 − σ_min²/σ_max²)` (0 = isotropic, 1 = singular).
pub fn manipulability(jacobian: &[Vec<f64>]) -> Result<(f64, f64), MetricError> {
    let rows = jacobian.len();
    let cols = jacobian.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 || jacobian.iter().any(|r| r.len() != cols) {
        return Err(MetricError::Parameter(
            "manipulability: the Jacobian must be a non-empty rectangular matrix".into(),
        ));
    }
    let j = nalgebra::DMatrix::from_fn(rows, cols, |r, c| jacobian[r][c]);
    let jjt = &j * j.transpose();
    let w1 = jjt.determinant().max(0.0).sqrt();
    let sv = j.singular_values();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for s in sv.iter().take(rows.min(cols)) {
        lo = lo.min(*s);
        hi = hi.max(*s);
    }
    let w2 = if hi > 0.0 {
        (1.0 - (lo * lo) / (hi * hi)).max(0.0).sqrt()
    } else {
        1.0
    };
    Ok((w1, w2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn rom_and_coordination() {
        let q: Vec<f64> = (0..100).map(|i| (f64::from(i) * 0.1).sin()).collect();
        assert!((range_of_motion(&q, 4.0).unwrap() - 0.5).abs() < 0.01);
        let twice: Vec<f64> = q.iter().map(|x| 2.0 * x + 1.0).collect();
        assert!((coordination(&q, &twice).unwrap() - 1.0).abs() < 1e-12);
        let opposite: Vec<f64> = q.iter().map(|x| -x).collect();
        assert!((coordination(&q, &opposite).unwrap() + 1.0).abs() < 1e-12);
        assert!(coordination(&q, &vec![0.0; 100]).is_err());
    }

    #[test]
    fn cmc_of_identical_and_noisy_cycles() {
        let cycle = |shift: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| (2.0 * PI * i as f64 / n as f64 + shift).sin())
                .collect()
        };
        let same = vec![cycle(0.0, 200), cycle(0.0, 180), cycle(0.0, 220)];
        assert!((coefficient_of_multiple_correlation(&same).unwrap() - 1.0).abs() < 1e-3);
        let varied = vec![cycle(0.0, 200), cycle(0.8, 200), cycle(-0.8, 200)];
        let cmc = coefficient_of_multiple_correlation(&varied).unwrap();
        assert!(cmc < 0.95 && cmc > 0.0, "{cmc}");
        // CRP of two joints in phase is constant 0.
        let a = cycle(0.0, 200);
        let crp = continuous_relative_phase(&a, &a, 0.01);
        assert!(crp.iter().all(|x| x.abs() < 1e-12));
    }

    #[test]
    fn manipulability_of_a_planar_two_link_arm() {
        // Two 0.3 m links at elbow angle θ2: det(J) = l1·l2·sin θ2.
        let (l1, l2, q1, q2) = (0.3_f64, 0.3_f64, 0.4_f64, 1.2_f64);
        let j = vec![
            vec![-l1 * q1.sin() - l2 * (q1 + q2).sin(), -l2 * (q1 + q2).sin()],
            vec![l1 * q1.cos() + l2 * (q1 + q2).cos(), l2 * (q1 + q2).cos()],
        ];
        let (w1, w2) = manipulability(&j).unwrap();
        assert!((w1 - l1 * l2 * q2.sin()).abs() < 1e-12);
        assert!(w2 > 0.0 && w2 < 1.0);
        // Stretched arm: singular.
        let s = vec![vec![0.0, 0.0], vec![0.6, 0.3]];
        let (w1, w2) = manipulability(&s).unwrap();
        assert!(w1.abs() < 1e-12 && (w2 - 1.0).abs() < 1e-12);
        // Isotropic.
        let (_, w2) = manipulability(&[vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
        assert!(w2.abs() < 1e-12);
    }
}
