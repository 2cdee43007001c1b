//! Device profiles: what a robot is, read from a TOML file in `assets/devices/`.
//!
//! A profile gives the degrees of freedom (each a linear axis in m/N/kg or a rotary one in
//! rad/N·m/kg·m²), their dynamics for the simulator, their travel, the default control gains,
//! the gain bounds therapists' settings are checked against, and the safety thresholds. Every
//! number is validated when the file is read, and an error names the file and the field.

mod validation;

use rehab_physics::{
    AdmittanceConfig, AdmittanceParams, DeviceLimits, PositionPd, VirtualCoupling,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Largest number of degrees of freedom a profile may have; state arrays are this long so the
/// control loop never allocates.
pub const MAX_DOF: usize = 6;

/// Errors reading a profile.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("cannot read device profile {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The TOML does not parse or does not match the schema.
    #[error("device profile {path}: {source}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Cause, with line and column.
        source: Box<toml::de::Error>,
    },
    /// A value out of its range ([`rehab_physics::OutOfRange`]'s check and words) or inconsistent
    /// with another (travel, kinematics, gains above their limits).
    #[error("device profile {path}: {field}: {message}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// The offending field, as a TOML path (`axes[1].mass`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// No profile with this name.
    #[error("no device profile named {name:?} in {dir}; available: {available}")]
    NotFound {
        /// Name asked for.
        name: String,
        /// Directory searched.
        dir: PathBuf,
        /// Names found there.
        available: String,
    },
}

/// Linear or rotary degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisKind {
    /// Prismatic: m, m/s, N, kg.
    Linear,
    /// Revolute: rad, rad/s, N·m, kg·m².
    Rotary,
}

/// One degree of freedom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisProfile {
    /// Name shown to people (`knee`, `x`, `flexion`).
    pub name: String,
    /// Linear or rotary.
    pub kind: AxisKind,
    /// Moving mass (kg) or inertia about the axis (kg·m²) the simulator integrates, > 0.
    pub mass: f64,
    /// Viscous friction, N·s/m or N·m·s/rad, ≥ 0.
    pub viscous_friction: f64,
    /// Coulomb friction, N or N·m, ≥ 0.
    pub coulomb_friction: f64,
    /// Gravity load at its maximum (`m·g·l` of a rotary link, N·m), applied as `g_max·sin(q)`; 0
    /// for axes that move in a horizontal plane or are gravity balanced.
    #[serde(default)]
    pub gravity_load: f64,
    /// Actuator force or torque limit, N or N·m, > 0.
    pub max_actuator_force: f64,
    /// Lower end of travel (the hard stop), m or rad.
    pub min_position: f64,
    /// Upper end of travel, m or rad.
    pub max_position: f64,
    /// Width of the soft boundary inside each hard stop, m or rad, ≥ 0.
    pub soft_boundary: f64,
    /// Encoder resolution, m or rad per count, > 0.
    pub encoder_resolution: f64,
    /// Force-sensor noise, standard deviation, N or N·m, ≥ 0.
    pub force_noise: f64,
    /// Where the axis starts, m or rad (inside the travel).
    #[serde(default)]
    pub home: f64,
    /// Outer PD proportional gain for this axis, overriding `control.pd_p` (axes of one robot can
    /// differ in inertia by orders of magnitude).
    #[serde(default)]
    pub pd_p: Option<f64>,
    /// Outer PD derivative gain for this axis, overriding `control.pd_d`.
    #[serde(default)]
    pub pd_d: Option<f64>,
}

/// Default gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlProfile {
    /// Admittance mass, kg or kg·m².
    pub admittance_mass: f64,
    /// Admittance damping, N·s/m or N·m·s/rad.
    pub admittance_damping: f64,
    /// Admittance stiffness about home, N/m or N·m/rad.
    pub admittance_stiffness: f64,
    /// Outer PD proportional gain, N/m or N·m/rad.
    pub pd_p: f64,
    /// Outer PD derivative gain, N·s/m or N·m·s/rad.
    pub pd_d: f64,
    /// Default coupling stiffness to the app's proxy, N/m or N·m/rad.
    pub coupling_stiffness: f64,
    /// Default coupling damping, N·s/m or N·m·s/rad.
    pub coupling_damping: f64,
    /// How far the device may stray from a replayed path, m or rad (NeReBot: wire-length error
    /// under 5 mm). Default 0.01.
    #[serde(default = "default_tracking_tolerance")]
    pub tracking_tolerance: f64,
}

fn default_tracking_tolerance() -> f64 {
    0.01
}

