//! The session report: from one recording, the hand paths over the desired paths, the speed
//! profiles averaged per direction and the indicators per direction (a clock session); for an
//! exercise type, the hand path, the force over time and its measurements.

use super::*;
use crate::analysis::session::{ReachAnalysis, SessionAnalysis};

/// The per-session report of a recording, in `language`.
pub fn session_report(
    recording: &Recording,
    source: &Path,
    language: Language,
) -> Result<Report, ReportError> {
    let l = language;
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
        .map_or_else(|| word(l, "report-unknown-date"), |d| l.date(d));
    let title = say(
        l,
        Phrase::new("report-session-title").words("patient", &header.patient_id),
    );
    let summary = with_side(Phrase::new("report-session-summary"), &header.side)
        .words("date", &date)
        .words("game", &header.game)
        .words("profile", &header.profile)
        .number("seconds", duration, 0)
        .number("minutes", duration / 60.0, 1);
    let mut blocks = vec![Block::Title(title.clone()), Block::Text(say(l, summary))];
    if let Some(cut) = recording.incomplete() {
        blocks.push(Block::Text(say(
            l,
            Phrase::new("report-cut").words("why", cut),
        )));
    }
    let mut csv = Vec::new();
    match analyze_recording(recording, &HandOptions::default()) {
        Ok(analysis) => {
            reach_blocks(recording, &analysis, l, &mut blocks, &mut csv);
        }
        Err(why) => {
            let why = why.to_string();
            blocks.push(Block::Text(say(
                l,
                Phrase::new("report-no-reaches").words("why", why),
            )));
            exercise_blocks(recording, l, &mut blocks, &mut csv);
        }
    }
    match crate::analysis::emg::analyze_emg(recording) {
        Some(Ok(emg)) => emg_blocks(&emg, l, &mut blocks, &mut csv),
        Some(Err(why)) => blocks.push(Block::Text(say(
            l,
            Phrase::new("report-emg-failed").words("why", why.to_string()),
        ))),
        None => {}
    }
    if let Some(joints) = crate::analysis::joints::analyze_joints(recording) {
        joint_blocks(&joints, l, &mut blocks, &mut csv);
    }
    let footer = Phrase::new("report-session-footer")
        .words("title", &title)
        .words("date", &date)
        .words("version", env!("CARGO_PKG_VERSION"));
    Ok(Report {
        footer: say(l, footer),
        title,
        blocks,
        csv,
        language,
    })
}

