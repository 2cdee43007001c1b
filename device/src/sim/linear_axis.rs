//! One prismatic axis driven by a force actuator: the bedside 1-DOF admittance robot of 003.

use super::PlantError;
use rehab_physics::{DiscreteSecondOrder, Discretisation};

/// Physical parameters of the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearAxisParams {
    /// Moving mass, kg, > 0. Default 10 kg (GAP: 003 gives no carriage mass; a geared linear
    /// actuator with its carriage and leg cuff).
    pub mass: f64,
    /// Viscous friction, N·s/m, ≥ 0. Default 20 N·s/m (GAP).
    pub viscous_friction: f64,
    /// Coulomb friction, N, ≥ 0. Default 2 N (GAP).
    pub coulomb_friction: f64,
    /// Speed scale of the smoothed Coulomb friction `F_c·tanh(v/v_s)`, m/s, > 0. Default 1 mm/s.
    pub coulomb_speed: f64,
    /// Actuator force limit, N. Default 222.4 N (003's F_max).
    pub max_force: f64,
    /// Sub-steps per control period, ≥ 1. Default 10.
    pub substeps: u32,
    /// Hard stops at the ends of travel (min, max), m: an inelastic end (the position held, the
    /// velocity into the stop zeroed) at each sub-step. Default none.
    pub travel: Option<(f64, f64)>,
}

impl Default for LinearAxisParams {
    fn default() -> Self {
        Self {
            mass: 10.0,
            viscous_friction: 20.0,
            coulomb_friction: 2.0,
            coulomb_speed: 1e-3,
            max_force: 222.4,
            substeps: 10,
            travel: None,
        }
    }
}

/// State of the axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearAxisState {
    /// Position, m.
    pub position: f64,
    /// Velocity, m/s.
    pub velocity: f64,
}

/// The plant, discretised for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearAxisPlant {
    params: LinearAxisParams,
    substep: DiscreteSecondOrder,
}

impl LinearAxisPlant {
    /// Builds the plant for a control period `dt` (s).
    pub fn new(params: LinearAxisParams, dt: f64) -> Result<Self, PlantError> {
        if params.substeps == 0 {
            return Err(PlantError::Substeps(0));
        }
        rehab_physics::ParameterError::check_non_negative(
            "coulomb_friction",
            params.coulomb_friction,
            "N",
        )?;
        rehab_physics::ParameterError::check_positive(
            "coulomb_speed",
            params.coulomb_speed,
            "m/s",
        )?;
        rehab_physics::ParameterError::check_positive("max_force", params.max_force, "N")?;
        let substep = DiscreteSecondOrder::new(
            params.mass,
            params.viscous_friction,
            0.0,
            dt / f64::from(params.substeps),
            Discretisation::ExactZeroOrderHold,
        )?;
        Ok(Self { params, substep })
    }

    /// The parameters.
    pub fn params(&self) -> &LinearAxisParams {
        &self.params
    }

    /// Advances one control period with the actuator force `motor_force` (N, saturated at
    /// `max_force`) and the person's force `external_force` (N) held over the period.
    pub fn step(&self, state: &mut LinearAxisState, motor_force: f64, external_force: f64) {
        let p = &self.params;
        let motor = if motor_force.is_finite() {
            motor_force.clamp(-p.max_force, p.max_force)
        } else {
            0.0
        };
        for _ in 0..p.substeps {
            let friction = p.coulomb_friction * (state.velocity / p.coulomb_speed).tanh();
            let (x, v) = self.substep.step(
                state.position,
                state.velocity,
                motor + external_force - friction,
            );
            (state.position, state.velocity) = hard_stops(p.travel, x, v);
        }
    }
}

/// An inelastic end of travel: a position past a stop is held at the stop, a velocity into it
/// zeroed.
pub(crate) fn hard_stops(travel: Option<(f64, f64)>, x: f64, v: f64) -> (f64, f64) {
    match travel {
        Some((min, _)) if x < min => (min, v.max(0.0)),
        Some((_, max)) if x > max => (max, v.min(0.0)),
        _ => (x, v),
    }
}
