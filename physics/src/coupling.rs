//! The virtual (haptic) coupling between a device point and a simulated proxy (003 §3.3, after
//! Colgate's virtual coupling and Adams & Hannaford's two-port).
//!
//! Two views of the same passive element:
//! - [`VirtualCoupling`]: the spring-damper the device renders from its own fresh position, given the
//!   proxy's state, `F_c = K_c(x_p − x_d) + B_c(v_p − v_d)` on the device and `−F_c` on the proxy.
//! - [`CouplingImpedance`]: the thesis's discrete coupling impedance (eq 3.7)
//!   `Z(z) = m·b·(z − 1) / ((m + b·T)·z − m)`, with its frequency response and a
//!   [`CouplingImpedanceFilter`] that realises it as a difference equation from velocity to force.
//!
//! Note on eq 3.7: the thesis labels it the discretisation of `Z(s) = m·s + b` (eq 3.6). Substituting
//! the backward difference `s = (z − 1)/(T·z)` shows it is exactly the discretisation of the *series*
//! mass–damper `m·b·s/(m·s + b)` (a mass in series with a damper, which behaves as `m·s` at low
//! frequency and as `b` at high frequency), not of the parallel `m·s + b`. Both continuous forms are
//! given here; the tests show which one eq 3.7 follows.

use crate::error::{ParameterError, non_negative, positive};
use num_complex::Complex64;

/// Spring-damper coupling gains (per axis, the same on all axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualCoupling {
    /// Coupling stiffness K_c, N/m, ≥ 0. Default 1 000 N/m.
    pub stiffness: f64,
    /// Coupling damping B_c, N·s/m, ≥ 0. Default 10 N·s/m.
    pub damping: f64,
}

impl Default for VirtualCoupling {
    fn default() -> Self {
        Self {
            stiffness: 1_000.0,
            damping: 10.0,
        }
    }
}

impl VirtualCoupling {
    /// Validates the gains.
    pub fn new(stiffness: f64, damping: f64) -> Result<Self, ParameterError> {
        Ok(Self {
            stiffness: non_negative("stiffness", stiffness, "N/m")?,
            damping: non_negative("damping", damping, "N·s/m")?,
        })
    }

    /// Force on the device, N per axis: `K_c(x_p − x_d) + B_c(v_p − v_d)`. The proxy receives the
    /// negation.
    #[inline]
    pub fn force_on_device<const N: usize>(
        &self,
        device_position: &[f64; N],
        device_velocity: &[f64; N],
        proxy_position: &[f64; N],
        proxy_velocity: &[f64; N],
    ) -> [f64; N] {
        let mut out = [0.0; N];
        for (i, f) in out.iter_mut().enumerate() {
            *f = self.stiffness * (proxy_position[i] - device_position[i])
                + self.damping * (proxy_velocity[i] - device_velocity[i]);
        }
        out
    }
}

/// The discrete coupling impedance of eq 3.7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingImpedance {
    /// Coupling mass m, kg, > 0.
    pub mass: f64,
    /// Coupling damping b, N·s/m, > 0.
    pub damping: f64,
    /// Sample period T, s, > 0.
    pub dt: f64,
}

impl CouplingImpedance {
    /// Validates the parameters.
    pub fn new(mass: f64, damping: f64, dt: f64) -> Result<Self, ParameterError> {
        Ok(Self {
            mass: positive("mass", mass, f64::INFINITY, "kg")?,
            damping: positive("damping", damping, f64::INFINITY, "N·s/m")?,
            dt: positive("dt", dt, 1.0, "s")?,
        })
    }

    /// `Z(z)` at `z = e^{jωT}`, N·s/m.
    pub fn discrete_response(&self, omega: f64) -> Complex64 {
        let (m, b, t) = (self.mass, self.damping, self.dt);
        let z = Complex64::from_polar(1.0, omega * t);
        (m * b) * (z - 1.0) / ((m + b * t) * z - m)
    }

    /// The series mass–damper `m·b·s/(m·s + b)` at `s = jω`, which eq 3.7 discretises.
    pub fn series_continuous_response(&self, omega: f64) -> Complex64 {
        let s = Complex64::new(0.0, omega);
        (self.mass * self.damping) * s / (self.mass * s + self.damping)
    }

    /// The parallel `m·s + b` at `s = jω` (the label of eq 3.6).
    pub fn parallel_continuous_response(&self, omega: f64) -> Complex64 {
        Complex64::new(self.damping, self.mass * omega)
    }

