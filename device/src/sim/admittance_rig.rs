//! The bedside robot as 003 runs it: the [`LinearAxisPlant`] under the admittance model with its
//! outer PD loop, one control tick at a time, in the loop order read sensors → references →
//! control → write actuators.

use super::{LinearAxisParams, LinearAxisPlant, LinearAxisState, PlantError};
use rehab_physics::{AdmittanceModel, AdmittanceParams, AdmittanceState, PositionPd};

/// What one tick measured and commanded.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdmittanceRigSample {
    /// Model state x_a, v_a at the start of the tick (the PD target).
    pub model: AdmittanceState,
    /// Device position at the start of the tick, m.
    pub device_position: f64,
    /// Device velocity at the start of the tick, m/s.
    pub device_velocity: f64,
    /// Force the load cell read (the person's force on the handle), N.
    pub measured_force: f64,
    /// Actuator force commanded, N (before the plant's saturation).
    pub motor_force: f64,
}

/// A simulated admittance-controlled 1-DOF robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceRig {
    model: AdmittanceModel,
    pd: PositionPd,
    plant: LinearAxisPlant,
    /// Admittance model state.
    pub model_state: AdmittanceState,
    /// Plant state.
    pub device_state: LinearAxisState,
}

impl AdmittanceRig {
    /// Builds the rig at rest at the origin, for a control period `dt` (s).
    pub fn new(
        admittance: AdmittanceParams,
        pd: PositionPd,
        plant: LinearAxisParams,
        dt: f64,
    ) -> Result<Self, PlantError> {
        Ok(Self {
            model: AdmittanceModel::new(admittance, dt)?,
            pd,
            plant: LinearAxisPlant::new(plant, dt)?,
            model_state: AdmittanceState::default(),
            device_state: LinearAxisState::default(),
        })
    }

    /// One control tick: the person applies `person_force` (N) over the tick, the spring reference
    /// is `reference_position` (m).
    pub fn tick(&mut self, person_force: f64, reference_position: f64) -> AdmittanceRigSample {
        // Read sensors: the load cell reads the person's force; the encoder the position.
        let sample = AdmittanceRigSample {
            model: self.model_state,
            device_position: self.device_state.position,
            device_velocity: self.device_state.velocity,
            measured_force: person_force,
            motor_force: self.pd.force(
                &self.model_state,
                self.device_state.position,
                self.device_state.velocity,
            ),
        };
        // Write actuators (held over the tick), then advance the model for the next tick.
        self.plant
            .step(&mut self.device_state, sample.motor_force, person_force);
        self.model.step(
            &mut self.model_state,
            sample.measured_force,
            reference_position,
        );
        sample
    }
}
