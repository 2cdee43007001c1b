//! Discretisation of the second-order model `m·q̈ + b·q̇ + k·q = u` that every interaction law
//! here is built on (admittance, hybrid impedance, the simulated plants of `rehab-device`).
//!
//! The default is the exact zero-order-hold map: for an input held constant over the step, the
//! discrete state equals the continuous solution at the sample instants, for any step, mass,
//! damping and stiffness (including `k = 0` and `b = 0`). It is computed once, at construction,
//! from the matrix exponential of the augmented system; a step is then six multiply-adds.

use crate::error::{ParameterError, non_negative, positive};

/// How a continuous second-order model is turned into a discrete step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Discretisation {
    /// Exact solution for an input held constant over the step (zero-order hold). Stable for every
    /// step size whenever the continuous model is stable. Default.
    #[default]
    ExactZeroOrderHold,
    /// Semi-implicit (symplectic) Euler: `v += T·a(q, v); q += T·v`. Cheap and common, and unstable
    /// for stiff, lightly damped gains once `T` passes the bound `ω²T² + 2(b/m)T < 4`.
    /// Kept to show that bound (the wrist robot's gains diverge at 1.3 ms) and for comparisons.
    SemiImplicitEuler,
}

/// A linear discrete step `[q, v]' = Φ·[q, v] + Γ·u` of `m·q̈ + b·q̇ + k·q = u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteSecondOrder {
    /// State transition Φ, row-major: `[[∂q'/∂q, ∂q'/∂v], [∂v'/∂q, ∂v'/∂v]]`.
    pub phi: [[f64; 2]; 2],
    /// Input map Γ: `[∂q'/∂u, ∂v'/∂u]`.
    pub gamma: [f64; 2],
    /// Inverse mass, 1/kg, kept to report accelerations.
    pub inverse_mass: f64,
    /// Damping b, N·s/m.
    pub damping: f64,
    /// Stiffness k, N/m.
    pub stiffness: f64,
}

impl DiscreteSecondOrder {
    /// Builds the step for mass `m > 0` (kg), damping `b ≥ 0` (N·s/m), stiffness `k ≥ 0` (N/m) and step
    /// `dt > 0` (s, at most 1 s).
    pub fn new(
        mass: f64,
        damping: f64,
        stiffness: f64,
        dt: f64,
        discretisation: Discretisation,
    ) -> Result<Self, ParameterError> {
        let m = positive("mass", mass, f64::INFINITY, "kg")?;
        let b = non_negative("damping", damping, "N·s/m")?;
        let k = non_negative("stiffness", stiffness, "N/m")?;
        let t = positive("dt", dt, 1.0, "s")?;
        let (phi, gamma) = match discretisation {
            Discretisation::ExactZeroOrderHold => exact_zoh(m, b, k, t),
            Discretisation::SemiImplicitEuler => {
                let c = 1.0 - t * b / m;
                (
                    [[1.0 - t * t * k / m, t * c], [-t * k / m, c]],
                    [t * t / m, t / m],
                )
            }
        };
        if phi
            .iter()
            .flatten()
            .chain(gamma.iter())
            .any(|x| !x.is_finite())
        {
            return Err(ParameterError::Inconsistent(format!(
                "discretising m = {m} kg, b = {b} N·s/m, k = {k} N/m at dt = {t} s overflowed"
            )));
        }
        Ok(Self {
            phi,
            gamma,
            inverse_mass: 1.0 / m,
            damping: b,
            stiffness: k,
        })
    }

    /// Advances `(q, v)` by one step under the input `u` (N) held over the step.
    #[inline]
    pub fn step(&self, q: f64, v: f64, u: f64) -> (f64, f64) {
        let [[a, b], [c, d]] = self.phi;
        let [g0, g1] = self.gamma;
        (a * q + b * v + g0 * u, c * q + d * v + g1 * u)
    }

    /// Acceleration `q̈ = (u − k·q − b·v)/m` of the continuous model at a state (m/s²).
    #[inline]
    pub fn acceleration(&self, q: f64, v: f64, u: f64) -> f64 {
        (u - self.stiffness * q - self.damping * v) * self.inverse_mass
    }

    /// Spectral radius of Φ: below 1 the step is asymptotically stable.
    pub fn spectral_radius(&self) -> f64 {
        let [[a, b], [c, d]] = self.phi;
        let trace = a + d;
        let det = a * d - b * c;
        let disc = trace * trace / 4.0 - det;
        if disc >= 0.0 {
            let r = disc.sqrt();
            (trace / 2.0 + r).abs().max((trace / 2.0 - r).abs())
        } else {
            // Complex pair: |λ|² = det.
            det.abs().sqrt()
        }
    }
}

type Mat3 = [[f64; 3]; 3];

fn mat_mul(x: &Mat3, y: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (row_out, row_x) in out.iter_mut().zip(x.iter()) {
        for (j, cell) in row_out.iter_mut().enumerate() {
            *cell = row_x
                .iter()
                .zip(y.iter())
                .map(|(xik, row_y)| xik * row_y[j])
                .sum();
        }
    }
    out
}

