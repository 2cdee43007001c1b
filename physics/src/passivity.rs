//! Time-domain passivity (Hannaford & Ryu 2002): a passivity observer (PO) that counts the energy
//! a virtual environment has absorbed at its port with the device, and a passivity controller (PC)
//! that adds just enough damping, when that energy would turn negative, to keep it non-negative.
//!
//! Port convention: `v` is the device velocity (m/s), `f` the force the environment applies to the
//! device (N). The power into the environment is `−f·v`. Under a zero-order hold the force `f(k)`
//! acts over `[k, k+1]` and the displacement over that interval is `T·v(k+1)` with `v(k+1)` the
//! backward-difference velocity, so the observer `E(n) = −T·Σ f(k)·v(k+1)` is the exact energy into
//! the environment, not an estimate. The controller predicts the next interval with the current
//! velocity: if `E − T·f·v < 0` it sets `f' = f − α·v` with
//! `α = (f·v − E/T)/v²`, clamped to `[0, max_damping]`; below `min_speed` nothing can be dissipated
//! and the force is passed unchanged.
//!
//! Colgate & Brown's condition for a sampled wall to be passive without this controller is
//! `b > K·T/2 + |B|` (b: the device's physical damping); see [`colgate_wall_is_passive`].

use crate::error::{ParameterError, non_negative, positive};

/// Parameters of the PO/PC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassivityParams {
    /// Control period T, s, > 0. Default 0.001 s.
    pub dt: f64,
    /// Largest damping the controller may add, N·s/m, ≥ 0. Default 1000 N·s/m.
    pub max_damping: f64,
    /// Speed below which no damping is added (the `v → 0` guard), m/s, ≥ 0. Default 1e-5 m/s.
    pub min_speed: f64,
}

impl Default for PassivityParams {
    fn default() -> Self {
        Self {
            dt: 0.001,
            max_damping: 1000.0,
            min_speed: 1e-5,
        }
    }
}

/// Caller-owned state of the PO/PC on one axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PassivityState {
    /// Energy absorbed by the environment so far, J (the observer E).
    pub energy: f64,
    /// Force applied during the last interval, N.
    pub previous_force: f64,
    /// Damping added at the last step, N·s/m (for statistics).
    pub last_damping: f64,
}

/// The PO/PC for one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassivityController {
    params: PassivityParams,
}

impl PassivityController {
    /// Validates the parameters.
    pub fn new(params: PassivityParams) -> Result<Self, ParameterError> {
        positive("dt", params.dt, 1.0, "s")?;
        non_negative("max_damping", params.max_damping, "N·s/m")?;
        non_negative("min_speed", params.min_speed, "m/s")?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &PassivityParams {
        &self.params
    }

    /// One step: `velocity` is the backward-difference device velocity over the last interval
    /// (m/s), `force` the environment's desired force for the next interval (N). Returns the force
    /// to apply (N).
    #[inline]
    pub fn step(&self, state: &mut PassivityState, velocity: f64, force: f64) -> f64 {
        let t = self.params.dt;
        // Observer: the energy of the interval that just ended, exact under zero-order hold.
        state.energy -= t * state.previous_force * velocity;
        // Controller: keep the predicted energy after the next interval non-negative.
        let predicted = state.energy - t * force * velocity;
        let mut alpha = 0.0;
        if predicted < 0.0 && velocity.abs() > self.params.min_speed {
            alpha = ((force * velocity - state.energy / t) / (velocity * velocity))
                .clamp(0.0, self.params.max_damping);
        }
        let applied = force - alpha * velocity;
        state.previous_force = applied;
        state.last_damping = alpha;
        applied
    }
}

/// Colgate & Brown: a wall of stiffness `wall_stiffness` (N/m) and damping `wall_damping`
/// (N·s/m), sampled with period `dt` (s) under a zero-order hold on a device with physical damping
/// `device_damping` (N·s/m), is passive when `b > K·T/2 + |B|`.
pub fn colgate_wall_is_passive(
    device_damping: f64,
    wall_stiffness: f64,
    wall_damping: f64,
    dt: f64,
) -> bool {
    device_damping > wall_stiffness * dt / 2.0 + wall_damping.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_counts_exact_zero_order_hold_energy() {
        let pc = PassivityController::new(PassivityParams {
            max_damping: 0.0,
            ..Default::default()
        })
        .unwrap();
        let mut s = PassivityState::default();
        // Constant force −2 N while moving at 0.1 m/s for 10 steps: 2 N·1 mm·10 = 2 mJ absorbed.
        pc.step(&mut s, 0.0, -2.0);
        for _ in 0..10 {
            pc.step(&mut s, 0.1, -2.0);
        }
        assert!((s.energy - 2e-3).abs() < 1e-15, "{}", s.energy);
    }

    #[test]
    fn controller_damps_only_when_energy_would_go_negative() {
        let pc = PassivityController::new(PassivityParams::default()).unwrap();
        let mut s = PassivityState::default();
        // The environment pushes along the motion (generates energy): damped back to zero net output.
        let f = pc.step(&mut s, 0.1, 5.0);
        assert!(f < 5.0 && s.last_damping > 0.0);
        assert!(s.energy - 1e-3 * f * 0.1 >= -1e-15);
        // Resisting the motion absorbs energy: passed unchanged.
        let mut s = PassivityState::default();
        assert_eq!(pc.step(&mut s, 0.1, -5.0), -5.0);
        // v → 0 guard.
        let mut s = PassivityState::default();
        assert_eq!(pc.step(&mut s, 0.0, 5.0), 5.0);
    }

    #[test]
    fn colgate_condition() {
        assert!(!colgate_wall_is_passive(0.5, 5000.0, 0.0, 0.001));
        assert!(colgate_wall_is_passive(5.0, 5000.0, 0.0, 0.001));
        assert!(!colgate_wall_is_passive(5.0, 5000.0, 3.0, 0.001));
    }
}
