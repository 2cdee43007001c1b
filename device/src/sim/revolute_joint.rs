//! One revolute joint with a link under gravity: a decoupled joint of the wrist/forearm robot
//! (002 eq 4), e.g. wrist flexion–extension `τ = (m·l² + I)·θ̈ + m·g·l·sin θ − τ_e`.

use super::PlantError;
use rehab_physics::{DiscreteSecondOrder, Discretisation};

/// Physical parameters of the joint. 002 leaves masses and lengths open (GAP): the defaults are
/// a hand module of 0.4 kg with its centre 4 cm from the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevoluteJointParams {
    /// Link mass m, kg, ≥ 0. Default 0.4 kg.
    pub link_mass: f64,
    /// Distance of the link's centre of mass from the axis l, m, ≥ 0. Default 0.04 m.
    pub com_distance: f64,
    /// Link inertia about its centre of mass I, kg·m², ≥ 0 (plus the reflected motor inertia).
    /// Default 5e-4 kg·m².
    pub inertia: f64,
    /// Viscous friction, N·m·s/rad, ≥ 0. Default 0.01.
    pub viscous_friction: f64,
    /// Gravity, m/s². Default 9.81.
    pub gravity: f64,
    /// Motor torque limit, N·m, > 0. Default 5 N·m.
    pub max_torque: f64,
    /// Sub-steps per control period, ≥ 1. Default 10.
    pub substeps: u32,
}

impl Default for RevoluteJointParams {
    fn default() -> Self {
        Self {
            link_mass: 0.4,
            com_distance: 0.04,
            inertia: 5e-4,
            viscous_friction: 0.01,
            gravity: 9.81,
            max_torque: 5.0,
            substeps: 10,
        }
    }
}

impl RevoluteJointParams {
    /// Inertia about the axis, `m·l² + I`, kg·m².
    pub fn joint_inertia(&self) -> f64 {
        self.link_mass * self.com_distance * self.com_distance + self.inertia
    }

    /// Gravity torque `m·g·l·sin θ` that the motor must hold, N·m.
    pub fn gravity_torque(&self, angle: f64) -> f64 {
        self.link_mass * self.gravity * self.com_distance * angle.sin()
    }
}

/// State of the joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RevoluteJointState {
    /// Angle θ, rad.
    pub angle: f64,
    /// Angular velocity, rad/s.
    pub velocity: f64,
}

/// The plant, discretised for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevoluteJointPlant {
    params: RevoluteJointParams,
    substep: DiscreteSecondOrder,
}

impl RevoluteJointPlant {
    /// Builds the plant for a control period `dt` (s).
    pub fn new(params: RevoluteJointParams, dt: f64) -> Result<Self, PlantError> {
        if params.substeps == 0 {
            return Err(PlantError::Substeps(0));
        }
        rehab_physics::ParameterError::check_non_negative("link_mass", params.link_mass, "kg")?;
        rehab_physics::ParameterError::check_non_negative(
            "com_distance",
            params.com_distance,
            "m",
        )?;
        rehab_physics::ParameterError::check_non_negative("gravity", params.gravity, "m/s²")?;
        rehab_physics::ParameterError::check_positive("max_torque", params.max_torque, "N·m")?;
        let substep = DiscreteSecondOrder::new(
            params.joint_inertia(),
            params.viscous_friction,
            0.0,
            dt / f64::from(params.substeps),
            Discretisation::ExactZeroOrderHold,
        )?;
        Ok(Self { params, substep })
    }

    /// The parameters.
    pub fn params(&self) -> &RevoluteJointParams {
        &self.params
    }

    /// Advances one control period with the motor torque (N·m, saturated) and the limb's torque on
    /// the joint (N·m) held over the period.
    pub fn step(&self, state: &mut RevoluteJointState, motor_torque: f64, external_torque: f64) {
        let p = &self.params;
        let motor = if motor_torque.is_finite() {
            motor_torque.clamp(-p.max_torque, p.max_torque)
        } else {
            0.0
        };
        for _ in 0..p.substeps {
            let u = motor + external_torque - p.gravity_torque(state.angle);
            let (q, v) = self.substep.step(state.angle, state.velocity, u);
            state.angle = q;
            state.velocity = v;
        }
    }
}
