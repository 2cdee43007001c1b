//! Reports for the therapist (issue 8): per session, from its recording — the hand paths drawn over
//! the desired paths, the velocity profiles averaged per direction, the indicators per direction;
//! or for an exercise type its measurements — and over a period, from the records — sessions and
//! adherence, each direction's indicators across sessions with whether the change exceeds the
//! minimal detectable change, diagnostics and clinical scales over time.
//!
//! A report is a list of [`page::Block`]s written three ways: a printable PDF (A4 pages drawn at
//! 150 dpi, [`page::render`]), one self-contained HTML file (the same tables as text, the plots as
//! inline PNG images) and CSV. A blinded report hides the study group (ids are pseudonymous
//! everywhere).

pub mod page;

use crate::analysis::session::{COLUMNS, analyze_recording};
use crate::clinic::records::{RecordError, Records};
use crate::recording::reader::Recording;
use base64::Engine as _;
use page::{Block, Plot, Series};
use rehab_games::event::EventKind;
use rehab_games::metrics::hand::HandOptions;
use rehab_games::metrics::mdc::default_mdc;
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Errors writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Drawing failed.
    #[error(transparent)]
    Draw(#[from] page::DrawError),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The records could not be read.
    #[error(transparent)]
    Records(#[from] RecordError),
    /// Nothing to report.
    #[error("{0}")]
    Empty(String),
}

/// A report ready to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Title (first block too).
    pub title: String,
    /// Footer of every printed page.
    pub footer: String,
    /// The content.
    pub blocks: Vec<Block>,
    /// CSV files: (file name, content).
    pub csv: Vec<(String, String)>,
}

/// The eight directions in the clock's order.
const DIRECTIONS: [&str; 8] = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];

fn direction_index(d: &str) -> usize {
    DIRECTIONS.iter().position(|x| *x == d).unwrap_or(0)
}

/// Samples of a normalised velocity profile.
const PROFILE_SAMPLES: usize = 101;
/// Most points of a drawn path.
const PATH_POINTS: usize = 400;

fn decimate<T: Copy>(v: &[T], most: usize) -> Vec<T> {
    if v.len() <= most {
        return v.to_vec();
    }
    let step = v.len() as f64 / most as f64;
    (0..most)
        .filter_map(|i| v.get((i as f64 * step) as usize).copied())
        .chain(v.last().copied())
        .collect()
}

