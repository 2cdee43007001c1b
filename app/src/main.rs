//! `rehab`: the rehabilitation app.

use clap::{Parser, Subcommand};
use rehab_app::analysis::{AnalysisInput, analyze, parse_point, rows};
use rehab_games::metrics::hand::HandOptions;
use rehab_games::metrics::segmentation::SegmentationRule;
use rehab_physics::AdmittanceParams;
use std::path::PathBuf;

/// Open-source rehabilitation frontend. The bedside view and therapist console arrive with the
/// native-app issue; without a subcommand this runs the simulated bedside robot's admittance check.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Spring offset the simulated robot is released from, m (−0.4 to 0.4).
    #[arg(long, default_value_t = 0.2)]
    offset: f64,
    /// Simulated seconds.
    #[arg(long, default_value_t = 3.0)]
    duration: f64,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Movement indicators of one recorded reach.
    Analyze {
        /// CSV with a header t,x,y[,z][,fx,fy[,fz]] (SI units, t in s).
        #[arg(long)]
        csv: PathBuf,
        /// Start point X,Y[,Z], m.
        #[arg(long)]
        start: String,
        /// Target point X,Y[,Z], m.
        #[arg(long)]
        target: String,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Segmentation: `peak10` (10 % of peak speed) or `inmotion` (5 cm onset, 5 % × 15 samples offset).
        #[arg(long, default_value = "peak10")]
        segmentation: String,
        /// Distance to the target that counts as reached, m.
        #[arg(long, default_value_t = 0.01)]
        success_tolerance: f64,
    },
}

fn release_check(offset: f64, duration: f64) -> anyhow::Result<()> {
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
    let rows = rehab_app::bedside_release(admittance, offset, 1000.0, duration, 250)?;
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

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    match args.command {
        None => release_check(args.offset, args.duration),
        Some(Command::Analyze {
            csv,
            start,
            target,
            json,
            segmentation,
            success_tolerance,
        }) => {
            let rule = match segmentation.as_str() {
                "peak10" => SegmentationRule::default(),
                "inmotion" => SegmentationRule::inmotion(),
                other => anyhow::bail!("--segmentation {other:?}: expected peak10 or inmotion"),
            };
            if !(success_tolerance.is_finite() && success_tolerance > 0.0) {
                anyhow::bail!("--success-tolerance {success_tolerance} m must be positive");
            }
            let options = HandOptions {
                rule,
                success_tolerance,
                ..HandOptions::default()
            };
            let indicators = analyze(
                &AnalysisInput::Csv(csv),
                parse_point(&start, "start")?,
                parse_point(&target, "target")?,
                &options,
            )?;
            if json {
                println!("{}", serde_json::to_string_pretty(&indicators)?);
            } else {
                for (name, value) in rows(&indicators) {
                    println!("{name:<32} {value}");
                }
            }
            Ok(())
        }
    }
}
