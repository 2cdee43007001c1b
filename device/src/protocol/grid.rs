//! The resolution of what the protocol's senders write: the device's state readings and the app's
//! assistance commands are rounded by their sender to binary grids — steps of 2⁻ⁿ in their unit —
//! finer than any sensor or actuator of the shipped profiles resolves (the encoders count 10 µm
//! or 100 µm, the load cells' noise is 0.01–0.2 N). On a grid a value has few significant bits,
//! so a recording of every state compresses to a few bytes a sample instead of the ~90 that the
//! sensors' noise in the low bits of a float64 costs (BENCHMARKS.md, issue 20); nothing the
//! sensors measured is lost. The layout of the messages is unchanged (`float64` fields): a reader
//! needs to know nothing of this, and a sender that does not round is still understood.
//!
//! The steps are the protocol's, like a field's type, not a device's setting: the app, the
//! recording and `--verify` must agree on them bit for bit.

use super::{ArmJointsMsg, AssistanceMsg, DeviceStateMsg};

/// Positions (device state, assistance references, starts and targets): 2⁻²⁰ m ≈ 0.95 µm
/// (2⁻²⁰ rad ≈ 0.95 µrad on a rotary axis).
pub use rehab_physics::grid::{POSITION_PLACES, all_on_grid, on_grid};
/// Velocities: 2⁻¹⁶ m/s ≈ 15 µm/s (rad/s).
pub const VELOCITY_PLACES: i32 = 16;
/// Forces (measured, rendered, motor): 2⁻¹² N ≈ 0.24 mN (N·m).
pub const FORCE_PLACES: i32 = 12;
/// The upper-arm accelerometer: 2⁻¹² m/s² ≈ 0.24 mm/s².
pub const ACCELERATION_PLACES: i32 = 12;

/// Joint angles (the arm's, reconstructed or true): 2⁻²⁰ rad ≈ 0.95 µrad (004's accuracy is
/// 8.3·10⁻³ rad).
pub const ANGLE_PLACES: i32 = 20;

impl DeviceStateMsg {
    /// This state with its readings on the protocol's grids (what a device publishes).
    pub fn on_grid(mut self) -> Self {
        all_on_grid(&mut self.position, POSITION_PLACES);
        all_on_grid(&mut self.velocity, VELOCITY_PLACES);
        all_on_grid(&mut self.measured_force, FORCE_PLACES);
        all_on_grid(&mut self.rendered_force, FORCE_PLACES);
        all_on_grid(&mut self.motor_force, FORCE_PLACES);
        self.upper_arm_acceleration = on_grid(self.upper_arm_acceleration, ACCELERATION_PLACES);
        self
    }
}

impl AssistanceMsg {
    /// This command with its positions and velocities on the protocol's grids (what the app
    /// sends; the gains are the exercise's, as they are).
    pub fn on_grid(mut self) -> Self {
        all_on_grid(&mut self.reference_position, POSITION_PLACES);
        all_on_grid(&mut self.reference_velocity, VELOCITY_PLACES);
        all_on_grid(&mut self.start, POSITION_PLACES);
        all_on_grid(&mut self.target, POSITION_PLACES);
        self
    }
}

impl ArmJointsMsg {
    /// These joints on the protocol's angle grid (what the device's `sim/arm_truth` publishes and
    /// the app records of its reconstruction).
    pub fn on_grid(mut self) -> Self {
        all_on_grid(&mut self.joints, ANGLE_PLACES);
        self.swivel = on_grid(self.swivel, ANGLE_PLACES);
        self
    }
}

/// A point or a vector drawn for a viewer (Foxglove's scenes and transforms), m: on the position
/// grid — a drawing needs no finer, and a drawn value's noisy low bits would cost the recording
/// more than the rest of the drawing.
pub fn drawn(p: [f64; 3]) -> [f64; 3] {
    p.map(|x| on_grid(x, POSITION_PLACES))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_on_the_grid_differs_from_its_readings_by_under_half_a_step() {
        let mut s = DeviceStateMsg::default();
        s.position[0] = 0.1 + 1e-7;
        s.velocity[1] = -0.2 - 3e-6;
        s.measured_force[0] = 2.0 + 1e-5;
        s.upper_arm_acceleration = 9.81;
        let g = s.on_grid();
        let half = |p: i32| 0.5 / 2f64.powi(p);
        assert!((g.position[0] - s.position[0]).abs() <= half(POSITION_PLACES));
        assert!((g.velocity[1] - s.velocity[1]).abs() <= half(VELOCITY_PLACES));
        assert!((g.measured_force[0] - s.measured_force[0]).abs() <= half(FORCE_PLACES));
        assert!((g.upper_arm_acceleration - 9.81).abs() <= half(ACCELERATION_PLACES));
        assert_ne!(
            g.position[0], s.position[0],
            "the test's values were off the grid"
        );
        assert_eq!((g.time, g.sequence), (s.time, s.sequence));
    }
}
