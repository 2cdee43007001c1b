//! Bounds on admittance parameters, so that a therapist cannot enter a configuration the device
//! cannot render (bedside robot thesis, 003 §3.4, eqs 3.8–3.10).
//!
//! At the largest position error `e_max` and the largest model velocity `V_max`, the model must
//! not ask for more than the largest force: `K·e_max + B·V_max ≤ F_max`, i.e.
//! `K ≤ (F_max − B·V_max)/e_max`. With the thesis's 222.4 N, 400 mm and 2000 mm/s this is
//! `K ≤ 0.556 − 5B` in N/mm and N·s/mm (556 − 5B in N/m and N·s/m). Damping has an empirical
//! minimum `B_min` (dissipation for stability) and mass a minimum `m_min` (noise sensitivity).

use crate::error::{ParameterError, positive};

/// What a device can render; from its profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceLimits {
    /// Largest force the system generates, N (thesis: 222.4 N).
    pub max_force: f64,
    /// Largest position error between the model and its spring reference, m (thesis: 0.4 m).
    pub max_position_error: f64,
    /// Largest model velocity the PD loop can follow, m/s (thesis: 2 m/s: a 2 mm step at 1 kHz).
    pub max_velocity: f64,
    /// Smallest stable damping B_min, N·s/m (found on the device: K high, B lowered until unstable).
    pub min_damping: f64,
    /// Smallest mass m_min, kg, below which sensor noise drives the model.
    pub min_mass: f64,
}

impl Default for DeviceLimits {
    /// The bedside robot of the thesis; B_min and m_min are GAP values (chosen: 5 N·s/m, 1 kg).
    fn default() -> Self {
        Self {
            max_force: 222.4,
            max_position_error: 0.4,
            max_velocity: 2.0,
            min_damping: 5.0,
            min_mass: 1.0,
        }
    }
}

/// An admittance configuration a therapist or exercise preset asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceConfig {
    /// Virtual mass M, kg.
    pub mass: f64,
    /// Virtual damping B, N·s/m.
    pub damping: f64,
    /// Virtual stiffness K, N/m.
    pub stiffness: f64,
    /// Largest trajectory/model velocity V_max, m/s.
    pub max_velocity: f64,
    /// Largest force F_max, N.
    pub max_force: f64,
}

/// Which bound a configuration breaks, with the values, for the message shown to the user.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainBoundViolation {
    /// A device limit itself is not a positive finite number.
    #[error("device limits: {0}")]
    InvalidLimits(ParameterError),
    /// A configuration value is not a number in its basic range.
    #[error("admittance configuration: {0}")]
    InvalidConfig(ParameterError),
    /// M < m_min.
    #[error("mass M = {mass} kg is below the device minimum m_min = {min_mass} kg")]
    MassBelowMinimum {
        /// Requested M, kg.
        mass: f64,
        /// Device m_min, kg.
        min_mass: f64,
    },
    /// B < B_min.
    #[error("damping B = {damping} N·s/m is below the device minimum B_min = {min_damping} N·s/m")]
    DampingBelowMinimum {
        /// Requested B, N·s/m.
        damping: f64,
        /// Device B_min, N·s/m.
        min_damping: f64,
    },
    /// V_max above the device's.
    #[error(
        "maximum velocity V_max = {max_velocity} m/s exceeds the device's {device_max_velocity} m/s"
    )]
    VelocityAboveDevice {
        /// Requested V_max, m/s.
        max_velocity: f64,
        /// Device limit, m/s.
        device_max_velocity: f64,
    },
    /// F_max above the device's.
    #[error("maximum force F_max = {max_force} N exceeds the device's {device_max_force} N")]
    ForceAboveDevice {
        /// Requested F_max, N.
        max_force: f64,
        /// Device limit, N.
        device_max_force: f64,
    },
    /// K above (F_max − B·V_max)/e_max.
    #[error(
        "stiffness K = {stiffness} N/m exceeds the bound K ≤ (F_max − B·V_max)/e_max = ({max_force} N − {damping} N·s/m × {max_velocity} m/s)/{max_position_error} m = {bound:.3} N/m"
    )]
    StiffnessAboveBound {
        /// Requested K, N/m.
        stiffness: f64,
        /// The bound for this B, N/m (negative when B·V_max alone exceeds F_max).
        bound: f64,
        /// B used in the bound, N·s/m.
        damping: f64,
        /// F_max used, N.
        max_force: f64,
        /// V_max used, m/s.
        max_velocity: f64,
        /// e_max used, m.
        max_position_error: f64,
    },
}

impl DeviceLimits {
    /// Largest stiffness K (N/m) allowed with damping `damping` (N·s/m) under `config`'s F_max and V_max.
    pub fn stiffness_bound(&self, damping: f64, max_force: f64, max_velocity: f64) -> f64 {
        (max_force - damping * max_velocity) / self.max_position_error
    }