    /// A filter that realises `Z(z)`: force from velocity samples.
    pub fn filter(&self) -> CouplingImpedanceFilter {
        let (m, b, t) = (self.mass, self.damping, self.dt);
        CouplingImpedanceFilter {
            feedback: m / (m + b * t),
            gain: m * b / (m + b * t),
            previous_force: 0.0,
            previous_velocity: 0.0,
        }
    }
}

/// `(m + bT)·f_k − m·f_{k−1} = m·b·(v_k − v_{k−1})`: the difference equation of eq 3.7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingImpedanceFilter {
    feedback: f64,
    gain: f64,
    previous_force: f64,
    previous_velocity: f64,
}

impl CouplingImpedanceFilter {
    /// Takes the velocity sample `v_k` (m/s) and returns the force `f_k` (N).
    #[inline]
    pub fn step(&mut self, velocity: f64) -> f64 {
        let f =
            self.feedback * self.previous_force + self.gain * (velocity - self.previous_velocity);
        self.previous_force = f;
        self.previous_velocity = velocity;
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn uniform(rng: &mut ChaCha8Rng) -> f64 {
        use rand::RngExt;
        rng.random_range(-1.0..1.0)
    }

    fn coupling() -> CouplingImpedance {
        CouplingImpedance::new(0.5, 20.0, 0.001).unwrap()
    }

    /// 003 eq 3.7 against its continuous form at low frequency (ωT ≪ 1): relative error is O(ωT).
    #[test]
    fn eq_3_7_matches_series_mass_damper_at_low_frequency() {
        let c = coupling();
        for hz in [0.1, 1.0, 5.0, 10.0] {
            let w = 2.0 * std::f64::consts::PI * hz;
            let d = c.discrete_response(w);
            let s = c.series_continuous_response(w);
            let rel = (d - s).norm() / s.norm();
            assert!(rel < 2.0 * w * c.dt, "{hz} Hz: rel error {rel}");
        }
        // And the high-frequency limit (Nyquist) is b/(1 + bT/(2m)) → b as T → 0.
        let nyquist = c.discrete_response(std::f64::consts::PI / c.dt);
        let expect = 2.0 * c.mass * c.damping / (2.0 * c.mass + c.damping * c.dt);
        assert!((nyquist.re - expect).abs() < 1e-9 && nyquist.im.abs() < 1e-9);
    }

    /// The thesis's label for eq 3.7 is `m·s + b` (eq 3.6). At low frequency that is `≈ b`, while eq 3.7
    /// is `≈ j·ω·m`: documented here so the mismatch is not rediscovered.
    #[test]
    fn eq_3_7_is_not_the_parallel_ms_plus_b() {
        let c = coupling();
        let w = 2.0 * std::f64::consts::PI * 0.5;
        let d = c.discrete_response(w);
        let p = c.parallel_continuous_response(w);
        assert!((d - p).norm() / p.norm() > 0.5);
        assert!(d.norm() < 0.1 * c.damping);
    }

    /// Passive: Re Z(e^{jωT}) ≥ 0 up to Nyquist, and from rest the energy into the coupling,
    /// T·Σ f·v, is never negative for random velocity inputs.
    #[test]
    fn coupling_impedance_is_passive() {
        let c = coupling();
        for i in 0..=1000 {
            let w = f64::from(i) / 1000.0 * std::f64::consts::PI / c.dt;
            assert!(c.discrete_response(w).re >= -1e-12, "ω = {w}");
        }
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let mut filter = c.filter();
            let mut energy = 0.0;
            let amplitude = 0.5 * (1.0 + uniform(&mut rng));
            for _ in 0..5000 {
                let v = amplitude * uniform(&mut rng);
                let f = filter.step(v);
                energy += c.dt * f * v;
                assert!(energy >= -1e-12, "energy {energy}");
            }
        }
    }

    #[test]
    fn spring_damper_coupling_is_equal_and_opposite_by_construction() {
        let vc = VirtualCoupling::new(2000.0, 5.0).unwrap();
        let f = vc.force_on_device(&[0.0, 0.1], &[0.0, 0.0], &[0.01, 0.1], &[0.0, -0.2]);
        assert!((f[0] - 20.0).abs() < 1e-12);
        assert!((f[1] + 1.0).abs() < 1e-12);
        assert!(VirtualCoupling::new(-1.0, 0.0).is_err());
    }
}
