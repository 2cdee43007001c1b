//! The application patients and therapists use.
//!
//! # What belongs here
//! The eframe/egui/wgpu app (with the native-app issue): the bedside patient view, the therapist
//! console, the haptic thread that steps games against the device over zenoh, the 3D scene
//! renderer, recording to MCAP and headless replay rendering.
//!
//! The `rehab analyze` command computes the movement indicators of one reach in a CSV file
//! ([`analysis`]) or of every reach of a recorded session ([`session_analysis`]).
//!
//! # What does not
//! Control laws (`rehab-physics`), hardware and the control loop (`rehab-device`), game rules and
//! metrics (`rehab-games`).
//!
//! `rehab check` runs the control core's headline check: the simulated bedside robot released
//! from a 0.2 m spring offset, against the analytic mass-spring-damper response
//! ([`bedside_release`]).

pub mod analysis;
pub mod assistant;
pub mod console;
pub mod device_link;
pub mod exercise_limits;
pub mod game;
pub mod haptic;
pub mod patients_panel;
pub mod plan_session;
pub mod program_panel;
pub mod recording;
pub mod records;
pub mod render;
pub mod replay;
pub mod report;
pub mod session;
pub mod session_analysis;
pub mod window;

use rehab_device::sim::{AdmittanceRig, LinearAxisParams, PlantError};
use rehab_physics::{AdmittanceParams, PositionPd};

/// One printed row of the release check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReleaseRow {
    /// Time, s.
    pub time: f64,
    /// Analytic mass-spring-damper position, m.
    pub analytic: f64,
    /// Simulated device position, m.
    pub device: f64,
}

/// Closed-form response of `m·ẍ + b·ẋ + k(x − x_ref) = 0` from rest at 0 (any damping ratio), m.
pub fn mass_spring_damper_release(m: f64, b: f64, k: f64, x_ref: f64, t: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let e0 = -x_ref; // initial error x(0) − x_ref
    let decay = (-zeta * wn * t).exp();
    let error = if zeta < 1.0 - 1e-9 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        e0 * decay * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
    } else if zeta > 1.0 + 1e-9 {
        let r = wn * (zeta * zeta - 1.0).sqrt();
        let (s1, s2) = (-zeta * wn + r, -zeta * wn - r);
        e0 * (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s2 - s1)
    } else {
        e0 * decay * (1.0 + wn * t)
    };
    x_ref + error
}

/// Runs the simulated bedside robot for `duration` s at `rate` Hz, released toward `x_ref` m, and
/// returns one row per `every` ticks.
pub fn bedside_release(
    admittance: AdmittanceParams,
    x_ref: f64,
    rate: f64,
    duration: f64,
    every: usize,
) -> Result<Vec<ReleaseRow>, PlantError> {
    let dt = 1.0 / rate;
    let mut rig = AdmittanceRig::new(
        admittance,
        PositionPd::default(),
        LinearAxisParams::default(),
        dt,
    )?;
    let ticks = (duration * rate).round() as usize;
    let mut rows = Vec::with_capacity(ticks / every.max(1) + 1);
    for tick in 0..=ticks {
        let s = rig.tick(0.0, x_ref);
        if tick % every.max(1) == 0 {
            let time = tick as f64 * dt;
            rows.push(ReleaseRow {
                time,
                analytic: mass_spring_damper_release(
                    admittance.mass,
                    admittance.damping,
                    admittance.stiffness,
                    x_ref,
                    time,
                ),
                device: s.device_position,
            });
        }
    }
    Ok(rows)
}