/// exp([[0, 1, 0], [−k/m, −b/m, 1/m], [0, 0, 0]]·T) by scaling and squaring with a Taylor series;
/// the top-left block is Φ and the top-right column Γ (Van Loan's construction).
fn exact_zoh(m: f64, b: f64, k: f64, t: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let a: Mat3 = [
        [0.0, t, 0.0],
        [-k / m * t, -b / m * t, t / m],
        [0.0, 0.0, 0.0],
    ];
    let norm = a
        .iter()
        .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    // Scale so that the series converges fast: ‖A/2^s‖ ≤ 0.5.
    let mut squarings = 0_u32;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < 64 {
        scale *= 0.5;
        squarings += 1;
    }
    let scaled: Mat3 = a.map(|row| row.map(|x| x * scale));
    let mut result: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut term = result;
    for n in 1..=24 {
        term = mat_mul(&term, &scaled);
        let inv_n = 1.0 / f64::from(n);
        term = term.map(|row| row.map(|x| x * inv_n));
        for (r, tr) in result.iter_mut().zip(term.iter()) {
            for (x, y) in r.iter_mut().zip(tr.iter()) {
                *x += y;
            }
        }
    }
    for _ in 0..squarings {
        result = mat_mul(&result, &result);
    }
    (
        [[result[0][0], result[0][1]], [result[1][0], result[1][1]]],
        [result[0][2], result[1][2]],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Closed form of an underdamped oscillator released from q0 at rest.
    fn underdamped_release(m: f64, b: f64, k: f64, q0: f64, t: f64) -> (f64, f64) {
        let wn = (k / m).sqrt();
        let zeta = b / (2.0 * (k * m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let s = zeta * wn;
        let e = (-s * t).exp();
        let q = q0 * e * ((wd * t).cos() + s / wd * (wd * t).sin());
        let v = -q0 * e * (wn * wn / wd) * (wd * t).sin();
        (q, v)
    }

    #[test]
    fn exact_step_matches_closed_form_at_every_sample() {
        let (m, b, k, dt) = (2.0, 3.0, 500.0, 0.001);
        let d = DiscreteSecondOrder::new(m, b, k, dt, Discretisation::ExactZeroOrderHold).unwrap();
        let (mut q, mut v) = (0.1, 0.0);
        for n in 1..=5000 {
            (q, v) = d.step(q, v, 0.0);
            let (qa, va) = underdamped_release(m, b, k, 0.1, f64::from(n) * dt);
            assert!((q - qa).abs() < 1e-12, "step {n}: {q} vs {qa}");
            assert!((v - va).abs() < 1e-10, "step {n}: {v} vs {va}");
        }
    }

    #[test]
    fn exact_step_of_free_mass_and_constant_force() {
        // k = 0, b = 0: q = u t²/(2m), v = u t/m exactly.
        let d = DiscreteSecondOrder::new(4.0, 0.0, 0.0, 0.01, Discretisation::ExactZeroOrderHold)
            .unwrap();
        assert_relative_eq!(d.gamma[0], 0.01 * 0.01 / 8.0, max_relative = 1e-13);
        assert_relative_eq!(d.gamma[1], 0.01 / 4.0, max_relative = 1e-13);
        assert_relative_eq!(d.phi[0][1], 0.01, max_relative = 1e-13);
    }

    #[test]
    fn semi_implicit_euler_bound_for_wrist_gains() {
        // Wrist robot (002): M_d = 0.005, B_d = 2, K_d = 10000; the bound ω²T² + 2(b/m)T < 4 gives
        // T < 1.228 ms.
        let sie = |dt| {
            DiscreteSecondOrder::new(0.005, 2.0, 1.0e4, dt, Discretisation::SemiImplicitEuler)
                .unwrap()
                .spectral_radius()
        };
        assert!(sie(0.0012) < 1.0);
        assert!(sie(0.00123) > 1.0);
        assert!(sie(0.0013) > 1.0);
        let exact = DiscreteSecondOrder::new(
            0.005,
            2.0,
            1.0e4,
            0.0013,
            Discretisation::ExactZeroOrderHold,
        )
        .unwrap();
        assert!(exact.spectral_radius() < 1.0);
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let e = DiscreteSecondOrder::new(0.0, 1.0, 1.0, 0.001, Discretisation::default());
        assert!(e.unwrap_err().to_string().starts_with("mass = 0 kg"));
        let e = DiscreteSecondOrder::new(1.0, -1.0, 1.0, 0.001, Discretisation::default());
        assert!(e.unwrap_err().to_string().starts_with("damping = -1"));
        let e = DiscreteSecondOrder::new(1.0, 1.0, f64::INFINITY, 0.001, Discretisation::default());
        assert_eq!(
            e.unwrap_err().to_string(),
            "stiffness must be a finite number, got inf"
        );
    }
}
