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
    /// Coulomb friction, N·m, ≥ 0, smoothed as `T_c·tanh(ω / 1 mrad/s)`. Default 0 (002 models
    /// none).
    pub coulomb_friction: f64,
    /// Hard stops at the ends of travel (min, max), rad. Default none.
    pub travel: Option<(f64, f64)>,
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
            coulomb_friction: 0.0,
            travel: None,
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

    /// The joint's dynamics, lumped about its axis.
    pub fn dynamics(&self) -> JointDynamics {
        JointDynamics {
            inertia: self.joint_inertia(),
            gravity_load: self.link_mass * self.gravity * self.com_distance,
            viscous_friction: self.viscous_friction,
            coulomb_friction: self.coulomb_friction,
            max_torque: self.max_torque,
            substeps: self.substeps,
            travel: self.travel,
        }
    }
}

/// A joint's dynamics lumped about its axis, as a device profile gives a rotary axis: what the
/// plant integrates, `J·θ̈ = τ_m + τ_e − G·sin θ − b·θ̇ − T_c·tanh(θ̇ / 1 mrad/s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointDynamics {
    /// Inertia about the axis J, kg·m², > 0.
    pub inertia: f64,
    /// Gravity torque with the link horizontal G, N·m, ≥ 0 (the torque is `G·sin θ`).
    pub gravity_load: f64,
    /// Viscous friction b, N·m·s/rad, ≥ 0.
    pub viscous_friction: f64,
    /// Coulomb friction T_c, N·m, ≥ 0.
    pub coulomb_friction: f64,
    /// Motor torque limit, N·m, > 0.
    pub max_torque: f64,
    /// Sub-steps per control period, ≥ 1.
    pub substeps: u32,
    /// Hard stops (min, max), rad.
    pub travel: Option<(f64, f64)>,
}

impl JointDynamics {
    /// Gravity torque `G·sin θ` that the motor must hold, N·m.
    pub fn gravity_torque(&self, angle: f64) -> f64 {
        self.gravity_load * angle.sin()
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
    dynamics: JointDynamics,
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
        Self::from_dynamics(params.dynamics(), dt)
    }

    /// Builds the plant of lumped dynamics (a profile's rotary axis) for a control period `dt`
    /// (s).
    pub fn from_dynamics(dynamics: JointDynamics, dt: f64) -> Result<Self, PlantError> {
        if dynamics.substeps == 0 {
            return Err(PlantError::Substeps(0));
        }
        rehab_physics::ParameterError::check_non_negative(
            "gravity_load",
            dynamics.gravity_load,
            "N·m",
        )?;
        rehab_physics::ParameterError::check_non_negative(
            "coulomb_friction",
            dynamics.coulomb_friction,
            "N·m",
        )?;
        rehab_physics::ParameterError::check_positive("max_torque", dynamics.max_torque, "N·m")?;
        let substep = DiscreteSecondOrder::new(
            dynamics.inertia,
            dynamics.viscous_friction,
            0.0,
            dt / f64::from(dynamics.substeps),
            Discretisation::ExactZeroOrderHold,
        )?;
        Ok(Self { dynamics, substep })
    }

    /// The dynamics it integrates.
    pub fn dynamics(&self) -> &JointDynamics {
        &self.dynamics
    }

    /// Advances one control period with the motor torque (N·m, saturated) and the limb's torque on
    /// the joint (N·m) held over the period.
    pub fn step(&self, state: &mut RevoluteJointState, motor_torque: f64, external_torque: f64) {
        let p = &self.dynamics;
        let motor = if motor_torque.is_finite() {
            motor_torque.clamp(-p.max_torque, p.max_torque)
        } else {
            0.0
        };
        for _ in 0..p.substeps {
            let friction = p.coulomb_friction * (state.velocity / 1e-3).tanh();
            let u = motor + external_torque - p.gravity_torque(state.angle) - friction;
            let (q, v) = self.substep.step(state.angle, state.velocity, u);
            (state.angle, state.velocity) = super::linear_axis::hard_stops(p.travel, q, v);
        }
    }
}