/// A CSV file's text (the `csv` crate quotes what needs quoting).
fn csv_of(header: &[String], rows: &[Vec<String>]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in std::iter::once(header).chain(rows.iter().map(Vec::as_slice)) {
        // Writing into memory cannot fail.
        let _ = w.write_record(row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

fn fmt(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        "–".into()
    }
}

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
            // Hand paths over the desired paths, a top view.
            let mut series = Vec::new();
            let mut labels = Vec::new();
            let mut profiles: BTreeMap<usize, Vec<Vec<f64>>> = BTreeMap::new();
            let mut seen = [false; 8];
            for r in &outward {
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
            // The indicator table.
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
            csv.push(("indicators.csv".to_owned(), csv_of(&head, &rows)));
        }
        Err(why) => {
            blocks.push(Block::Text(format!("Per-reach indicators: {why}.")));
            exercise_blocks(recording, &mut blocks, &mut csv);
        }
    }
    Ok(Report {
        footer: format!("{title}, {date}; rehab {}", env!("CARGO_PKG_VERSION")),
        title,
        blocks,
        csv,
    })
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

/// The indicators of a clock-game recording as the records keep them:
/// `{direction: {indicator: mean}}`.
pub fn session_indicators(recording: &Recording) -> Option<serde_json::Value> {
    let analysis = analyze_recording(recording, &HandOptions::default()).ok()?;
    let map: serde_json::Map<String, serde_json::Value> = analysis
        .directions
        .iter()
        .map(|d| {
            let mut m: serde_json::Map<String, serde_json::Value> = d
                .means
                .iter()
                .map(|(k, v)| (k.clone(), serde_json::json!(v)))
                .collect();
            m.insert("reaches".into(), serde_json::json!(d.reaches));
            m.insert("reached".into(), serde_json::json!(d.reached));
            (d.direction.clone(), serde_json::Value::Object(m))
        })
        .collect();
    Some(serde_json::Value::Object(map))
}

/// The indicators a period report follows across sessions: (key, heading with unit, scale).
const TREND_INDICATORS: [(&str, &str, f64); 4] = [
    ("duration_s", "time to target (s)", 1.0),
    ("path_length_ratio", "path length ratio", 1.0),
    ("speed_metric", "speed metric", 1.0),
    ("peak_speed_m_s", "peak speed (m/s)", 1.0),
];

/// The report over a period from the records. Sessions whose indicators were not stored yet are
/// analysed from their recordings (and stored).
pub fn period_report(
    records: &mut Records,
    pseudonym: &str,
    from: &str,
    to: &str,
    blinded: bool,
) -> Result<Report, ReportError> {
    let patient = records.patient(pseudonym)?;
    // Analyse what was not analysed yet.
    for s in records.sessions(pseudonym, Some(from), Some(to))? {
        if s.indicators.is_none()
            && let Some(file) = &s.recording
            && let Ok(recording) = Recording::read(Path::new(file))
            && let Some(indicators) = session_indicators(&recording)
        {
            records.set_session_indicators(s.id, &indicators)?;
        }
    }
    let sessions = records.sessions(pseudonym, Some(from), Some(to))?;
    let adherence = records.adherence(pseudonym, from, to)?;
    let title = format!("Progress report — patient {pseudonym}");
    let mut blocks = vec![
        Block::Title(title.clone()),
        Block::Text(format!("Period {from} to {to}")),
        Block::Text(format!(
            "Affected side {}; stroke {}; admitted {}{}",
            patient.affected_side,
            patient.stroke_date.as_deref().unwrap_or("–"),
            patient.admission_date.as_deref().unwrap_or("–"),
            match (&patient.study_group, blinded) {
                (Some(g), false) => format!("; study group {g}"),
                _ => String::new(),
            }
        )),
        Block::Heading("Adherence".into()),
        Block::Text(format!(
            "sessions completed: {} of {:.0} planned ({}); started: {}; {:.0} active minutes",
            adherence.completed,
            adherence.planned,
            adherence
                .ratio()
                .map_or("no prescription in the period".into(), |r| format!(
                    "{:.0} %",
                    r * 100.0
                )),
            adherence.started,
            adherence.active_minutes
        )),
    ];
    let mut csv = Vec::new();
    // Sessions.
    let head: Vec<String> = ["date", "game", "status", "active min", "cycles"]
        .map(str::to_owned)
        .to_vec();
    let rows: Vec<Vec<String>> = sessions
        .iter()
        .map(|s| {
            vec![
                s.started.get(..16).unwrap_or(&s.started).replace('T', " "),
                s.game.clone(),
                format!("{:?}", s.status).to_lowercase(),
                fmt(s.active_seconds / 60.0, 1),
                format!("{} of {}", s.cycles_done, s.cycles_planned),
            ]
        })
        .collect();
    blocks.push(Block::Heading("Sessions".into()));
    if rows.is_empty() {
        blocks.push(Block::Text("No sessions in the period.".into()));
    } else {
        blocks.push(Block::Table(head.clone(), rows.clone()));
        csv.push(("sessions.csv".to_owned(), csv_of(&head, &rows)));
    }
    // Indicators across sessions, per direction.
    let analysed: Vec<(usize, &serde_json::Value)> = sessions
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.indicators.as_ref().map(|v| (i + 1, v)))
        .collect();
    if !analysed.is_empty() {
        blocks.push(Block::Heading("Movement indicators across sessions".into()));
        let (key, heading, _) = TREND_INDICATORS[0];
        let series: Vec<Series> = DIRECTIONS
            .iter()
            .enumerate()
            .filter_map(|(d, name)| {
                let points: Vec<(f64, f64)> = analysed
                    .iter()
                    .filter_map(|(n, v)| Some((*n as f64, v.get(*name)?.get(key)?.as_f64()?)))
                    .collect();
                (!points.is_empty()).then(|| Series {
                    label: (*name).to_owned(),
                    points,
                    colour: Some(d),
                    markers: true,
                })
            })
            .collect();
        blocks.push(Block::Plot(Plot {
            title: format!("{heading} per direction"),
            x_label: "session (in the period)".into(),
            y_label: heading.into(),
            series,
            labels: Vec::new(),
            equal_axes: false,
            x_integer: true,
            height: 520,
        }));
        let mut head = vec!["toward".to_owned(), "indicator".to_owned()];
        head.extend(["first", "last", "change", "beyond MDC"].map(str::to_owned));
        let mut rows = Vec::new();
        for name in DIRECTIONS {
            for (key, heading, scale) in TREND_INDICATORS {
                let values: Vec<f64> = analysed
                    .iter()
                    .filter_map(|(_, v)| v.get(name)?.get(key)?.as_f64())
                    .collect();
                let (Some(first), Some(last)) = (values.first(), values.last()) else {
                    continue;
                };
                let change = if *first != 0.0 {
                    format!("{:+.0} %", (last - first) / first * 100.0)
                } else {
                    "–".into()
                };
                // Time to the target is a time metric like the movement duration.
                let mdc_key = if key == "duration_s" {
                    "movement_duration_s"
                } else {
                    key
                };
                let beyond = match default_mdc(mdc_key) {
                    Some(mdc) if values.len() >= 2 => if mdc.exceeded(*first, *last) {
                        "yes"
                    } else {
                        "no"
                    }
                    .to_owned(),
                    Some(_) => "one session".to_owned(),
                    None => "no MDC known".to_owned(),
                };
                rows.push(vec![
                    name.to_owned(),
                    heading.to_owned(),
                    fmt(first * scale, 3),
                    fmt(last * scale, 3),
                    change,
                    beyond,
                ]);
            }
        }
        blocks.push(Block::Table(head.clone(), rows.clone()));
        blocks.push(Block::Text(
            "MDC: the minimal detectable change (Armeo study, 42.6 % for time, path and speed; \
             configurable per lab)."
                .into(),
        ));
        csv.push(("indicator_trends.csv".to_owned(), csv_of(&head, &rows)));
    }
    // The latest recorded session of the period: its hand paths and velocity profiles.
    if let Some((s, recording)) = sessions.iter().rev().find_map(|s| {
        let file = s.recording.as_ref()?;
        Recording::read(Path::new(file)).ok().map(|r| (s, r))
    }) && let Some(file) = &s.recording
        && let Ok(latest) = session_report(&recording, Path::new(file))
    {
        blocks.push(Block::Heading(format!(
            "Latest session ({})",
            s.started.get(..10).unwrap_or(&s.started)
        )));
        blocks.extend(
            latest
                .blocks
                .into_iter()
                .filter(|b| !matches!(b, Block::Title(_)))
                .map(|b| match b {
                    // Its own headings become plain lines under this one.
                    Block::Heading(h) => Block::Text(h),
                    other => other,
                }),
        );
    }
    // Diagnostics.
    let diagnostics: Vec<_> = records
        .diagnostics(pseudonym)?
        .into_iter()
        .filter(|d| d.date.as_str() >= from && d.date.as_str() <= to)
        .collect();
    blocks.push(Block::Heading(
        "Diagnostics: range of motion and maximum force".into(),
    ));
    if diagnostics.is_empty() {
        blocks.push(Block::Text("No diagnostics in the period.".into()));
    } else {
        let head: Vec<String> = ["date", "axis", "range (m)", "force + (N)", "force − (N)"]
            .map(str::to_owned)
            .to_vec();
        let rows: Vec<Vec<String>> = diagnostics
            .iter()
            .map(|d| {
                vec![
                    d.date.clone(),
                    d.axis.clone(),
                    fmt(d.range_of_motion, 3),
                    fmt(d.max_force_positive, 1),
                    fmt(d.max_force_negative, 1),
                ]
            })
            .collect();
        blocks.push(Block::Table(head.clone(), rows.clone()));
        csv.push(("diagnostics.csv".to_owned(), csv_of(&head, &rows)));
        // Range of motion per axis over the measurements.
        let mut axes: Vec<&str> = Vec::new();
        for d in &diagnostics {
            if !axes.contains(&d.axis.as_str()) {
                axes.push(&d.axis);
            }
        }
        let series = axes
            .iter()
            .enumerate()
            .map(|(i, axis)| Series {
                label: format!("axis {axis}"),
                points: diagnostics
                    .iter()
                    .filter(|d| d.axis == *axis)
                    .enumerate()
                    .map(|(k, d)| ((k + 1) as f64, d.range_of_motion))
                    .collect(),
                colour: Some(i),
                markers: true,
            })
            .collect();
        blocks.push(Block::Plot(Plot {
            title: "Active range of motion per measurement".into(),
            x_label: "measurement (in the period)".into(),
            y_label: "range of motion (m)".into(),
            series,
            labels: Vec::new(),
            equal_axes: false,
            x_integer: true,
            height: 420,
        }));
        for (axis, rom, push, pull) in records.diagnostic_progress(pseudonym)? {
            let pct = |p: &crate::clinic::records::Progress| {
                p.change_percent
                    .map_or("–".into(), |c| format!("{c:+.0} %"))
            };
            blocks.push(Block::Text(format!(
                "{axis}: range {} , force + {}, force − {} since the first measurement",
                pct(&rom),
                pct(&push),
                pct(&pull)
            )));
        }
    }
    // Clinical scales.
    let assessments: Vec<_> = records
        .assessments(pseudonym)?
        .into_iter()
        .filter(|a| a.date.as_str() >= from && a.date.as_str() <= to)
        .collect();
    blocks.push(Block::Heading("Clinical scales".into()));
    if assessments.is_empty() {
        blocks.push(Block::Text("No assessments in the period.".into()));
    } else {
        let head: Vec<String> = [
            "date",
            "Fugl-Meyer UE",
            "Motor Power",
            "MSS",
            "FIM",
            "VAS pain",
            "MMSE",
        ]
        .map(str::to_owned)
        .to_vec();
        let opt = |v: Option<String>| v.unwrap_or_else(|| "–".into());
        let rows: Vec<Vec<String>> = assessments
            .iter()
            .map(|a| {
                let s = &a.scales;
                vec![
                    a.date.clone(),
                    opt(s.fugl_meyer.map(|f| f.total.to_string())),
                    opt(s.motor_power.map(|m| m.to_string())),
                    opt(s.mss.map(|m| fmt(m.shoulder_elbow + m.wrist_hand, 1))),
                    opt(s.fim.map(|f| f.total.to_string())),
                    opt(s.vas_pain.map(|v| fmt(v, 0))),
                    opt(s.mmse.map(|m| m.to_string())),
                ]
            })
            .collect();
        blocks.push(Block::Table(head.clone(), rows.clone()));
        csv.push(("scales.csv".to_owned(), csv_of(&head, &rows)));
    }
    Ok(Report {
        footer: format!(
            "{title}, {from} to {to}{}; rehab {}",
            if blinded { " (blinded)" } else { "" },
            env!("CARGO_PKG_VERSION")
        ),
        title,
        blocks,
        csv,
    })
}

