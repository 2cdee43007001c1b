//! The minimum-jerk reference (Flash & Hogan; 004 L885):
//! `τ = t/t_m`, `s(τ) = L·(10τ³ − 15τ⁴ + 6τ⁵)`, point `p_i + s/L·(p_f − p_i)`.

use crate::error::{ParameterError, in_range, positive};

/// A straight minimum-jerk movement from `start` to `end` in `duration` seconds, in `N` dimensions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumJerk<const N: usize> {
    start: [f64; N],
    end: [f64; N],
    duration: f64,
}

impl<const N: usize> MinimumJerk<N> {
    /// `duration` t_m in seconds, > 0 (004 uses 5, 7.5 and 10 s). Points must be finite.
    pub fn new(start: [f64; N], end: [f64; N], duration: f64) -> Result<Self, ParameterError> {
        positive("duration", duration, f64::INFINITY, "s")?;
        for (name, p) in [("start", &start), ("end", &end)] {
            for &x in p {
                in_range(name, x, f64::NEG_INFINITY, f64::INFINITY, "m")?;
            }
        }
        Ok(Self {
            start,
            end,
            duration,
        })
    }

    /// Movement duration t_m, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Distance L = |p_f − p_i|, m.
    pub fn length(&self) -> f64 {
        self.start
            .iter()
            .zip(self.end.iter())
            .map(|(a, b)| (b - a) * (b - a))
            .sum::<f64>()
            .sqrt()
    }

    /// Normalised profile at time `t` (s), clamped to [0, t_m]: (s/L, its first and second time
    /// derivatives in 1/s and 1/s²).
    #[inline]
    pub fn profile(&self, t: f64) -> (f64, f64, f64) {
        let tm = self.duration;
        let tau = (t / tm).clamp(0.0, 1.0);
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - tau) * (1.0 - tau) / tm;
        let dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (tm * tm);
        (s, ds, dds)
    }

    /// Position, velocity and acceleration at time `t` (s); held at the ends outside [0, t_m].
    #[inline]
    pub fn sample(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let (s, ds, dds) = self.profile(t);
        let mut p = [0.0; N];
        let mut v = [0.0; N];
        let mut a = [0.0; N];
        for i in 0..N {
            let delta = self.end[i] - self.start[i];
            p[i] = self.start[i] + s * delta;
            v[i] = ds * delta;
            a[i] = dds * delta;
        }
        (p, v, a)
    }

    /// Path length covered at time `t`, s(t) in m.
    pub fn distance(&self, t: f64) -> f64 {
        self.profile(t).0 * self.length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: Flash & Hogan's profile as used in 004 (t_m ∈ {5, 7.5, 10} s); derived checks of spec §5.
    #[test]
    fn endpoints_peak_speed_and_duration_above_ten_percent() {
        for tm in [5.0, 7.5, 10.0] {
            let mj = MinimumJerk::new([0.0, 0.0], [0.14, 0.0], tm).unwrap();
            let l = mj.length();
            assert_eq!(mj.distance(0.0), 0.0);
            assert!((mj.distance(tm) - l).abs() < 1e-15);
            // Peak speed at t_m/2: 1.875 L/t_m.
            let speed = |t: f64| {
                let (_, v, _) = mj.sample(t);
                (v[0] * v[0] + v[1] * v[1]).sqrt()
            };
            let n = 100_000;
            let dt = tm / f64::from(n);
            let peak = (0..=n)
                .map(|i| speed(f64::from(i) * dt))
                .fold(0.0, f64::max);
            assert!((peak - 1.875 * l / tm).abs() < 1e-9, "tm {tm}: peak {peak}");
            // Time above 10 % of peak speed: 0.827 t_m (to the 3 digits published).
            let above = (0..n)
                .filter(|&i| speed((f64::from(i) + 0.5) * dt) > 0.1 * peak)
                .count();
            let duration = f64::from(u32::try_from(above).unwrap()) * dt;
            assert!(
                (duration / tm - 0.827).abs() < 5e-4,
                "tm {tm}: {}",
                duration / tm
            );
            // Peak acceleration 5.7735 L/t_m².
            let peak_acc = (0..=n)
                .map(|i| mj.sample(f64::from(i) * dt).2[0].abs())
                .fold(0.0, f64::max);
            assert!((peak_acc - 5.7735 * l / (tm * tm)).abs() < 1e-4 * l / (tm * tm));
        }
    }

    #[test]
    fn holds_outside_the_movement_and_rejects_bad_input() {
        let mj = MinimumJerk::new([1.0], [2.0], 5.0).unwrap();
        assert_eq!(mj.sample(-1.0), ([1.0], [0.0], [0.0]));
        assert_eq!(mj.sample(6.0).0, [2.0]);
        assert!(MinimumJerk::new([0.0], [1.0], 0.0).is_err());
        assert!(MinimumJerk::new([f64::NAN], [1.0], 1.0).is_err());
    }
}
