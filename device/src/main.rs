//! `rehab-device`: the process that owns a rehabilitation robot.
//!
//! Today it runs the simulated bedside 1-DOF robot under admittance control with its outer PD
//! loop on a fixed step and prints the trajectory as CSV; the device-process issue adds the
//! real-time loop, the zenoh protocol, the safety layer and the other robots.

use anyhow::Context as _;
use clap::Parser;
use rehab_device::sim::{AdmittanceRig, LinearAxisParams};
use rehab_physics::{AdmittanceParams, PositionPd};
use std::io::Write as _;

/// Simulated bedside robot under admittance control; prints `t,x_model,x_device,force` CSV.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Control rate, Hz (10–20000).
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Simulated duration, s (0–3600).
    #[arg(long, default_value_t = 3.0)]
    duration: f64,
    /// Spring reference the model is released toward, m.
    #[arg(long, default_value_t = 0.2)]
    reference: f64,
    /// Admittance mass, kg.
    #[arg(long, default_value_t = AdmittanceParams::default().mass)]
    mass: f64,
    /// Admittance damping, N·s/m.
    #[arg(long, default_value_t = AdmittanceParams::default().damping)]
    damping: f64,
    /// Admittance stiffness, N/m.
    #[arg(long, default_value_t = AdmittanceParams::default().stiffness)]
    stiffness: f64,
    /// Print every n-th control tick.
    #[arg(long, default_value_t = 10)]
    every: u32,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    if !(args.rate.is_finite() && (10.0..=20_000.0).contains(&args.rate)) {
        anyhow::bail!(
            "--rate {} Hz is out of range: expected 10 to 20000 Hz",
            args.rate
        );
    }
    if !(args.duration.is_finite() && (0.0..=3600.0).contains(&args.duration)) {
        anyhow::bail!(
            "--duration {} s is out of range: expected 0 to 3600 s",
            args.duration
        );
    }
    let dt = 1.0 / args.rate;
    let admittance = AdmittanceParams {
        mass: args.mass,
        damping: args.damping,
        stiffness: args.stiffness,
        ..AdmittanceParams::default()
    };
    let mut rig = AdmittanceRig::new(
        admittance,
        PositionPd::default(),
        LinearAxisParams::default(),
        dt,
    )
    .context("building the simulated bedside robot")?;
    // Whole ticks in the duration; the range check above keeps this well inside u64.
    let ticks = (args.duration * args.rate).round() as u64;
    let every = u64::from(args.every.max(1));
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "t_s,x_model_m,x_device_m,motor_force_n")?;
    for tick in 0..=ticks {
        let s = rig.tick(0.0, args.reference);
        if tick % every == 0 {
            writeln!(
                out,
                "{:.4},{:.6},{:.6},{:.3}",
                tick as f64 * dt,
                s.model.position,
                s.device_position,
                s.motor_force
            )?;
        }
    }
    out.flush()?;
    Ok(())
}
