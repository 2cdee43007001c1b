//! Global scores and levels of the bio-cooperative controller (004 §3.1.3, eqs 3.2–3.7, and
//! §5, eqs 5.1–5.3): the indicators normalised to [0, 1] (higher = better), their weighted sums
//! C_K and C_t, the discrete levels and their stiffness and duration, and the continuous law.
//!
//! Normalisation (004: "normalized with respect to their maximum and adjusted in order to increase
//! with motor recovery"); the transforms chosen here:
//! - aiming angle φ: `φ' = 1 − φ/π` (0 rad → 1, pointing backward → 0);
//! - MAPR: already in [0, 1] and higher is better;
//! - inter-joint coordination q14, q24 ∈ [−1, 1]: `q' = |q|` (coordinated either way → 1);
//! - UMF, UPF: divided by a reference maximum (the patient's best or the healthy value), clamped.

use serde::Serialize;

/// Indicators normalised to [0, 1], higher = better.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NormalisedIndicators {
    /// φ'.
    pub aiming: f64,
    /// MAPR'.
    pub mapr: f64,
    /// q'14 (shoulder flexion–elbow coordination).
    pub q14: f64,
    /// q'24 (shoulder abduction–elbow coordination).
    pub q24: f64,
    /// UMF'.
    pub useful_mean_force: f64,
    /// UPF'.
    pub useful_peak_force: f64,
}

/// `φ' = 1 − φ/π`.
pub fn normalise_aiming(angle_rad: f64) -> f64 {
    (1.0 - angle_rad.abs() / std::f64::consts::PI).clamp(0.0, 1.0)
}

/// `q' = |q|` for a correlation in [−1, 1].
pub fn normalise_coordination(q: f64) -> f64 {
    q.abs().clamp(0.0, 1.0)
}

/// `x / reference`, clamped to [0, 1]; 0 when the reference is not positive.
pub fn normalise_by_reference(x: f64, reference: f64) -> f64 {
    if reference > 0.0 {
        (x / reference).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// C_K = ½φ' + ⅛q'14 + ⅛q'24 + ⅛UMF' + ⅛UPF' (004 eq 5.1).
pub fn c_k(n: &NormalisedIndicators) -> f64 {
    0.5 * n.aiming + 0.125 * (n.q14 + n.q24 + n.useful_mean_force + n.useful_peak_force)
}

/// C_t = ½MAPR' + ⅛q'14 + ⅛q'24 + ⅛UMF' + ⅛UPF' (004 eq 5.2).
pub fn c_t(n: &NormalisedIndicators) -> f64 {
    0.5 * n.mapr + 0.125 * (n.q14 + n.q24 + n.useful_mean_force + n.useful_peak_force)
}

/// Performance level 1 (worst) to 3 (best) from a score: [0, 0.5) → 1, [0.5, 0.75) → 2,
/// [0.75, 1] → 3 (004 eq 5.3; C = 1 is level 3).
pub fn level(score: f64) -> u8 {
    if score < 0.5 {
        1
    } else if score < 0.75 {
        2
    } else {
        3
    }
}

/// Assistance stiffness for a level, N/m: 1000, 300, 0.1 (004 §5: worse performance, more help).
pub fn stiffness_for_level(level: u8) -> f64 {
    match level {
        1 => 1000.0,
        2 => 300.0,
        _ => 0.1,
    }
}

/// Movement duration for a level, s: 10, 7.5, 5.
pub fn duration_for_level(level: u8) -> f64 {
    match level {
        1 => 10.0,
        2 => 7.5,
        _ => 5.0,
    }
}

/// Bounds and gains of the continuous law (004 eqs 3.6–3.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousAdaptation {
    /// λ_k, N/m. Default 1000.
    pub stiffness_gain: f64,
    /// λ_t, s. Default 10.
    pub duration_gain: f64,
    /// K range, N/m. Default [0.1, 1000].
    pub stiffness_range: (f64, f64),
    /// t range, s. Default [5, 10].
    pub duration_range: (f64, f64),
}

impl Default for ContinuousAdaptation {
    fn default() -> Self {
        Self {
            stiffness_gain: 1000.0,
            duration_gain: 10.0,
            stiffness_range: (0.1, 1000.0),
            duration_range: (5.0, 10.0),
        }
    }
}

impl ContinuousAdaptation {
    /// `K(n) = K(n−1) − λ_k(ws(n) − ws(n−1))`, clamped.
    pub fn stiffness(&self, previous: f64, score: f64, previous_score: f64) -> f64 {
        (previous - self.stiffness_gain * (score - previous_score))
            .clamp(self.stiffness_range.0, self.stiffness_range.1)
    }

    /// `t(n) = t(n−1) − λ_t(ws*(n) − ws*(n−1))`, clamped.
    pub fn duration(&self, previous: f64, score: f64, previous_score: f64) -> f64 {
        (previous - self.duration_gain * (score - previous_score))
            .clamp(self.duration_range.0, self.duration_range.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 004 ch. 5, subject 1, planar, simulated stroke, direction E: φ' 0.44, MAPR 0.70, q14 0.03,
    /// q24 0.67, UMF 0.57, UPF 0.06 → C_K 0.39, C_t 0.52 → K 1000 N/m, t 7.5 s.
    #[test]
    fn published_example_row() {
        let n = NormalisedIndicators {
            aiming: 0.44,
            mapr: 0.70,
            q14: 0.03,
            q24: 0.67,
            useful_mean_force: 0.57,
            useful_peak_force: 0.06,
        };
        let (ck, ct) = (c_k(&n), c_t(&n));
        assert!((ck - 0.39).abs() < 0.005, "C_K {ck}");
        assert!((ct - 0.52).abs() < 0.005, "C_t {ct}");
        assert_eq!(stiffness_for_level(level(ck)), 1000.0);
        assert_eq!(duration_for_level(level(ct)), 7.5);
    }

    #[test]
    fn level_boundaries() {
        assert_eq!(level(0.0), 1);
        assert_eq!(level(0.4999), 1);
        assert_eq!(level(0.5), 2);
        assert_eq!(level(0.7499), 2);
        assert_eq!(level(0.75), 3);
        assert_eq!(level(1.0), 3);
        assert_eq!((stiffness_for_level(3), duration_for_level(3)), (0.1, 5.0));
    }

    #[test]
    fn continuous_law_and_clamping() {
        let c = ContinuousAdaptation::default();
        // Better score → less stiffness and less time.
        assert!((c.stiffness(500.0, 0.6, 0.5) - 400.0).abs() < 1e-9);
        assert!((c.duration(7.5, 0.6, 0.5) - 6.5).abs() < 1e-9);
        assert_eq!(c.stiffness(500.0, 1.0, 0.0), 0.1);
        assert_eq!(c.stiffness(500.0, 0.0, 1.0), 1000.0);
        assert_eq!(c.duration(7.5, 0.0, 1.0), 10.0);
        assert_eq!(normalise_aiming(0.0), 1.0);
        assert_eq!(normalise_aiming(std::f64::consts::PI), 0.0);
        assert_eq!(normalise_by_reference(3.0, 2.0), 1.0);
    }
}