/// Largest interaction-force threshold a profile may set, N (N·m): above what a person exerts
/// on a bedside robot's handle, so a larger one could never trip.
pub const MAX_SAFETY_FORCE: f64 = 300.0;
/// Largest speed threshold a profile may set, m/s (rad/s).
pub const MAX_SAFETY_VELOCITY: f64 = 5.0;
/// Longest watchdog timeout a profile may set, s (the seeds use 20 ms; half a second is already
/// slower than a person's reaction to a robot that keeps pushing).
pub const MAX_WATCHDOG_TIMEOUT: f64 = 0.5;

/// The outer PD loop of an axis is unstable at a control rate (the sampled-PD rule
/// d·T/m ≤ 1 and p·T²/m ≤ 0.25 fails).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the PD gains of axis {axis} ({name}: p = {p} N/m, d = {d} N·s/m, mass {mass} kg) are unstable at {rate_hz} Hz \
     (p·T²/m = {ratio:.3} must be ≤ 0.25 and d·T/m = {dratio:.3} ≤ 1); this profile needs at least {min_rate_hz:.0} Hz",
    ratio = .p / (.rate_hz * .rate_hz * .mass),
    dratio = .d / (.rate_hz * .mass)
)]
pub struct UnstableRate {
    /// The first unstable axis.
    pub axis: usize,
    /// Its name.
    pub name: String,
    /// The rate checked, Hz.
    pub rate_hz: f64,
    /// Its P gain, N/m (N·m/rad).
    pub p: f64,
    /// Its D gain, N·s/m.
    pub d: f64,
    /// Its mass, kg (kg·m²).
    pub mass: f64,
    /// The lowest rate at which every axis is stable, Hz.
    pub min_rate_hz: f64,
}

/// Bounds on therapist-set gains (003 §3.4), per axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainLimitsProfile {
    /// F_max, N.
    pub max_force: f64,
    /// e_max, m.
    pub max_position_error: f64,
    /// V_max, m/s.
    pub max_velocity: f64,
    /// B_min, N·s/m.
    pub min_damping: f64,
    /// m_min, kg.
    pub min_mass: f64,
    /// Largest coupling stiffness a command may ask for, N/m.
    pub max_coupling_stiffness: f64,
    /// Largest coupling damping a command may ask for, N·s/m.
    pub max_coupling_damping: f64,
    /// Largest admittance mass `set_admittance` may ask for, kg (kg·m²). Default: 10 × the
    /// profile's admittance mass (a heavier handle barely moves under a patient's push).
    #[serde(default)]
    pub max_mass: Option<f64>,
    /// Largest admittance damping, N·s/m. Default: 10 × the larger of the profile's admittance
    /// damping and `min_damping`.
    #[serde(default)]
    pub max_damping: Option<f64>,
    /// Largest admittance stiffness, N/m. Default: `max_coupling_stiffness`.
    #[serde(default)]
    pub max_stiffness: Option<f64>,
}

/// The upper bounds on admittance gains a command may set (see [`GainLimitsProfile`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceBounds {
    /// kg or kg·m².
    pub max_mass: f64,
    /// N·s/m or N·m·s/rad.
    pub max_damping: f64,
    /// N/m or N·m/rad.
    pub max_stiffness: f64,
}

/// Safety thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyProfile {
    /// Largest rendered force (norm over the axes), N or N·m. 15 N halts the planar robot (004).
    pub max_force: f64,
    /// Largest speed (norm), m/s or rad/s; above it the device stops.
    pub max_velocity: f64,
    /// Heartbeat/command timeout before the watchdog trips, s. Default 0.02 s.
    pub watchdog_timeout: f64,
    /// Ramp over which the coupling force fades when the proxy goes stale or the watchdog trips, s.
    pub coupling_fade: f64,
    /// Proxy updates older than this are extrapolated; older than `watchdog_timeout` fade out, s.
    pub proxy_extrapolation: f64,
    /// Deceleration of the controlled stop on an emergency stop, m/s² or rad/s², > 0.
    pub stop_deceleration: f64,
    /// Damping of the safe hold state after a stop or watchdog trip, N·s/m.
    pub hold_damping: f64,
    /// Stiffness of the soft boundary before the hard stop, N/m or N·m/rad.
    pub boundary_stiffness: f64,
    /// Whether the device senses the limb's presence (003's foot sensor, a breakaway magnet).
    pub presence_sensor: bool,
    /// Force on the attachment above which it breaks away (NeReBot 30/50 N), N; 0 = none.
    pub breakaway_force: f64,
    /// A position jump per tick above this is a sensor spike, m or rad.
    pub spike_threshold: f64,
    /// The encoder counts as stuck when commanded to move (|force| above `stuck_force`) for this
    /// long without a count changing, s.
    pub stuck_time: f64,
    /// Actuator force above which a stuck encoder is suspected, N.
    pub stuck_force: f64,
}

