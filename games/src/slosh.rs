//! Liquid in a held glass: when it spills.
//!
//! The free surface's first sloshing mode is modelled as the usual equivalent oscillator (the
//! linear potential-flow mode of an upright cylinder; Ibrahim, *Liquid Sloshing Dynamics*, 2005,
//! ch. 2): the surface slope `s` (a 2-vector, rise per metre across the glass) obeys
//! `s̈ + 2ζω ṡ + ω² s = −ω² a_h / g_eff`, with `ω² = 1.841·g/r·tanh(1.841·d/r)` for radius r and
//! liquid depth d, `a_h` the glass's horizontal acceleration and `g_eff = g + a_z`. Tilting the
//! glass adds its own slope. Liquid spills where the surface at the rim rises above it:
//! `r·|s + tilt| > freeboard`; the level then falls at `spill_rate·(r·|s + tilt| − freeboard)`,
//! which lowers the surface until it stops. Slow, smooth movements keep `s ≈ a/g` small; a tremor
//! near the mode's frequency (3–4 Hz for a 3 cm glass) is amplified by `1/(2ζ)` and spills.

/// First root of J1′, the cylinder's first sloshing mode.
const FIRST_MODE: f64 = 1.841;
/// Gravity, m/s².
const G: f64 = 9.81;

/// The liquid's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slosh {
    radius: f64,
    height: f64,
    level: f64,
    initial_level: f64,
    damping_ratio: f64,
    spill_rate: f64,
    slope: [f64; 2],
    slope_rate: [f64; 2],
    last_velocity: Option<[f64; 3]>,
}

impl Slosh {
    /// A glass of `radius` and `height` (m) filled to `fill` (0–1) of its height, with the mode's
    /// damping ratio and the spill rate (1/s).
    pub fn new(radius: f64, height: f64, fill: f64, damping_ratio: f64, spill_rate: f64) -> Self {
        let level = height * fill.clamp(0.0, 1.0);
        Self {
            radius,
            height,
            level,
            initial_level: level,
            damping_ratio,
            spill_rate,
            slope: [0.0; 2],
            slope_rate: [0.0; 2],
            last_velocity: None,
        }
    }

    /// The mode's angular frequency now, rad/s.
    pub fn mode_frequency(&self) -> f64 {
        let depth = self.level.max(1e-4);
        (FIRST_MODE * G / self.radius * (FIRST_MODE * depth / self.radius).tanh()).sqrt()
    }

    /// Liquid left, as a fraction of what was poured (0–1).
    pub fn remaining(&self) -> f64 {
        if self.initial_level > 0.0 {
            self.level / self.initial_level
        } else {
            0.0
        }
    }

    /// The free surface's slope from its sloshing (x and y, dz/dx and dz/dy; 0: level), for the
    /// water drawn moving.
    pub fn surface_slope(&self) -> [f64; 2] {
        self.slope
    }

    /// Height of the surface at the rim above the rim, m (positive: spilling).
    pub fn overflow(&self, tilt_slope: [f64; 2]) -> f64 {
        let s = [self.slope[0] + tilt_slope[0], self.slope[1] + tilt_slope[1]];
        self.radius * (s[0] * s[0] + s[1] * s[1]).sqrt() - (self.height - self.level)
    }

    /// Forgets the last velocity (the glass was put down or picked up: no acceleration spike).
    pub fn settle(&mut self) {
        self.last_velocity = None;
    }

    /// Steps by `dt` (s) with the glass's velocity (m/s) and the slope its tilt adds (the glass
    /// axis' x and y over its z); returns the fraction of the poured liquid spilled in this step.
    pub fn step(&mut self, velocity: [f64; 3], tilt_slope: [f64; 2], dt: f64) -> f64 {
        let acceleration = match self.last_velocity {
            Some(v) if dt > 0.0 => [
                (velocity[0] - v[0]) / dt,
                (velocity[1] - v[1]) / dt,
                (velocity[2] - v[2]) / dt,
            ],
            _ => [0.0; 3],
        };
        self.last_velocity = Some(velocity);
        let g_eff = (G + acceleration[2]).max(0.1 * G);
        let w = self.mode_frequency();
        for i in 0..2 {
            let forcing = -w * w * acceleration[i] / g_eff;
            let accel =
                forcing - 2.0 * self.damping_ratio * w * self.slope_rate[i] - w * w * self.slope[i];
            // Semi-implicit Euler: ω·dt ≈ 0.02 at 1 kHz, far inside its bound.
            self.slope_rate[i] += accel * dt;
            self.slope[i] += self.slope_rate[i] * dt;
        }
        let over = self.overflow(tilt_slope);
        if over > 0.0 && self.level > 0.0 && self.initial_level > 0.0 {
            let drop = (self.spill_rate * over * dt).min(self.level);
            self.level -= drop;
            drop / self.initial_level
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shake(frequency: f64, acceleration: f64, seconds: f64) -> Slosh {
        let mut s = Slosh::new(0.03, 0.11, 0.9, 0.05, 5.0);
        let w = std::f64::consts::TAU * frequency;
        let dt = 0.001;
        for i in 0..(seconds / dt) as usize {
            let t = i as f64 * dt;
            // a = A sin(wt) → v = −A/w cos(wt).
            let v = -acceleration / w * (w * t).cos();
            s.step([v, 0.0, 0.0], [0.0; 2], dt);
        }
        s
    }

    #[test]
    fn mode_frequency_of_a_3_cm_glass() {
        let s = Slosh::new(0.03, 0.11, 0.9, 0.05, 5.0);
        let f = s.mode_frequency() / std::f64::consts::TAU;
        assert!((3.8..4.0).contains(&f), "{f} Hz");
    }

    #[test]
    fn slow_movement_keeps_it_tremor_at_resonance_spills() {
        // A 0.5 Hz carry at 1 m/s² (a brisk reach): nothing spills.
        assert!(shake(0.5, 1.0, 5.0).remaining() > 0.999_999);
        // 1 m/s² at 3.9 Hz: amplified ~10×, it spills.
        assert!(shake(3.9, 1.0, 5.0).remaining() < 0.99);
        // A sudden, steady 1.5 m/s² overshoots to twice its static slope (s = 0.31, r·s = 9 mm <
        // 11 mm freeboard) and does not spill; a sudden 2 m/s² (12 mm at the overshoot) does.
        let step_in = |a: f64| {
            let mut s = Slosh::new(0.03, 0.11, 0.9, 0.05, 5.0);
            for i in 0..3000 {
                s.step([a * f64::from(i) * 0.001, 0.0, 0.0], [0.0; 2], 0.001);
            }
            s.remaining()
        };
        assert!(step_in(1.5) > 0.999_999);
        assert!(step_in(2.0) < 0.999_999);
        // Tipped 30° (slope 0.58, r·s = 17 mm): it spills down to where the rim holds it.
        let mut s = Slosh::new(0.03, 0.11, 0.9, 0.05, 5.0);
        for _ in 0..5000 {
            s.step([0.0; 3], [0.577, 0.0], 0.001);
        }
        let left = s.remaining();
        assert!(left < 0.95 && left > 0.8, "{left}");
        assert!(s.overflow([0.577, 0.0]) < 1e-4);
    }
}
