//! `rehab`: the rehabilitation app.

use clap::Parser;
use rehab_physics::AdmittanceParams;

/// Open-source rehabilitation frontend. The bedside view and therapist console arrive with the
/// native-app issue; today this runs the simulated bedside robot's admittance check.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Spring offset the simulated robot is released from, m (−0.4 to 0.4).
    #[arg(long, default_value_t = 0.2)]
    offset: f64,
    /// Simulated seconds.
    #[arg(long, default_value_t = 3.0)]
    duration: f64,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    if !(args.offset.is_finite() && args.offset.abs() <= 0.4) {
        anyhow::bail!(
            "--offset {} m is out of range: expected −0.4 to 0.4 m (the bedside robot's travel)",
            args.offset
        );
    }
    if !(args.duration.is_finite() && (0.0..=60.0).contains(&args.duration)) {
        anyhow::bail!(
            "--duration {} s is out of range: expected 0 to 60 s",
            args.duration
        );
    }
    let admittance = AdmittanceParams::default();
    println!(
        "rehab {}: simulated bedside robot (1 DOF) under admittance + PD at 1 kHz",
        env!("CARGO_PKG_VERSION")
    );
    println!(
        "admittance M = {} kg, B = {} N·s/m, K = {} N/m; released from a {} m spring offset",
        admittance.mass, admittance.damping, admittance.stiffness, args.offset
    );
    let rows = rehab_app::bedside_release(admittance, args.offset, 1000.0, args.duration, 250)?;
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