/// Forward kinematics to the hand point shown in the app.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum KinematicsProfile {
    /// Axes are Cartesian coordinates of the hand (end-effector robots).
    Cartesian,
    /// A single joint; the hand point is not meaningful beyond the angle.
    Joint,
    /// A planar serial arm with rotary joints (ELISE 3R): link lengths in m.
    PlanarSerial {
        /// Link lengths a1, a2, …, m.
        link_lengths: Vec<f64>,
    },
    /// A wire-driven end effector (NeReBot, 001): the axes are the Cartesian coordinates of the
    /// cuff, moved by wires from fixed anchors that can only pull. The actuator force the loop
    /// asks for is realised by wire tensions kept between a taut pre-tension and the largest
    /// tension; what needs a push is rendered only as far as pulls can.
    WireDriven {
        /// Where each wire leaves the frame, m (three or more, around and above the limb).
        anchors: Vec<[f64; 3]>,
        /// Least tension of every wire (keeps them taut), N, ≥ 0.
        pretension: f64,
        /// Largest tension of a wire, N (NeReBot: 100 N).
        max_tension: f64,
        /// The limb's weight the wires carry, N (gravity pulls the cuff down by it), ≥ 0.
        limb_weight: f64,
    },
}

/// A whole device profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceProfile {
    /// Short name, as in `--sim <name>`.
    pub name: String,
    /// What the device is.
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// Default control rate, Hz.
    pub rate_hz: f64,
    /// Degrees of freedom.
    pub axes: Vec<AxisProfile>,
    /// Kinematics.
    pub kinematics: KinematicsProfile,
    /// Default gains.
    pub control: ControlProfile,
    /// Gain bounds.
    pub gain_limits: GainLimitsProfile,
    /// Safety thresholds.
    pub safety: SafetyProfile,
}

