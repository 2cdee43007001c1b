//! The clock game's parameters: layout, targets, reach, timing, assistance and adaptation, checked.

use super::*;

/// Planar (8 targets) or 3D (4 targets).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockLayout {
    /// 8 targets 45° apart in the horizontal plane.
    Planar,
    /// 4 targets 90° apart in the frontal plane.
    Spatial,
}

/// Order of the targets in a round.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetOrder {
    /// Clockwise from N (or NE in 3D).
    InOrder,
    /// Shuffled every round from the seed.
    Randomised,
}

/// Which arm plays (with the body, where the arm is).
pub use crate::body::Side;

/// How assistance adapts after each outward reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdaptationMode {
    /// The three levels of 004 eq 5.3 → (K, t).
    Levels,
    /// 004 eqs 3.6–3.7 with clamping.
    Continuous,
    /// Keep the initial K and t.
    Off,
}

/// The clock game's configuration (TOML-loadable; every field validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClockConfig {
    /// Planar or 3D.
    pub layout: ClockLayout,
    /// Distance of the targets from the centre, m (0.02–0.4). Default 0.14 m (004).
    pub reach: f64,
    /// Workspace scaling to the patient's reach (0.3–2), multiplies `reach`. Default 1.
    pub scale: f64,
    /// Rounds through all targets (1–100). Default 1.
    pub rounds: u32,
    /// Target order.
    pub order: TargetOrder,
    /// Seed of the randomised order.
    pub seed: u64,
    /// Distance to the target that counts as reached, m (0.002–0.05). Default 0.01 m (GAP).
    pub target_tolerance: f64,
    /// Time to stay within the tolerance, s (0–2). Default 0.2 s (GAP).
    pub dwell: f64,
    /// A reach times out after this many movement times (1–10). Default 2.
    pub timeout_factor: f64,
    /// Which arm.
    pub side: Side,
    /// Centre of the clock in device coordinates, m.
    pub centre: [f64; 3],
    /// Adaptation.
    pub adaptation: AdaptationMode,
    /// Starting assistance stiffness, N/m (0–2000). Default 300 N/m (level 2).
    pub initial_stiffness: f64,
    /// Starting movement time, s (1–20). Default 7.5 s (level 2).
    pub initial_movement_time: f64,
    /// Assistance damping d, N·s/m (0–100). Default 5.
    pub assistance_damping: f64,
    /// Stiffness of the axis out of the game's plane, N/m (0–10000). Default 5000 (004).
    pub out_of_plane_stiffness: f64,
    /// Haptic step, s (1e-4–0.01). Default 0.001 s.
    pub dt: f64,
}

impl Default for ClockConfig {
    fn default() -> Self {
        Self {
            layout: ClockLayout::Planar,
            reach: 0.14,
            scale: 1.0,
            rounds: 1,
            order: TargetOrder::InOrder,
            seed: 1,
            target_tolerance: 0.01,
            dwell: 0.2,
            timeout_factor: 2.0,
            side: Side::Right,
            centre: [0.0; 3],
            adaptation: AdaptationMode::Levels,
            initial_stiffness: 300.0,
            initial_movement_time: 7.5,
            assistance_damping: 5.0,
            out_of_plane_stiffness: 5000.0,
            dt: 0.001,
        }
    }
}

impl ClockConfig {
    /// Parses TOML text and validates it.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError {
            game: "clock",
            field: "toml",
            value: String::new(),
            message: e.to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range("clock", field, value, lo, hi);
        range("reach", self.reach, 0.02, 0.4)?;
        range("scale", self.scale, 0.3, 2.0)?;
        range("rounds", f64::from(self.rounds), 1.0, 100.0)?;
        range("target_tolerance", self.target_tolerance, 0.002, 0.05)?;
        range("dwell", self.dwell, 0.0, 2.0)?;
        range("timeout_factor", self.timeout_factor, 1.0, 10.0)?;
        range("initial_stiffness", self.initial_stiffness, 0.0, 2000.0)?;
        range(
            "initial_movement_time",
            self.initial_movement_time,
            1.0,
            20.0,
        )?;
        range("assistance_damping", self.assistance_damping, 0.0, 100.0)?;
        range(
            "out_of_plane_stiffness",
            self.out_of_plane_stiffness,
            0.0,
            10_000.0,
        )?;
        range("dt", self.dt, 1e-4, 0.01)?;
        for c in self.centre {
            range("centre", c, -1.0, 1.0)?;
        }
        if self.target_tolerance >= 0.5 * self.reach * self.scale {
            return Err(ConfigError {
                game: "clock",
                field: "target_tolerance",
                value: self.target_tolerance.to_string(),
                message: format!(
                    "must be under half the scaled reach ({} m)",
                    0.5 * self.reach * self.scale
                ),
            });
        }
        Ok(())
    }

    /// Direction names and unit vectors of the targets, in order, before mirroring.
    pub fn directions(&self) -> Vec<(&'static str, [f64; 3])> {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        match self.layout {
            ClockLayout::Planar => vec![
                ("N", [0.0, 1.0, 0.0]),
                ("NE", [s, s, 0.0]),
                ("E", [1.0, 0.0, 0.0]),
                ("SE", [s, -s, 0.0]),
                ("S", [0.0, -1.0, 0.0]),
                ("SW", [-s, -s, 0.0]),
                ("W", [-1.0, 0.0, 0.0]),
                ("NW", [-s, s, 0.0]),
            ],
            ClockLayout::Spatial => vec![
                ("NE", [s, 0.0, s]),
                ("SE", [s, 0.0, -s]),
                ("SW", [-s, 0.0, -s]),
                ("NW", [-s, 0.0, s]),
            ],
        }
    }

    /// Target positions, m, in device coordinates (scaled, mirrored for the left side).
    pub fn targets(&self) -> Vec<(&'static str, [f64; 3])> {
        let r = self.reach * self.scale;
        let mirror = if self.side == Side::Left { -1.0 } else { 1.0 };
        self.directions()
            .into_iter()
            .map(|(name, d)| {
                (
                    name,
                    [
                        self.centre[0] + mirror * r * d[0],
                        self.centre[1] + r * d[1],
                        self.centre[2] + r * d[2],
                    ],
                )
            })
            .collect()
    }
}