/// A clock session's reaches: the hand paths over the desired paths, the speed profiles averaged
/// per direction, the indicators per direction.
fn reach_blocks(
    recording: &Recording,
    analysis: &SessionAnalysis,
    l: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let outward: Vec<_> = analysis
        .reaches
        .iter()
        .filter(|r| r.direction != "centre")
        .collect();
    blocks.push(Block::Text(say(
        l,
        Phrase::new("report-reaches")
            .count("outward", outward.len())
            .count("reached", outward.iter().filter(|r| r.reached).count()),
    )));
    let (mut series, labels, profiles) = paths_and_profiles(recording, &outward, l);
    if let Some(first) = series.iter_mut().find(|s| s.colour.is_none()) {
        first.label = word(l, "report-desired-path");
    }
    blocks.push(Block::Heading(word(l, "report-hand-paths")));
    blocks.push(Block::Plot(Plot {
        title: word(l, "report-hand-paths-title"),
        x_label: word(l, "report-x-right"),
        y_label: word(l, "report-y-forward"),
        series,
        labels,
        equal_axes: true,
        x_integer: false,
        height: 700,
    }));
    let velocity: Vec<Series> = profiles
        .iter()
        .map(|(d, ps)| Series {
            label: say(
                l,
                Phrase::new("report-direction-count")
                    .words("direction", direction_name(l, DIRECTIONS[*d % 8]))
                    .count("n", ps.len()),
            ),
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
    blocks.push(Block::Heading(word(l, "report-velocity-heading")));
    blocks.push(Block::Plot(Plot {
        title: word(l, "report-velocity-title"),
        x_label: word(l, "report-normalised-time"),
        y_label: word(l, "report-speed-axis"),
        series: velocity,
        labels: Vec::new(),
        equal_axes: false,
        x_integer: false,
        height: 520,
    }));
    blocks.push(Block::Heading(word(l, "report-indicators-heading")));
    let (head, rows) = indicator_table(analysis, l);
    blocks.push(Block::Table(head, rows));
    blocks.push(Block::Text(word(l, "report-indicators-legend")));
    let (head, rows) = indicator_table(analysis, Language::English);
    csv.push(("indicators.csv".to_owned(), csv_of(&head, &rows)));
}

/// Each outward reach's path (a series per reach, the desired path once per direction, its label)
/// and its speed profile resampled to [`PROFILE_SAMPLES`], per direction.
#[allow(clippy::type_complexity)] // The three things a plot of paths and one of profiles need.
fn paths_and_profiles(
    recording: &Recording,
    outward: &[&ReachAnalysis],
    l: Language,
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
                direction_name(l, &r.direction)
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
                direction_name(l, &r.direction),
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

/// The indicator table in `l`: per direction, the reaches and the means of the outward reaches.
fn indicator_table(analysis: &SessionAnalysis, l: Language) -> (Vec<String>, Vec<Vec<String>>) {
    let mut head = heads(l, &["report-toward", "report-reached"]);
    head.extend(heads(l, &COLUMN_HEADS));
    let rows: Vec<Vec<String>> = analysis
        .directions
        .iter()
        .map(|d| {
            let mut row = vec![
                direction_name(l, &d.direction),
                say(
                    l,
                    Phrase::new("report-of")
                        .count("done", d.reached)
                        .count("total", d.reaches),
                ),
            ];
            row.extend(COLUMNS.iter().map(|(key, _, scale)| {
                d.means
                    .get(*key)
                    .map_or("–".into(), |v| fmt(l, v * scale, 3))
            }));
            row
        })
        .collect();
    (head, rows)
}

/// Blocks for an exercise type or a game without reaches: the hand path, the interaction force
/// over time, and the measurements the exercise made.
fn exercise_blocks(
    recording: &Recording,
    l: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let t0 = recording.states.first().map_or(0, |s| s.0);
    let path: Vec<(f64, f64)> = recording
        .states
        .iter()
        .map(|(_, s)| (s.position[0], s.position[1]))
        .collect();
    blocks.push(Block::Heading(word(l, "report-hand-path")));
    blocks.push(Block::Plot(Plot {
        title: word(l, "report-hand-path-title"),
        x_label: word(l, "report-x-right"),
        y_label: word(l, "report-y-forward"),
        series: vec![Series {
            label: word(l, "report-hand"),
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
    blocks.push(Block::Heading(word(l, "report-force-heading")));
    blocks.push(Block::Plot(Plot {
        title: word(l, "report-force-title"),
        x_label: word(l, "report-time-axis"),
        y_label: word(l, "report-force-axis"),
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
    measurement_table(recording, l, blocks, csv);
}

/// The exercise's measurements (its `Measurement` events): count, mean, range, first and last.
fn measurement_table(
    recording: &Recording,
    language: Language,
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
    let table = |l: Language| {
        let head = heads(
            l,
            &[
                "report-measure",
                "report-unit",
                "report-count",
                "report-mean",
                "report-min",
                "report-max",
                "report-first",
                "report-last",
            ],
        );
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
                    fmt(l, mean, 3),
                    fmt(l, min, 3),
                    fmt(l, max, 3),
                    fmt(l, v.first().copied().unwrap_or(f64::NAN), 3),
                    fmt(l, v.last().copied().unwrap_or(f64::NAN), 3),
                ]
            })
            .collect();
        (head, rows)
    };
    let (head, rows) = table(language);
    blocks.push(Block::Heading(word(
        language,
        "report-measurements-heading",
    )));
    blocks.push(Block::Table(head, rows));
    let (head, rows) = table(Language::English);
    csv.push(("measurements.csv".to_owned(), csv_of(&head, &rows)));
}

/// The session's muscle activity: per channel its activation, median frequency and fatigue
/// index, and the co-contraction of each opposing pair (004 ch. 6).
fn emg_blocks(
    emg: &crate::analysis::emg::EmgAnalysis,
    language: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let table = |l: Language| {
        let head = heads(
            l,
            &[
                "report-muscle",
                "report-rms",
                "report-normalised-to",
                "report-mean-activation",
                "report-peak-activation",
                "report-active-seconds",
                "report-median-frequency",
                "report-fatigue-index",
            ],
        );
        let opt = |v: Option<f64>, d: u8| v.map_or("–".to_owned(), |v| fmt(l, v, d));
        let rows: Vec<Vec<String>> = emg
            .channels
            .iter()
            .map(|c| {
                vec![
                    format!("{} ({})", c.name, c.muscle),
                    fmt(l, c.rms_volts * 1e6, 1),
                    if c.normalisation == "mvc" {
                        let mvc = Phrase::new("report-mvc").number(
                            "microvolts",
                            c.normalised_to_volts * 1e6,
                            0,
                        );
                        say(l, mvc)
                    } else {
                        word(l, "report-session-peak")
                    },
                    fmt(l, c.mean_activation, 3),
                    fmt(l, c.peak_activation, 3),
                    c.active_windows.to_string(),
                    opt(c.median_frequency_hz, 1),
                    opt(c.fatigue_index_hz_per_s, 3),
                ]
            })
            .collect();
        (head, rows)
    };
    let l = language;
    let (head, rows) = table(l);
    blocks.push(Block::Heading(word(l, "report-emg-heading")));
    blocks.push(Block::Table(head, rows));
    let pairs: Vec<String> = emg
        .co_contraction
        .iter()
        .map(|p| format!("{} / {}: {}", p.agonist, p.antagonist, fmt(l, p.index, 3)))
        .collect();
    let note = Phrase::new("report-emg-note")
        .number("seconds", emg.duration_s, 0)
        .words("rate", l.with_decimal_mark(emg.rate_hz.to_string()))
        .count("missing", emg.missing_scans + emg.device_lost_scans)
        .words(
            "active",
            l.with_decimal_mark(crate::analysis::emg::ACTIVE_FRACTION.to_string()),
        )
        .words(
            "pairs",
            if pairs.is_empty() {
                word(l, "report-no-pair")
            } else {
                pairs.join("; ")
            },
        );
    blocks.push(Block::Text(say(l, note)));
    let (head, rows) = table(Language::English);
    csv.push(("emg.csv".to_owned(), csv_of(&head, &rows)));
}

/// The reconstructed arm's joint-space indicators: each joint's range against its anatomical
/// range, 004's coordination pairs, the mean manipulability.
fn joint_blocks(
    joints: &crate::analysis::joints::JointAnalysis,
    language: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Vec<(String, String)>,
) {
    let table = |l: Language| {
        let head = heads(
            l,
            &[
                "report-joint",
                "report-from-degrees",
                "report-to-degrees",
                "report-range-of-motion",
            ],
        );
        let rows: Vec<Vec<String>> = joints
            .ranges
            .iter()
            .map(|r| {
                vec![
                    indicator_name(l, r.joint),
                    fmt(l, r.min.to_degrees(), 1),
                    fmt(l, r.max.to_degrees(), 1),
                    say(
                        l,
                        Phrase::new("report-of-anatomical").number("percent", r.rom * 100.0, 0),
                    ),
                ]
            })
            .collect();
        (head, rows)
    };
    let l = language;
    let (head, rows) = table(l);
    blocks.push(Block::Heading(word(l, "report-joints-heading")));
    blocks.push(Block::Table(head, rows));
    let pairs: Vec<String> = joints
        .coordination
        .iter()
        .map(|p| {
            let c = p
                .coordination
                .map_or_else(|| word(l, "report-joint-still"), |c| fmt(l, c, 2));
            format!(
                "{} / {}: {c}",
                indicator_name(l, p.first),
                indicator_name(l, p.second)
            )
        })
        .collect();
    let note = Phrase::new(if joints.measured_swivel {
        "report-joints-note-measured"
    } else {
        "report-joints-note-estimated"
    })
    .count("samples", joints.samples)
    .words("pairs", pairs.join("; "))
    .number("w1", joints.manipulability_w1, 5)
    .number("w2", joints.manipulability_w2, 2);
    blocks.push(Block::Text(say(l, note)));
    let (head, rows) = table(Language::English);
    csv.push(("joints.csv".to_owned(), csv_of(&head, &rows)));
}