impl DeviceProfile {
    /// Reads and validates a profile file.
    pub fn from_file(path: &Path) -> Result<Self, ProfileError> {
        let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates profile text; `path` is only used in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ProfileError> {
        let profile: Self = toml::from_str(text).map_err(|source| ProfileError::Parse {
            path: path.to_owned(),
            source: Box::new(source),
        })?;
        profile.validate(path)?;
        Ok(profile)
    }

    /// Finds `name` (a file stem, or a path to a `.toml` file) in `dir`.
    pub fn find(name: &str, dir: &Path) -> Result<Self, ProfileError> {
        let as_path = Path::new(name);
        if as_path.extension().is_some_and(|e| e == "toml") && as_path.exists() {
            return Self::from_file(as_path);
        }
        let candidate = dir.join(format!("{name}.toml"));
        if candidate.exists() {
            return Self::from_file(&candidate);
        }
        Err(ProfileError::NotFound {
            name: name.to_owned(),
            dir: dir.to_owned(),
            available: Self::available(dir).join(", "),
        })
    }

    /// Names of the profiles in `dir`, sorted.
    pub fn available(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                let p = e.path();
                (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(str::to_owned))?
            })
            .collect();
        names.sort();
        names
    }

    /// Number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.axes.len()
    }

    /// Whether wires move the limb (NeReBot: 001): its axes have no actuator each, and the
    /// patient view draws an arrow per wire.
    pub fn is_wire_driven(&self) -> bool {
        matches!(self.kinematics, KinematicsProfile::WireDriven { .. })
    }

    /// Whether the device holds the patient's hand at a point of its workspace (a Cartesian
    /// handle or a wire-driven cuff with two or more axes): where the arm can be reconstructed
    /// from the hand's position.
    pub fn holds_hand_at_a_point(&self) -> bool {
        matches!(
            self.kinematics,
            KinematicsProfile::Cartesian | KinematicsProfile::WireDriven { .. }
        ) && self.dof() >= 2
    }

    /// The default admittance parameters.
    pub fn admittance(&self) -> AdmittanceParams {
        AdmittanceParams {
            mass: self.control.admittance_mass,
            damping: self.control.admittance_damping,
            stiffness: self.control.admittance_stiffness,
            ..AdmittanceParams::default()
        }
    }

    /// The default PD gains.
    pub fn pd(&self) -> PositionPd {
        PositionPd {
            p: self.control.pd_p,
            d: self.control.pd_d,
        }
    }

    /// The outer PD gains of axis `i` (its override, else the profile's).
    pub fn axis_pd(&self, i: usize) -> PositionPd {
        let axis = self.axes.get(i);
        PositionPd {
            p: axis.and_then(|a| a.pd_p).unwrap_or(self.control.pd_p),
            d: axis.and_then(|a| a.pd_d).unwrap_or(self.control.pd_d),
        }
    }

    /// The lowest control rate at which every axis' outer PD is stable on its mass, Hz: the
    /// sampled-PD rule d·T/m ≤ 1 and p·T²/m ≤ 0.25 (T the period) solved for 1/T.
    pub fn min_stable_rate(&self) -> f64 {
        (0..self.axes.len())
            .map(|i| {
                let pd = self.axis_pd(i);
                let m = self.axes[i].mass;
                (pd.p / (0.25 * m)).sqrt().max(pd.d / m)
            })
            .fold(0.0, f64::max)
    }

    /// Checks the outer PD of every axis at `rate_hz` (the rate the loop will run at, which a
    /// slow DAQ link or `--rate` may make lower than the profile's): the first unstable axis,
    /// with its numbers.
    pub fn check_rate(&self, rate_hz: f64) -> Result<(), UnstableRate> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(UnstableRate {
                axis: 0,
                name: self
                    .axes
                    .first()
                    .map(|a| a.name.clone())
                    .unwrap_or_default(),
                rate_hz,
                p: 0.0,
                d: 0.0,
                mass: 0.0,
                min_rate_hz: self.min_stable_rate(),
            });
        }
        let t = 1.0 / rate_hz;
        for (i, a) in self.axes.iter().enumerate() {
            let pd = self.axis_pd(i);
            // A small relative margin so the rate the rule itself gives passes.
            let eps = 1e-12;
            if pd.d * t / a.mass > 1.0 + eps || pd.p * t * t / a.mass > 0.25 * (1.0 + eps) {
                return Err(UnstableRate {
                    axis: i,
                    name: a.name.clone(),
                    rate_hz,
                    p: pd.p,
                    d: pd.d,
                    mass: a.mass,
                    min_rate_hz: self.min_stable_rate(),
                });
            }
        }
        Ok(())
    }

    /// The default coupling.
    pub fn coupling(&self) -> VirtualCoupling {
        VirtualCoupling {
            stiffness: self.control.coupling_stiffness,
            damping: self.control.coupling_damping,
        }
    }

    /// The upper bounds on admittance gains (the profile's, or the stated defaults).
    pub fn admittance_bounds(&self) -> AdmittanceBounds {
        let g = &self.gain_limits;
        let c = &self.control;
        AdmittanceBounds {
            max_mass: g.max_mass.unwrap_or(10.0 * c.admittance_mass),
            max_damping: g
                .max_damping
                .unwrap_or(10.0 * c.admittance_damping.max(g.min_damping)),
            max_stiffness: g.max_stiffness.unwrap_or(g.max_coupling_stiffness),
        }
    }

    /// The gain bounds as the physics crate checks them.
    pub fn device_limits(&self) -> DeviceLimits {
        let g = &self.gain_limits;
        DeviceLimits {
            max_force: g.max_force,
            max_position_error: g.max_position_error,
            max_velocity: g.max_velocity,
            min_damping: g.min_damping,
            min_mass: g.min_mass,
        }
    }

    /// The hand point for joint or Cartesian coordinates `q` (first `dof` entries used), m.
    pub fn hand_point(&self, q: &[f64; MAX_DOF]) -> [f64; 3] {
        match &self.kinematics {
            KinematicsProfile::Cartesian | KinematicsProfile::WireDriven { .. } => {
                let mut p = [0.0; 3];
                for (out, x) in p.iter_mut().zip(q.iter().take(self.dof())) {
                    *out = *x;
                }
                p
            }
            KinematicsProfile::Joint => [q[0], 0.0, 0.0],
            KinematicsProfile::PlanarSerial { link_lengths } => {
                let (mut x, mut y, mut angle) = (0.0, 0.0, 0.0);
                for (l, qi) in link_lengths.iter().zip(q.iter()) {
                    angle += qi;
                    x += l * angle.cos();
                    y += l * angle.sin();
                }
                [x, y, 0.0]
            }
        }
    }
}

/// The directory with the shipped profiles: `$REHAB_ASSETS/devices`, else `assets/devices` found
/// from the current directory or next to the executable's workspace.
pub fn default_profile_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("REHAB_ASSETS") {
        return PathBuf::from(dir).join("devices");
    }
    let compiled = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/devices");
    let local = PathBuf::from("assets/devices");
    if local.is_dir() { local } else { compiled }
}

#[cfg(test)]
mod tests;
