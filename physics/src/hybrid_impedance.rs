//! Hybrid impedance control per axis with a selection matrix (Physiotherabot/WF, 002 eq 5, after
//! Anderson & Spong):
//!
//! `M_d(ẍ − S·ẍ_d) + B_d(ẋ − S·ẋ_d) + K_d·S(x − S·x_d) + (I − S)·F_d = −F_e`
//!
//! `S` is diagonal: an axis in [`AxisMode::Position`] (`S = 1`) is an impedance about the desired
//! trajectory, `M_d·ë + B_d·ė + K_d·e = f_h` with `e = x − x_d`; an axis in [`AxisMode::Force`]
//! (`S = 0`) is a pure admittance `M_d·ẍ + B_d·ẋ = f_h + F_d` and `K_d` has no effect. A mix of
//! modes across axes is the hybrid case.
//!
//! Sign convention: `f_h` is the force the environment (the limb) applies to the robot along the
//! axis, as the force sensor reads it; `F_d` is the force the robot is to apply to the limb along
//! the axis. In the paper's form `F_e = −f_h` is the force on the environment and its `F_d` is the
//! negation of ours, so that with the limb pushing back equally (`f_h = −F_d`) the axis does not move.
//!
//! Implementation (the choice for geared robots, which the wrist robot is at 86:1–128:1): the
//! law is integrated as a reference model, exactly (zero-order hold on `f_h`, see
//! [`crate::discrete`]), and an inner position loop on the device tracks the setpoint it returns.
//! In position mode the error coordinates are stepped, so the feed-forward `S·ẍ_d` is exact.

use crate::discrete::{DiscreteSecondOrder, Discretisation};
use crate::error::ParameterError;

/// Position (`S = 1`) or force (`S = 0`) control of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisMode {
    /// Impedance about the desired trajectory.
    #[default]
    Position,
    /// Admittance driven by the force error; follows a desired force.
    Force,
}

/// Desired impedance of one axis. Units are those of the axis: m, N, kg for a prismatic axis;
/// rad, N·m, kg·m² for a revolute one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridImpedanceParams {
    /// Desired mass M_d, > 0. Default 0.005 (wrist flexion, 002).
    pub mass: f64,
    /// Desired damping B_d, ≥ 0. Default 2 (wrist flexion, 002).
    pub damping: f64,
    /// Desired stiffness K_d, ≥ 0, used in position mode only. Default 10 000 (wrist flexion, 002).
    pub stiffness: f64,
    /// Discretisation of the law. Default exact zero-order hold.
    pub discretisation: Discretisation,
}

impl Default for HybridImpedanceParams {
    fn default() -> Self {
        Self {
            mass: 0.005,
            damping: 2.0,
            stiffness: 10_000.0,
            discretisation: Discretisation::ExactZeroOrderHold,
        }
    }
}

/// A sample of the desired trajectory of one axis, at the end of the step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisReference {
    /// x_d (m or rad).
    pub position: f64,
    /// ẋ_d (m/s or rad/s).
    pub velocity: f64,
    /// ẍ_d (m/s² or rad/s²); enters the returned setpoint's acceleration (feed-forward).
    pub acceleration: f64,
}

/// What the inner loop is to track: the law's state at the end of the step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisSetpoint {
    /// Position (m or rad).
    pub position: f64,
    /// Velocity (m/s or rad/s).
    pub velocity: f64,
    /// Acceleration (m/s² or rad/s²), for a computed-torque feed-forward.
    pub acceleration: f64,
}

/// Caller-owned state of one axis: the law's position and velocity, and the desired trajectory
/// sample of the previous step (to form the error coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HybridImpedanceState {
    /// Law position x (m or rad).
    pub position: f64,
    /// Law velocity ẋ.
    pub velocity: f64,
    /// x_d at the previous step.
    pub previous_reference_position: f64,
    /// ẋ_d at the previous step.
    pub previous_reference_velocity: f64,
}

impl HybridImpedanceState {
    /// At rest at `position`, with the desired trajectory there too.
    pub fn at_rest(position: f64) -> Self {
        Self {
            position,
            velocity: 0.0,
            previous_reference_position: position,
            previous_reference_velocity: 0.0,
        }
    }
}

/// One axis of the law, discretised for a fixed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridImpedanceAxis {
    params: HybridImpedanceParams,
    /// `M_d·ë + B_d·ė + K_d·e = u` (position mode).
    position_mode: DiscreteSecondOrder,
    /// `M_d·ẍ + B_d·ẋ = u` (force mode).
    force_mode: DiscreteSecondOrder,
}

impl HybridImpedanceAxis {
    /// Validates the gains and discretises for the step `dt` (s).
    pub fn new(params: HybridImpedanceParams, dt: f64) -> Result<Self, ParameterError> {
        let d =
            |k| DiscreteSecondOrder::new(params.mass, params.damping, k, dt, params.discretisation);
        Ok(Self {
            params,
            position_mode: d(params.stiffness)?,
            force_mode: d(0.0)?,
        })
    }

    /// The gains.
    pub fn params(&self) -> &HybridImpedanceParams {
        &self.params
    }

