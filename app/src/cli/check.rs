//! `rehab check`: the control core's headline check, the simulated bedside robot released from a
//! spring offset against the analytic mass-spring-damper response.

use rehab_device::sim::{AdmittanceRig, LinearAxisParams, PlantError};
use rehab_physics::{AdmittanceParams, PositionPd};

/// The control core's headline check: the simulated bedside robot released from a spring
/// offset against the analytic response.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Spring offset the simulated robot is released from, m (−0.4 to 0.4).
    #[arg(long, default_value_t = 0.2)]
    pub offset: f64,
    /// Simulated seconds.
    #[arg(long, default_value_t = 3.0)]
    pub duration: f64,
}

/// Prints the release check.
pub fn run(args: &CheckArgs) -> anyhow::Result<()> {
    let CheckArgs { offset, duration } = *args;
    if !(offset.is_finite() && offset.abs() <= 0.4) {
        anyhow::bail!(
            "--offset {offset} m is out of range: expected −0.4 to 0.4 m (the bedside robot's travel)"
        );
    }
    if !(duration.is_finite() && (0.0..=60.0).contains(&duration)) {
        anyhow::bail!("--duration {duration} s is out of range: expected 0 to 60 s");
    }
    let admittance = AdmittanceParams::default();
    println!(
        "rehab {}: simulated bedside robot (1 DOF) under admittance + PD at 1 kHz",
        env!("CARGO_PKG_VERSION")
    );
    println!(
        "admittance M = {} kg, B = {} N·s/m, K = {} N/m; released from a {offset} m spring offset",
        admittance.mass, admittance.damping, admittance.stiffness
    );
    let rows = bedside_release(admittance, offset, 1000.0, duration, 250)?;
    println!(
        "{:>7} {:>12} {:>12} {:>10}",
        "t [s]", "analytic [m]", "device [m]", "err [mm]"
    );
    let mut worst: f64 = 0.0;
    for r in &rows {
        let err_mm = (r.device - r.analytic) * 1000.0;
        worst = worst.max(err_mm.abs());
        println!(
            "{:>7.3} {:>12.5} {:>12.5} {:>10.3}",
            r.time, r.analytic, r.device, err_mm
        );
    }
    println!("largest deviation from the analytic response at these samples: {worst:.3} mm");
    Ok(())
}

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
