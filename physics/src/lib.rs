//! Control and haptics for rehabilitation robots: the laws that decide what force a robot
//! renders, as pure, deterministic functions of caller-owned state.
//!
//! # What belongs here
//! - Interaction models: [`AdmittanceModel`] with its outer [`PositionPd`] loop, the
//!   [`VirtualCoupling`] between a device point and a simulated proxy and its discrete
//!   impedance [`CouplingImpedance`], and [`HybridImpedanceController`] (position, force or mixed per axis).
//! - Gain bounds that reject configurations a device cannot render ([`DeviceLimits`]).
//! - Assistance laws ([`DeadBandAssistance`]) and references ([`MinimumJerk`],
//!   [`CubicSplinePath`], [`LogisticCircle`]).
//! - Time-domain passivity ([`PassivityController`]) and the force, velocity and workspace limits
//!   ([`limits`]) that the device's control loop and the haptic world both apply.
//!
//! # What does not
//! Hardware, threads, clocks, networking and logging: those live in `rehab-device` and `rehab-app`.
//! Nothing here reads the wall clock or allocates in a `step`; time is the caller's fixed step.
//!
//! # Conventions
//! SI units throughout (m, s, N, kg, rad), `f64`. A rotational axis uses rad, N·m and kg·m² in place
//! of m, N and kg. Following rapier's split, each law has a `Copy + Default` parameter struct whose
//! field docs give unit, range and default, a constructor that validates it (bounds checked once,
//! at construction), a caller-owned state struct and a `step` (or pure evaluation) function.

pub mod admittance;
pub mod assistance;
pub mod coupling;
pub mod discrete;
pub mod error;
pub mod gain_bounds;
pub mod grid;
pub mod haptic_world;
pub mod human_arm;
pub mod hybrid_impedance;
pub mod limits;
pub mod minimum_jerk;
pub mod passivity;
pub mod trajectory;

pub use admittance::{AdmittanceModel, AdmittanceParams, AdmittanceState, PositionPd};
pub use assistance::{DeadBandAssistance, DeadBandAxisState, DeadBandCase, DeadBandParams};
pub use coupling::{CouplingImpedance, CouplingImpedanceFilter, VirtualCoupling};
pub use discrete::{DiscreteSecondOrder, Discretisation};
pub use error::{OutOfRange, ParameterError};
pub use gain_bounds::{AdmittanceConfig, DeviceLimits, GainBoundViolation};
pub use haptic_world::{
    BodyId, ContactPlane, HandleMotion, HapticFrame, HapticWorld, HapticWorldConfig,
    HapticWorldError, ObjectSpec, ObjectState, ObstacleShape,
};
pub use hybrid_impedance::{
    AxisMode, AxisReference, AxisSetpoint, HybridImpedanceAxis, HybridImpedanceController,
    HybridImpedanceParams, HybridImpedanceState,
};
pub use limits::{Limited, Workspace, WorkspaceViolation};
pub use minimum_jerk::MinimumJerk;
pub use passivity::colgate_wall_is_passive;
pub use passivity::{PassivityController, PassivityParams, PassivityState};
pub use trajectory::{CubicSplinePath, LogisticCircle, LogisticCircleParams, SplineLimits};
