//! The session report: from one recording, the hand paths over the desired paths, the speed
//! profiles averaged per direction and the indicators per direction (a clock session); for an
//! exercise type, the hand path, the force over time and its measurements.

use super::*;
use crate::analysis::session::{ReachAnalysis, SessionAnalysis};

/// The per-session report of a recording.
pub fn session_report(recording: &Recording, source: &Path) -> Result<Report, ReportError> {
    let header = recording.header.clone().unwrap_or_default();
    let first = recording.states.first().map_or(0, |s| s.0);
    let last = recording.states.last().map_or(0, |s| s.0);
    let duration = last.saturating_sub(first) as f64 * 1e-9;
    if recording.states.is_empty() {
        return Err(ReportError::Empty(format!(
            "{}: no device states recorded",
            source.display()
        )));
    }
    let date = header
        .start_time
        .get(..10)
        .unwrap_or("unknown date")
        .to_owned();
    let title = format!("Session report — patient {}", header.patient_id);
    let mut blocks = vec![
        Block::Title(title.clone()),
        Block::Text(format!(
            "{date}, {} game on the {} device, {:.0} s ({:.1} min); {} arm",
            header.game,
            header.profile,
            duration,
            duration / 60.0,
            header.side
        )),
    ];
    if let Some(cut) = recording.incomplete() {
        blocks.push(Block::Text(format!("The recording was cut: {cut}")));
    }
    let mut csv = Vec::new();
    match analyze_recording(recording, &HandOptions::default()) {
        Ok(analysis) => {
            reach_blocks(recording, &analysis, &mut blocks, &mut csv);
        }
        Err(why) => {
            blocks.push(Block::Text(format!("Per-reach indicators: {why}.")));
            exercise_blocks(recording, &mut blocks, &mut csv);
        }
    }
    match crate::analysis::emg::analyze_emg(recording) {
        Some(Ok(emg)) => emg_blocks(&emg, &mut blocks, &mut csv),
        Some(Err(why)) => blocks.push(Block::Text(format!("Muscle activity (EMG): {why}."))),
        None => {}
    }
    if let Some(joints) = crate::analysis::joints::analyze_joints(recording) {
        joint_blocks(&joints, &mut blocks, &mut csv);
    }
    Ok(Report {
        footer: format!("{title}, {date}; rehab {}", env!("CARGO_PKG_VERSION")),
        title,
        blocks,
        csv,
    })
}

/// A clock session's reaches: the hand paths over the desired paths, the speed profiles averaged
/// per direction, the indicators per direction.
fn reach_blocks(
    recording: &Recording,
    analysis: &SessionAnalysis,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let outward: Vec<_> = analysis
        .reaches
        .iter()
        .filter(|r| r.direction != "centre")
        .collect();
    blocks.push(Block::Text(format!(
        "{} outward reaches, {} reached the target",
        outward.len(),
        outward.iter().filter(|r| r.reached).count()
    )));
    let (mut series, labels, profiles) = paths_and_profiles(recording, &outward);
    if let Some(first) = series.iter_mut().find(|s| s.colour.is_none()) {
        first.label = "desired path".into();
    }
    blocks.push(Block::Heading("Hand paths (top view)".into()));
    blocks.push(Block::Plot(Plot {
        title: "Hand paths over the desired paths".into(),
        x_label: "x (m), + to the patient's right".into(),
        y_label: "y (m), + forward".into(),
        series,
        labels,
        equal_axes: true,
        x_integer: false,
        height: 700,
    }));
    let velocity: Vec<Series> = profiles
        .iter()
        .map(|(d, ps)| Series {
            label: format!("{} (n = {})", DIRECTIONS[*d % 8], ps.len()),
            points: (0..PROFILE_SAMPLES)
                .map(|k| {
                    let mean = ps.iter().map(|p| p[k]).sum::<f64>() / ps.len() as f64;
                    (k as f64 / (PROFILE_SAMPLES - 1) as f64, mean)
                })
                .collect(),
            colour: Some(*d),
            markers: false,
        })
        .collect();
    blocks.push(Block::Heading(
        "Velocity profiles, averaged per direction".into(),
    ));
    blocks.push(Block::Plot(Plot {
        title: "Hand speed over the reach (from target shown to reached)".into(),
        x_label: "normalised time (0 = target shown, 1 = reached)".into(),
        y_label: "speed (m/s)".into(),
        series: velocity,
        labels: Vec::new(),
        equal_axes: false,
        x_integer: false,
        height: 520,
    }));
    let (head, rows) = indicator_table(analysis, blocks);
    csv.push(("indicators.csv".to_owned(), csv_of(&head, &rows)));
}

