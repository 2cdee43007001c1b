//! Admittance control with an outer PD position loop (bedside robot thesis, 003 §3.2).
//!
//! The admittance model is a virtual mass-spring-damper driven by the force the person applies
//! (eq 3.4, read as the passive model the text describes; the printed matrix has sign slips):
//!
//! `ẋ_a = v_a;  v̇_a = (F_R − k·(x_a − x_ref) − b·v_a) / m`
//!
//! and an outer PD loop renders it on the device (eq 3.5), producing the actuator force
//! `F = P·(x_a − x) + D·(v_a − v)` that drives the measured position `x` toward the model's `x_a`.

use crate::discrete::{DiscreteSecondOrder, Discretisation};
use crate::error::{ParameterError, non_negative, positive};

/// Parameters of the admittance model (one axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceParams {
    /// Virtual mass m, kg, > 0. Sets the sensitivity to force; keep it at or above the device's
    /// minimum (see [`crate::DeviceLimits::min_mass`]). Default 5 kg.
    pub mass: f64,
    /// Virtual damping b, N·s/m, ≥ 0 (≥ the device's B_min). Default 50 N·s/m.
    pub damping: f64,
    /// Virtual stiffness k about the reference position, N/m, ≥ 0. Default 200 N/m.
    pub stiffness: f64,
    /// How the model is discretised. Default exact zero-order hold.
    pub discretisation: Discretisation,
}

impl Default for AdmittanceParams {
    fn default() -> Self {
        Self {
            mass: 5.0,
            damping: 50.0,
            stiffness: 200.0,
            discretisation: Discretisation::ExactZeroOrderHold,
        }
    }
}

/// State of the admittance model: the simulated position and velocity the device must render.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdmittanceState {
    /// Simulated position x_a, m.
    pub position: f64,
    /// Simulated velocity v_a, m/s.
    pub velocity: f64,
}

/// A discretised admittance model; holds no state (the caller owns [`AdmittanceState`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceModel {
    params: AdmittanceParams,
    dt: f64,
    discrete: DiscreteSecondOrder,
}

impl AdmittanceModel {
    /// Validates the parameters and precomputes the step for a fixed time step `dt` (s).
    pub fn new(params: AdmittanceParams, dt: f64) -> Result<Self, ParameterError> {
        let discrete = DiscreteSecondOrder::new(
            params.mass,
            params.damping,
            params.stiffness,
            dt,
            params.discretisation,
        )?;
        Ok(Self {
            params,
            dt,
            discrete,
        })
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &AdmittanceParams {
        &self.params
    }

    /// The fixed time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Advances the model one step under the person's force `force` (N, held over the step) about
    /// the spring reference `reference_position` (m).
    #[inline]
    pub fn step(&self, state: &mut AdmittanceState, force: f64, reference_position: f64) {
        // m·ẍ + b·ẋ + k·x = F + k·x_ref.
        let u = force + self.params.stiffness * reference_position;
        let (x, v) = self.discrete.step(state.position, state.velocity, u);
        state.position = x;
        state.velocity = v;
    }

    /// Model acceleration at a state, m/s².
    pub fn acceleration(
        &self,
        state: &AdmittanceState,
        force: f64,
        reference_position: f64,
    ) -> f64 {
        let u = force + self.params.stiffness * reference_position;
        self.discrete
            .acceleration(state.position, state.velocity, u)
    }
}

/// The outer PD position loop that renders a model state on a device (eq 3.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionPd {
    /// Proportional gain P, N/m, > 0. The thesis tunes it so that the largest position error (2 mm)
    /// gives the largest command: 222.4 N / 2 mm = 111 200 N/m is the SI equivalent of its
    /// 2.4 command units per mm. Default 111 200 N/m.
    pub p: f64,
    /// Derivative gain D, N·s/m, ≥ 0, raised until a step response does not overshoot.
    /// Default 2 100 N·s/m (critical damping of P on a 10 kg carriage).
    pub d: f64,
}

impl Default for PositionPd {
    fn default() -> Self {
        Self {
            p: 111_200.0,
            d: 2_100.0,
        }
    }
}

impl PositionPd {
    /// Validates the gains.
    pub fn new(p: f64, d: f64) -> Result<Self, ParameterError> {
        Ok(Self {
            p: positive("p", p, f64::INFINITY, "N/m")?,
            d: non_negative("d", d, "N·s/m")?,
        })
    }

    /// Actuator force `P·(x_a − x) + D·(v_a − v)`, N.
    #[inline]
    pub fn force(&self, target: &AdmittanceState, position: f64, velocity: f64) -> f64 {
        self.p * (target.position - position) + self.d * (target.velocity - velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settles_at_reference_plus_force_over_stiffness() {
        let model = AdmittanceModel::new(AdmittanceParams::default(), 0.001).unwrap();
        let mut state = AdmittanceState::default();
        for _ in 0..20_000 {
            model.step(&mut state, 10.0, 0.1);
        }
        // x = x_ref + F/k = 0.1 + 10/200.
        assert!((state.position - 0.15).abs() < 1e-9, "{}", state.position);
        assert!(state.velocity.abs() < 1e-9);
    }

    #[test]
    fn pd_pushes_toward_the_model() {
        let pd = PositionPd::default();
        let target = AdmittanceState {
            position: 0.01,
            velocity: 0.0,
        };
        assert!(pd.force(&target, 0.0, 0.0) > 0.0);
        assert!(pd.force(&target, 0.02, 0.0) < 0.0);
        assert!(PositionPd::new(-1.0, 0.0).is_err());
    }
}
