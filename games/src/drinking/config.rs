//! The drinking task's parameters: the arm, the table and the glass, the grasp, the liquid,
//! checked.

use super::*;

/// How the patient grasps and releases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspMode {
    /// Holding the hand still at the glass (or over the place) for `grasp_dwell`.
    #[default]
    Dwell,
    /// A button (on screen, a key, a device input): [`DrinkingTask::set_grasp_input`].
    Button,
}

/// Configuration of the drinking task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrinkingConfig {
    /// The arm and the body.
    pub arm: ArmGeometry,
    /// Height of the table top, m (−0.5–0.2). Default −0.10 m.
    pub table_height: f64,
    /// Where the glass stands for the right arm (x, y on the table; mirrored for the left), m.
    /// Default (0.08, 0.12).
    pub glass_place: [f64; 2],
    /// Glass radius, m (0.02–0.05). Default 0.03 m.
    pub glass_radius: f64,
    /// Glass height, m (0.05–0.2). Default 0.11 m.
    pub glass_height: f64,
    /// Mass of the empty glass, kg (0.01–1). Default 0.05 kg. The water's mass is added.
    pub glass_mass: f64,
    /// Fill level as a fraction of the height (0.1–0.98). Default 0.9.
    pub fill: f64,
    /// Damping ratio of the liquid's sloshing (0.005–1). Default 0.05.
    pub slosh_damping_ratio: f64,
    /// Rate at which liquid above the rim leaves, 1/s (0.1–100). Default 5.
    pub spill_rate: f64,
    /// Grasp by dwell or button.
    pub grasp_mode: GraspMode,
    /// Dwell to grasp or release, s (0.1–5). Default 0.5 s.
    pub grasp_dwell: f64,
    /// How near the hand must be to the grasp point, m (0.005–0.05). Default 0.02 m.
    pub grasp_tolerance: f64,
    /// Time to hold the glass at the mouth, s (0.5–20). Default 2 s.
    pub drink_time: f64,
    /// How near the glass must be to the mouth, m (0.01–0.08). Default 0.03 m.
    pub mouth_tolerance: f64,
    /// How near its place the glass must be put down, m (0.01–0.1). Default 0.03 m.
    pub place_tolerance: f64,
    /// The hand's rest position on the table for the right arm (x, y), m. Default (0.14, −0.12).
    pub rest: [f64; 2],
    /// How near the rest the hand must come back, m (0.01–0.08). Default 0.025 m.
    pub rest_tolerance: f64,
    /// Time allowed for each phase, s (5–300). Default 40 s.
    pub phase_timeout: f64,
    /// What the time score expects for the whole task, s (5–300). Default 20 s.
    pub reference_time: f64,
    /// Radius of the hand's proxy, m (0.005–0.03). Default 0.01 m.
    pub proxy_radius: f64,
    /// Coupling stiffness, N/m (100–5000). Default 1000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m (0–50). Default 10 N·s/m.
    pub coupling_damping: f64,
    /// Stiffness of the table and the glass as the hand feels them, N/m (100–10000). Default
    /// 3000 N/m.
    pub surface_stiffness: f64,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for DrinkingConfig {
    fn default() -> Self {
        Self {
            arm: ArmGeometry::default(),
            table_height: -0.10,
            glass_place: [0.08, 0.12],
            glass_radius: 0.03,
            glass_height: 0.11,
            glass_mass: 0.05,
            fill: 0.9,
            slosh_damping_ratio: 0.05,
            spill_rate: 5.0,
            grasp_mode: GraspMode::Dwell,
            grasp_dwell: 0.5,
            grasp_tolerance: 0.02,
            drink_time: 2.0,
            mouth_tolerance: 0.03,
            place_tolerance: 0.03,
            rest: [0.14, -0.12],
            rest_tolerance: 0.025,
            phase_timeout: 40.0,
            reference_time: 20.0,
            proxy_radius: 0.01,
            coupling_stiffness: 1000.0,
            coupling_damping: 10.0,
            surface_stiffness: 3000.0,
            dt: 0.001,
        }
    }
}