    /// Advances the axis one step. `reference` is the desired trajectory at the end of the step;
    /// `interaction_force` is `f_h` (held over the step); `desired_force` is `F_d` (force mode only).
    #[inline]
    pub fn step(
        &self,
        state: &mut HybridImpedanceState,
        mode: AxisMode,
        reference: &AxisReference,
        interaction_force: f64,
        desired_force: f64,
    ) -> AxisSetpoint {
        let setpoint = match mode {
            AxisMode::Position => {
                let e = state.position - state.previous_reference_position;
                let de = state.velocity - state.previous_reference_velocity;
                let (e, de) = self.position_mode.step(e, de, interaction_force);
                AxisSetpoint {
                    position: reference.position + e,
                    velocity: reference.velocity + de,
                    acceleration: reference.acceleration
                        + self.position_mode.acceleration(e, de, interaction_force),
                }
            }
            AxisMode::Force => {
                let u = interaction_force + desired_force;
                let (x, v) = self.force_mode.step(state.position, state.velocity, u);
                AxisSetpoint {
                    position: x,
                    velocity: v,
                    acceleration: self.force_mode.acceleration(x, v, u),
                }
            }
        };
        state.position = setpoint.position;
        state.velocity = setpoint.velocity;
        state.previous_reference_position = reference.position;
        state.previous_reference_velocity = reference.velocity;
        setpoint
    }
}

/// The law on `N` decoupled axes (diagonal M_d, B_d, K_d and S).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridImpedanceController<const N: usize> {
    axes: [HybridImpedanceAxis; N],
}

impl<const N: usize> HybridImpedanceController<N> {
    /// One parameter set per axis.
    pub fn new(params: [HybridImpedanceParams; N], dt: f64) -> Result<Self, ParameterError> {
        let mut axes = [HybridImpedanceAxis::new(HybridImpedanceParams::default(), dt)?; N];
        for (axis, p) in axes.iter_mut().zip(params) {
            *axis = HybridImpedanceAxis::new(p, dt)?;
        }
        Ok(Self { axes })
    }

    /// The axes.
    pub fn axes(&self) -> &[HybridImpedanceAxis; N] {
        &self.axes
    }

    /// Steps every axis; `modes` is the diagonal of S.
    #[inline]
    pub fn step(
        &self,
        state: &mut [HybridImpedanceState; N],
        modes: &[AxisMode; N],
        references: &[AxisReference; N],
        interaction_forces: &[f64; N],
        desired_forces: &[f64; N],
    ) -> [AxisSetpoint; N] {
        let mut out = [AxisSetpoint::default(); N];
        for i in 0..N {
            out[i] = self.axes[i].step(
                &mut state[i],
                modes[i],
                &references[i],
                interaction_forces[i],
                desired_forces[i],
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_mode_tracks_and_yields_f_over_k() {
        let axis = HybridImpedanceAxis::new(HybridImpedanceParams::default(), 0.001).unwrap();
        let mut s = HybridImpedanceState::at_rest(0.0);
        let mut sp = AxisSetpoint::default();
        for n in 1..=2000 {
            let t = f64::from(n) * 0.001;
            let r = AxisReference {
                position: 0.3 * t.sin(),
                velocity: 0.3 * t.cos(),
                acceleration: -0.3 * t.sin(),
            };
            sp = axis.step(&mut s, AxisMode::Position, &r, 1.0, 0.0);
        }
        // Steady offset f_h/K_d = 1e-4 on top of the reference.
        assert!(
            (sp.position - (0.3 * 2.0_f64.sin() + 1e-4)).abs() < 1e-7,
            "{sp:?}"
        );
    }

    #[test]
    fn force_mode_ignores_stiffness_and_balances() {
        let axis = HybridImpedanceAxis::new(HybridImpedanceParams::default(), 0.001).unwrap();
        let mut s = HybridImpedanceState::at_rest(0.1);
        let r = AxisReference::default();
        for _ in 0..1000 {
            axis.step(&mut s, AxisMode::Force, &r, -5.0, 5.0);
        }
        assert_eq!(s.position, 0.1);
        for _ in 0..1000 {
            axis.step(&mut s, AxisMode::Force, &r, -4.0, 5.0);
        }
        // Net +1 through B_d = 2: terminal velocity 0.5.
        assert!((s.velocity - 0.5).abs() < 1e-9);
    }

    #[test]
    fn mixed_modes_on_three_axes() {
        let c =
            HybridImpedanceController::new([HybridImpedanceParams::default(); 3], 0.001).unwrap();
        let mut s = [HybridImpedanceState::at_rest(0.0); 3];
        let modes = [AxisMode::Position, AxisMode::Force, AxisMode::Position];
        let refs = [AxisReference {
            position: 0.2,
            ..AxisReference::default()
        }; 3];
        for _ in 0..500 {
            c.step(&mut s, &modes, &refs, &[0.0; 3], &[1.0; 3]);
        }
        assert!((s[0].position - 0.2).abs() < 1e-9);
        assert!(
            s[1].position > 0.2,
            "force axis moves under F_d, not toward x_d"
        );
        assert!((s[2].position - 0.2).abs() < 1e-9);
    }
}