impl Report {
    /// The printed pages (RGB, [`page::PAGE_WIDTH`] × [`page::PAGE_HEIGHT`]).
    pub fn pages(&self) -> Result<Vec<image::RgbImage>, ReportError> {
        page::render(&self.blocks, &self.footer)?
            .into_iter()
            .map(|raw| {
                image::RgbImage::from_raw(page::PAGE_WIDTH, page::PAGE_HEIGHT, raw)
                    .ok_or_else(|| ReportError::Empty("a page bitmap of the wrong size".into()))
            })
            .collect()
    }

    /// Writes `report.pdf`, `report.html` and the CSV files into `dir`; returns the files.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| ReportError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let mut written = Vec::new();
        let pages = self.pages()?;
        let pdf = dir.join("report.pdf");
        std::fs::write(&pdf, pdf_of(&pages, &self.title)).map_err(io(&pdf))?;
        written.push(pdf);
        let html = dir.join("report.html");
        std::fs::write(&html, self.html()?).map_err(io(&html))?;
        written.push(html);
        for (name, content) in &self.csv {
            let path = dir.join(name);
            std::fs::write(&path, content).map_err(io(&path))?;
            written.push(path);
        }
        Ok(written)
    }

    /// The report as one HTML file (plots inline as PNG).
    pub fn html(&self) -> Result<String, ReportError> {
        let esc = |s: &str| {
            s.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
                .replace('"', "&quot;")
        };
        let mut out = String::new();
        out.push_str(&format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n\
             <style>body{{font-family:Ubuntu,Arial,sans-serif;max-width:60em;margin:2em auto;color:#111}}\
             table{{border-collapse:collapse;margin:0.5em 0}}th,td{{border-bottom:1px solid #ccc;\
             padding:0.25em 0.8em;text-align:left}}th{{background:#eef0f3}}img{{max-width:100%}}\
             h2{{border-bottom:1px solid #aaa;margin-top:1.5em}}\
             @media print{{body{{margin:0}}h2{{break-after:avoid}}img,table{{break-inside:avoid}}}}\
             </style></head><body>\n",
            esc(&self.title)
        ));
        for b in &self.blocks {
            match b {
                Block::Title(t) => out.push_str(&format!("<h1>{}</h1>\n", esc(t))),
                Block::Heading(t) => out.push_str(&format!("<h2>{}</h2>\n", esc(t))),
                Block::Text(t) => out.push_str(&format!("<p>{}</p>\n", esc(t))),
                Block::Table(head, rows) => {
                    out.push_str("<table><tr>");
                    for h in head {
                        out.push_str(&format!("<th>{}</th>", esc(h)));
                    }
                    out.push_str("</tr>\n");
                    for r in rows {
                        out.push_str("<tr>");
                        for c in r {
                            out.push_str(&format!("<td>{}</td>", esc(c)));
                        }
                        out.push_str("</tr>\n");
                    }
                    out.push_str("</table>\n");
                }
                Block::Plot(p) => {
                    let width = 1060;
                    let raw = page::render_plot(p, width)?;
                    let mut png = Vec::new();
                    let image =
                        image::RgbImage::from_raw(width, p.height, raw).ok_or_else(|| {
                            ReportError::Empty("a plot bitmap of the wrong size".into())
                        })?;
                    image::DynamicImage::ImageRgb8(image)
                        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                        .map_err(|e| ReportError::Draw(page::DrawError(e.to_string())))?;
                    out.push_str(&format!(
                        "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"></figure>\n",
                        esc(&p.title),
                        base64::engine::general_purpose::STANDARD.encode(&png)
                    ));
                }
            }
        }
        out.push_str(&format!(
            "<footer><p><small>{}</small></p></footer>\n</body></html>\n",
            esc(&self.footer)
        ));
        Ok(out)
    }
}

/// A PDF with one A4 page per bitmap (deflated RGB images).
fn pdf_of(pages: &[image::RgbImage], title: &str) -> Vec<u8> {
    use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref, TextStr};
    let mut pdf = Pdf::new();
    let catalog = Ref::new(1);
    let tree = Ref::new(2);
    let info = Ref::new(3);
    let ids = |i: usize| {
        let base = 4 + 3 * i as i32;
        (Ref::new(base), Ref::new(base + 1), Ref::new(base + 2))
    };
    pdf.catalog(catalog).pages(tree);
    pdf.document_info(info)
        .title(TextStr(title))
        .producer(TextStr("rehab"));
    pdf.pages(tree)
        .kids((0..pages.len()).map(|i| ids(i).0))
        .count(pages.len() as i32);
    let a4 = Rect::new(0.0, 0.0, 595.28, 841.89);
    for (i, image) in pages.iter().enumerate() {
        let (page_id, image_id, content_id) = ids(i);
        let name = Name(b"Im1");
        let mut page = pdf.page(page_id);
        page.media_box(a4).parent(tree).contents(content_id);
        page.resources().x_objects().pair(name, image_id);
        page.finish();
        let mut encoder =
            flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        // Writing into a Vec cannot fail.
        let _ = encoder.write_all(image.as_raw());
        let data = encoder.finish().unwrap_or_default();
        let mut xobject = pdf.image_xobject(image_id, &data);
        xobject.filter(Filter::FlateDecode);
        xobject.width(image.width() as i32);
        xobject.height(image.height() as i32);
        xobject.color_space().device_rgb();
        xobject.bits_per_component(8);
        xobject.finish();
        let mut content = Content::new();
        content.save_state();
        content.transform([a4.x2, 0.0, 0.0, a4.y2, 0.0, 0.0]);
        content.x_object(name);
        content.restore_state();
        pdf.stream(content_id, &content.finish());
    }
    pdf.finish()
}