    /// Accepts `config` or names the first bound it breaks, checked in this order: basic ranges,
    /// M ≥ m_min, B ≥ B_min, V_max and F_max within the device's, then the K–B line.
    pub fn check(&self, config: &AdmittanceConfig) -> Result<(), GainBoundViolation> {
        let inf = f64::INFINITY;
        let lim = |name, value, unit| positive(name, value, inf, unit);
        lim("max_force", self.max_force, "N").map_err(GainBoundViolation::InvalidLimits)?;
        lim("max_position_error", self.max_position_error, "m")
            .map_err(GainBoundViolation::InvalidLimits)?;
        lim("max_velocity", self.max_velocity, "m/s").map_err(GainBoundViolation::InvalidLimits)?;
        lim("min_damping", self.min_damping, "N·s/m").map_err(GainBoundViolation::InvalidLimits)?;
        lim("min_mass", self.min_mass, "kg").map_err(GainBoundViolation::InvalidLimits)?;

        let cfg = |name, value, unit| {
            crate::error::non_negative(name, value, unit).map_err(GainBoundViolation::InvalidConfig)
        };
        cfg("mass", config.mass, "kg")?;
        cfg("damping", config.damping, "N·s/m")?;
        cfg("stiffness", config.stiffness, "N/m")?;
        lim("max_velocity", config.max_velocity, "m/s")
            .map_err(GainBoundViolation::InvalidConfig)?;
        lim("max_force", config.max_force, "N").map_err(GainBoundViolation::InvalidConfig)?;

        if config.mass < self.min_mass {
            return Err(GainBoundViolation::MassBelowMinimum {
                mass: config.mass,
                min_mass: self.min_mass,
            });
        }
        if config.damping < self.min_damping {
            return Err(GainBoundViolation::DampingBelowMinimum {
                damping: config.damping,
                min_damping: self.min_damping,
            });
        }
        if config.max_velocity > self.max_velocity {
            return Err(GainBoundViolation::VelocityAboveDevice {
                max_velocity: config.max_velocity,
                device_max_velocity: self.max_velocity,
            });
        }
        if config.max_force > self.max_force {
            return Err(GainBoundViolation::ForceAboveDevice {
                max_force: config.max_force,
                device_max_force: self.max_force,
            });
        }
        let bound = self.stiffness_bound(config.damping, config.max_force, config.max_velocity);
        if config.stiffness > bound {
            return Err(GainBoundViolation::StiffnessAboveBound {
                stiffness: config.stiffness,
                bound,
                damping: config.damping,
                max_force: config.max_force,
                max_velocity: config.max_velocity,
                max_position_error: self.max_position_error,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: 003 §3.4 eq 3.9–3.10: F_max 222.4 N, e_max 400 mm, V_max 2000 mm/s ⇒ K ≤ 0.556 − 5B
    /// (N/mm, N·s/mm).
    fn thesis_config(stiffness_n_per_mm: f64, damping_n_s_per_mm: f64) -> AdmittanceConfig {
        AdmittanceConfig {
            mass: 5.0,
            damping: damping_n_s_per_mm * 1000.0,
            stiffness: stiffness_n_per_mm * 1000.0,
            max_velocity: 2.0,
            max_force: 222.4,
        }
    }

    #[test]
    fn published_bound_k_le_0_556_minus_5b() {
        let limits = DeviceLimits::default();
        for b in [0.01, 0.05, 0.1] {
            let bound = 0.556 - 5.0 * b;
            let b_si = b * 1000.0;
            assert!((limits.stiffness_bound(b_si, 222.4, 2.0) - bound * 1000.0).abs() < 1e-9);
            // Just inside: 0.1 % below the line.
            assert_eq!(limits.check(&thesis_config(bound * 0.999, b)), Ok(()));
            // Just outside: 0.1 % above the line, named with its value.
            let err = limits.check(&thesis_config(bound * 1.001, b)).unwrap_err();
            match err {
                GainBoundViolation::StiffnessAboveBound {
                    bound: reported, ..
                } => assert!((reported - bound * 1000.0).abs() < 1e-9),
                other => panic!("wrong violation {other:?}"),
            }
        }
        let msg = limits
            .check(&thesis_config(0.31, 0.05))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("stiffness K = 310 N/m"), "{msg}");
        assert!(msg.contains("/0.4 m = 306.000 N/m"), "{msg}");
    }

    #[test]
    fn minimum_damping_and_mass_and_device_maxima_are_named() {
        let limits = DeviceLimits::default();
        let mut c = thesis_config(0.1, 0.05);
        c.damping = 4.0;
        assert!(matches!(
            limits.check(&c),
            Err(GainBoundViolation::DampingBelowMinimum { damping: 4.0, .. })
        ));
        let mut c = thesis_config(0.1, 0.05);
        c.mass = 0.5;
        assert!(
            limits
                .check(&c)
                .unwrap_err()
                .to_string()
                .contains("m_min = 1 kg")
        );
        let mut c = thesis_config(0.1, 0.05);
        c.max_velocity = 2.5;
        assert!(
            limits
                .check(&c)
                .unwrap_err()
                .to_string()
                .contains("V_max = 2.5 m/s")
        );
        let mut c = thesis_config(0.1, 0.05);
        c.max_force = 300.0;
        assert!(
            limits
                .check(&c)
                .unwrap_err()
                .to_string()
                .contains("F_max = 300 N")
        );
        let mut c = thesis_config(0.1, 0.05);
        c.stiffness = f64::NAN;
        assert!(
            limits
                .check(&c)
                .unwrap_err()
                .to_string()
                .contains("stiffness must be a finite")
        );
    }
}
