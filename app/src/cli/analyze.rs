//! `rehab analyze`: the movement indicators of every reach of a recorded session, or of one reach
//! in a CSV file.

use crate::analysis::reach::{AnalysisInput, analyze, parse_point, rows};
use rehab_games::metrics::hand::HandOptions;
use rehab_games::metrics::segmentation::SegmentationRule;
use std::path::{Path, PathBuf};

/// Movement indicators: of every reach of a recorded session (`rehab analyze FILE.mcap`),
/// with their means per direction, or of one reach in a CSV file (`--csv … --start …
/// --target …`).
#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// A session recording (.mcap).
    #[arg(conflicts_with_all = ["csv", "start", "target"], required_unless_present = "csv")]
    pub recording: Option<PathBuf>,
    /// CSV with a header t,x,y[,z][,fx,fy[,fz]] (SI units, t in s).
    #[arg(long, requires_all = ["start", "target"])]
    pub csv: Option<PathBuf>,
    /// Start point X,Y[,Z], m.
    #[arg(long)]
    pub start: Option<String>,
    /// Target point X,Y[,Z], m.
    #[arg(long)]
    pub target: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Segmentation: `peak10` (10 % of peak speed) or `inmotion` (5 cm onset, 5 % × 15 samples offset).
    #[arg(long, default_value = "peak10")]
    pub segmentation: String,
    /// Distance to the target that counts as reached, m.
    #[arg(long, default_value_t = 0.01)]
    pub success_tolerance: f64,
}

/// Prints the indicators.
pub fn run(args: AnalyzeArgs) -> anyhow::Result<()> {
    let AnalyzeArgs {
        recording,
        csv,
        start,
        target,
        json,
        segmentation,
        success_tolerance,
    } = args;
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
    if let Some(file) = recording {
        return analyze_session(&file, &options, json);
    }
    let (Some(csv), Some(start), Some(target)) = (csv, start, target) else {
        anyhow::bail!("give a recording (.mcap), or --csv with --start and --target");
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

fn analyze_session(file: &Path, options: &HandOptions, json: bool) -> anyhow::Result<()> {
    let recording = crate::recording::reader::Recording::read(file)?;
    if let Some(cut) = recording.incomplete() {
        eprintln!(
            "warning: {}: {cut}; analysing everything before the cut",
            file.display()
        );
    }
    // The movement indicators (reaching games) and the EMG's (any session that recorded it).
    let movement = crate::analysis::session::analyze_recording(&recording, options);
    let emg = crate::analysis::emg::analyze_emg(&recording)
        .map(|r| r.map_err(|e| anyhow::anyhow!("{}: EMG: {e}", file.display())))
        .transpose()?;
    let joints = crate::analysis::joints::analyze_joints(&recording);
    let movement = match (movement, emg.is_some() || joints.is_some()) {
        (Ok(m), _) => Some(m),
        (Err(e), false) => anyhow::bail!("{}: {e}", file.display()),
        (Err(e), true) => {
            eprintln!("{}: movement indicators: {e}", file.display());
            None
        }
    };
    if json {
        let mut v = match &movement {
            Some(m) => serde_json::to_value(m)?,
            None => {
                serde_json::json!({ "game": recording.header.as_ref().map(|h| h.game.clone()) })
            }
        };
        if let (Some(obj), Some(e)) = (v.as_object_mut(), &emg) {
            obj.insert("emg".into(), serde_json::to_value(e)?);
        }
        if let (Some(obj), Some(j)) = (v.as_object_mut(), &joints) {
            obj.insert("joints".into(), serde_json::to_value(j)?);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        if let Some(m) = &movement {
            print!("{m}");
        }
        if let Some(e) = &emg {
            print!("\n{e}");
        }
        if let Some(j) = &joints {
            print!("\n{j}");
        }
    }
    Ok(())
}