/// Each outward reach's path (a series per reach, the desired path once per direction, its label)
/// and its speed profile resampled to [`PROFILE_SAMPLES`], per direction.
#[allow(clippy::type_complexity)] // The three things a plot of paths and one of profiles need.
fn paths_and_profiles(
    recording: &Recording,
    outward: &[&ReachAnalysis],
) -> (
    Vec<Series>,
    Vec<(String, (f64, f64))>,
    BTreeMap<usize, Vec<Vec<f64>>>,
) {
    let mut series = Vec::new();
    let mut labels = Vec::new();
    let mut profiles: BTreeMap<usize, Vec<Vec<f64>>> = BTreeMap::new();
    let mut seen = [false; 8];
    for r in outward {
        let d = direction_index(&r.direction);
        let from = recording.states.partition_point(|s| s.0 < r.from_ns);
        let to = recording.states.partition_point(|s| s.0 <= r.to_ns);
        let window = recording.states.get(from..to).unwrap_or(&[]);
        let path: Vec<(f64, f64)> = window
            .iter()
            .map(|(_, s)| (s.position[0], s.position[1]))
            .collect();
        series.push(Series {
            label: if seen[d] {
                String::new()
            } else {
                r.direction.clone()
            },
            points: decimate(&path, PATH_POINTS),
            colour: Some(d),
            markers: false,
        });
        if !seen[d] {
            seen[d] = true;
            series.push(Series {
                label: String::new(),
                points: vec![(r.start[0], r.start[1]), (r.target[0], r.target[1])],
                colour: None,
                markers: false,
            });
            // The label beyond the target, away from the centre.
            let (dx, dy) = (r.target[0] - r.start[0], r.target[1] - r.start[1]);
            labels.push((
                r.direction.clone(),
                (
                    r.target[0] + 0.18 * dx - 0.006,
                    r.target[1] + 0.18 * dy + 0.006,
                ),
            ));
        }
        if window.len() >= 2 {
            let speeds: Vec<f64> = window
                .iter()
                .map(|(_, s)| s.velocity[0].hypot(s.velocity[1]))
                .collect();
            let n = speeds.len() - 1;
            let profile = (0..PROFILE_SAMPLES)
                .map(|k| {
                    let x = k as f64 / (PROFILE_SAMPLES - 1) as f64 * n as f64;
                    let (i, f) = (x.floor() as usize, x - x.floor());
                    let a = speeds.get(i).copied().unwrap_or(0.0);
                    let b = speeds.get(i + 1).copied().unwrap_or(a);
                    a + f * (b - a)
                })
                .collect();
            profiles.entry(d).or_default().push(profile);
        }
    }
    (series, labels, profiles)
}

/// The indicator table (its heading pushed into `blocks`): per direction, the reaches and the
/// means of the outward reaches.
fn indicator_table(
    analysis: &SessionAnalysis,
    blocks: &mut Vec<Block>,
) -> (Vec<String>, Vec<Vec<String>>) {
    let mut head = vec!["toward".to_owned(), "reached".to_owned()];
    head.extend(COLUMNS.iter().map(|c| c.1.to_owned()));
    let rows: Vec<Vec<String>> = analysis
        .directions
        .iter()
        .map(|d| {
            let mut row = vec![
                d.direction.clone(),
                format!("{} of {}", d.reached, d.reaches),
            ];
            row.extend(COLUMNS.iter().map(|(key, _, scale)| {
                d.means.get(*key).map_or("–".into(), |v| fmt(v * scale, 3))
            }));
            row
        })
        .collect();
    blocks.push(Block::Heading(
        "Indicators per direction (means of the outward reaches)".into(),
    ));
    blocks.push(Block::Table(head.clone(), rows.clone()));
    blocks.push(Block::Text(
        "time: target shown to reached, s; aim: aiming angle, °; NMD: normalised mean deviation; \
         speed m.: mean/peak speed; peaks: speed peaks; path ratio: actual/straight length"
            .into(),
    ));
    (head, rows)
}