impl DrinkingConfig {
    /// Checks every field, and that the glass, the mouth and the rest are within the arm's reach.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range =
            |field, value, lo, hi| ConfigError::check_range("drinking", field, value, lo, hi);
        self.arm.validate("drinking")?;
        range("table_height", self.table_height, -0.5, 0.2)?;
        for v in self.glass_place {
            range("glass_place", v, -1.0, 1.0)?;
        }
        range("glass_radius", self.glass_radius, 0.02, 0.05)?;
        range("glass_height", self.glass_height, 0.05, 0.2)?;
        range("glass_mass", self.glass_mass, 0.01, 1.0)?;
        range("fill", self.fill, 0.1, 0.98)?;
        range("slosh_damping_ratio", self.slosh_damping_ratio, 0.005, 1.0)?;
        range("spill_rate", self.spill_rate, 0.1, 100.0)?;
        range("grasp_dwell", self.grasp_dwell, 0.1, 5.0)?;
        range("grasp_tolerance", self.grasp_tolerance, 0.005, 0.05)?;
        range("drink_time", self.drink_time, 0.5, 20.0)?;
        range("mouth_tolerance", self.mouth_tolerance, 0.01, 0.08)?;
        range("place_tolerance", self.place_tolerance, 0.01, 0.1)?;
        for v in self.rest {
            range("rest", v, -1.0, 1.0)?;
        }
        range("rest_tolerance", self.rest_tolerance, 0.01, 0.08)?;
        range("phase_timeout", self.phase_timeout, 5.0, 300.0)?;
        range("reference_time", self.reference_time, 5.0, 300.0)?;
        range("proxy_radius", self.proxy_radius, 0.005, 0.03)?;
        range("coupling_stiffness", self.coupling_stiffness, 100.0, 5000.0)?;
        range("coupling_damping", self.coupling_damping, 0.0, 50.0)?;
        range("surface_stiffness", self.surface_stiffness, 100.0, 10_000.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        self.arm
            .check_reachable("drinking", "glass_place", self.grasp_point())?;
        self.arm
            .check_reachable("drinking", "arm (mouth)", self.mouth_hand_target())?;
        self.arm
            .check_reachable("drinking", "rest", self.rest_position())?;
        Ok(())
    }

    /// Where the glass stands (its centre), m.
    pub fn glass_position(&self) -> [f64; 3] {
        self.arm.place([
            self.glass_place[0],
            self.glass_place[1],
            self.table_height + self.glass_height / 2.0,
        ])
    }

    /// Where the hand's centre holds the glass: at its lateral side, m.
    pub fn grasp_offset(&self) -> [f64; 3] {
        [
            self.arm.mirror() * (self.glass_radius + self.proxy_radius + GRASP_GAP),
            0.0,
            0.0,
        ]
    }

    /// Where the hand grasps the glass standing at its place, m.
    pub fn grasp_point(&self) -> [f64; 3] {
        add(self.glass_position(), self.grasp_offset())
    }

    /// The glass's centre when its near rim touches the mouth, m.
    pub fn glass_at_mouth(&self) -> [f64; 3] {
        let m = self.arm.mouth();
        [
            m[0],
            m[1] + self.glass_radius,
            m[2] - self.glass_height / 2.0,
        ]
    }

    /// Where the hand is when the glass is at the mouth, m.
    pub fn mouth_hand_target(&self) -> [f64; 3] {
        add(self.glass_at_mouth(), self.grasp_offset())
    }

    /// The hand's rest on the table, m.
    pub fn rest_position(&self) -> [f64; 3] {
        self.arm.place([
            self.rest[0],
            self.rest[1],
            self.table_height + self.proxy_radius + 0.005,
        ])
    }

    pub(super) fn water_mass(&self) -> f64 {
        WATER_DENSITY
            * std::f64::consts::PI
            * self.glass_radius.powi(2)
            * self.glass_height
            * self.fill
    }
}
