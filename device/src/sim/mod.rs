//! Simulated robot plants. Each integrates its rigid-body dynamics on sub-steps of the control
//! period with the actuator command held (zero-order hold), the way a real amplifier holds a DAC
//! value between control ticks. Linear dynamics are stepped exactly; friction and gravity are
//! evaluated at each sub-step.

mod admittance_rig;
pub mod emg;
mod linear_axis;
mod patient_arm;
mod revolute_joint;
mod robot;
mod wires;

pub use crate::driver::SimFault;
pub use admittance_rig::{AdmittanceRig, AdmittanceRigSample};
pub use linear_axis::{LinearAxisParams, LinearAxisPlant, LinearAxisState};
pub use patient_arm::{PatientArm, PatientArmParams};
pub use revolute_joint::{
    JointDynamics, RevoluteJointParams, RevoluteJointPlant, RevoluteJointState,
};
pub use robot::{RobotState, SimulatedRobot};
pub use wires::{MAX_WIRES, WireModel};

/// Errors building a simulated plant.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// A plant parameter is out of range.
    #[error("plant parameter: {0}")]
    Parameter(#[from] rehab_physics::ParameterError),
    /// The sub-step count is zero.
    #[error("substeps must be at least 1, got {0}")]
    Substeps(u32),
}