/// Blocks for an exercise type or a game without reaches: the hand path, the interaction force
/// over time, and the measurements the exercise made.
fn exercise_blocks(
    recording: &Recording,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let t0 = recording.states.first().map_or(0, |s| s.0);
    let path: Vec<(f64, f64)> = recording
        .states
        .iter()
        .map(|(_, s)| (s.position[0], s.position[1]))
        .collect();
    blocks.push(Block::Heading("Hand path (top view)".into()));
    blocks.push(Block::Plot(Plot {
        title: "Hand path over the session".into(),
        x_label: "x (m), + to the patient's right".into(),
        y_label: "y (m), + forward".into(),
        series: vec![Series {
            label: "hand".into(),
            points: decimate(&path, 2 * PATH_POINTS),
            colour: Some(0),
            markers: false,
        }],
        labels: Vec::new(),
        equal_axes: true,
        x_integer: false,
        height: 620,
    }));
    let force: Vec<(f64, f64)> = recording
        .states
        .iter()
        .map(|(t, s)| {
            let f = &s.measured_force;
            (
                t.saturating_sub(t0) as f64 * 1e-9,
                (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
            )
        })
        .collect();
    blocks.push(Block::Heading("Interaction force".into()));
    blocks.push(Block::Plot(Plot {
        title: "Force the patient applied to the handle".into(),
        x_label: "time (s)".into(),
        y_label: "force (N)".into(),
        series: vec![Series {
            label: "|force|".into(),
            points: decimate(&force, 2 * PATH_POINTS),
            colour: Some(3),
            markers: false,
        }],
        labels: Vec::new(),
        equal_axes: false,
        x_integer: false,
        height: 440,
    }));
    measurement_table(recording, blocks, csv);
}

/// The exercise's measurements (its `Measurement` events): count, mean, range, first and last.
fn measurement_table(
    recording: &Recording,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let mut measured: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for (_, e) in &recording.events {
        if let EventKind::Measurement { what, value, unit } = &e.kind {
            measured
                .entry((what.clone(), unit.clone()))
                .or_default()
                .push(*value);
        }
    }
    if measured.is_empty() {
        return;
    }
    let head: Vec<String> = [
        "measure", "unit", "count", "mean", "min", "max", "first", "last",
    ]
    .map(str::to_owned)
    .to_vec();
    let rows: Vec<Vec<String>> = measured
        .iter()
        .map(|((what, unit), v)| {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let min = v.iter().copied().fold(f64::INFINITY, f64::min);
            let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            vec![
                what.replace('_', " "),
                unit.clone(),
                v.len().to_string(),
                fmt(mean, 3),
                fmt(min, 3),
                fmt(max, 3),
                fmt(v.first().copied().unwrap_or(f64::NAN), 3),
                fmt(v.last().copied().unwrap_or(f64::NAN), 3),
            ]
        })
        .collect();
    blocks.push(Block::Heading("Measurements of the exercise".into()));
    blocks.push(Block::Table(head.clone(), rows.clone()));
    csv.push(("measurements.csv".to_owned(), csv_of(&head, &rows)));
}

/// The session's muscle activity: per channel its activation, median frequency and fatigue
/// index, and the co-contraction of each opposing pair (004 ch. 6).
fn emg_blocks(
    emg: &crate::analysis::emg::EmgAnalysis,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let head: Vec<String> = [
        "muscle",
        "RMS µV",
        "normalised to",
        "mean activation",
        "peak activation",
        "active s",
        "median frequency Hz",
        "fatigue index Hz/s",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let opt = |v: Option<f64>, d: usize| v.map_or("–".to_owned(), |v| fmt(v, d));
    let rows: Vec<Vec<String>> = emg
        .channels
        .iter()
        .map(|c| {
            vec![
                format!("{} ({})", c.name, c.muscle),
                fmt(c.rms_volts * 1e6, 1),
                if c.normalisation == "mvc" {
                    format!("MVC {} µV", fmt(c.normalised_to_volts * 1e6, 0))
                } else {
                    "session peak".to_owned()
                },
                fmt(c.mean_activation, 3),
                fmt(c.peak_activation, 3),
                c.active_windows.to_string(),
                opt(c.median_frequency_hz, 1),
                opt(c.fatigue_index_hz_per_s, 3),
            ]
        })
        .collect();
    blocks.push(Block::Heading("Muscle activity (surface EMG)".into()));
    blocks.push(Block::Table(head.clone(), rows.clone()));
    let pairs: Vec<String> = emg
        .co_contraction
        .iter()
        .map(|p| format!("{} / {}: {}", p.agonist, p.antagonist, fmt(p.index, 3)))
        .collect();
    blocks.push(Block::Text(format!(
        "{:.0} s at {} Hz; {} scans missing. Activation: the envelope (rectified, 10 Hz \
         low-pass) over the muscle's MVC where it was measured, else over the session's peak. \
         Median frequency and fatigue index over the 1 s windows with a mean activation of at \
         least {}. Co-contraction index: {}.",
        emg.duration_s,
        emg.rate_hz,
        emg.missing_scans + emg.device_lost_scans,
        crate::analysis::emg::ACTIVE_FRACTION,
        if pairs.is_empty() {
            "no opposing pair".to_owned()
        } else {
            pairs.join("; ")
        }
    )));
    csv.push(("emg.csv".to_owned(), csv_of(&head, &rows)));
}

/// The reconstructed arm's joint-space indicators: each joint's range against its anatomical
/// range, 004's coordination pairs, the mean manipulability.
fn joint_blocks(
    joints: &crate::analysis::joints::JointAnalysis,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let head: Vec<String> = ["joint", "from °", "to °", "range of motion"]
        .map(str::to_owned)
        .to_vec();
    let rows: Vec<Vec<String>> = joints
        .ranges
        .iter()
        .map(|r| {
            vec![
                r.joint.replace('_', " "),
                fmt(r.min.to_degrees(), 1),
                fmt(r.max.to_degrees(), 1),
                format!("{:.0} % of its anatomical range", r.rom * 100.0),
            ]
        })
        .collect();
    blocks.push(Block::Heading("The arm's joints".into()));
    blocks.push(Block::Table(head.clone(), rows.clone()));
    let pairs: Vec<String> = joints
        .coordination
        .iter()
        .map(|p| {
            let c = p
                .coordination
                .map_or("a joint does not move".to_owned(), |c| fmt(c, 2));
            format!(
                "{} / {}: {c}",
                p.first.replace('_', " "),
                p.second.replace('_', " ")
            )
        })
        .collect();
    blocks.push(Block::Text(format!(
        "The arm reconstructed from the hand{} ({} samples; 004 ch. 4). Inter-joint coordination \
         (Pearson's r of the angles): {}. Mean manipulability of the hand: w1 {} m³, w2 {} (0 \
         isotropic, 1 singular). Anatomical ranges: AAOS norms.",
        if joints.measured_swivel {
            " and the upper-arm accelerometer"
        } else {
            " (no accelerometer: the elbow estimated, angles approximate)"
        },
        joints.samples,
        pairs.join("; "),
        fmt(joints.manipulability_w1, 5),
        fmt(joints.manipulability_w2, 2),
    )));
    csv.push(("joints.csv".to_owned(), csv_of(&head, &rows)));
}
