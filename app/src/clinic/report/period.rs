//! The period report: from the records, a patient's sessions and adherence over a period, each
//! direction's indicators across sessions with whether the change exceeds the minimal detectable
//! change, the latest session's paths and profiles, diagnostics and clinical scales.

use super::session_files::{check_present, read_session_recording};
use super::*;
use crate::clinic::records::Diagnostic;
use crate::clinic::records::Patient;
use crate::clinic::records::therapy::{Adherence, SessionRecord};

/// CSV files: (file name, content).
type Csv = Vec<(String, String)>;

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
    let mut problems = Vec::new();
    analyse_pending(records, pseudonym, from, to, &mut problems)?;
    let sessions = records.sessions(pseudonym, Some(from), Some(to))?;
    check_present(&sessions, &mut problems);
    let adherence = records.adherence(pseudonym, from, to)?;
    let title = format!("Progress report — patient {pseudonym}");
    let mut blocks = header(&title, &patient, &adherence, from, to, blinded);
    let mut csv = Vec::new();
    sessions_section(&sessions, &mut blocks, &mut csv);
    let after_sessions = blocks.len();
    indicator_trends(&sessions, &mut blocks, &mut csv);
    emg_trends(&sessions, &mut blocks, &mut csv);
    joint_trends(&sessions, &mut blocks, &mut csv);
    latest_session(&sessions, &mut blocks, &mut problems);
    if !problems.is_empty() {
        problems.dedup();
        let text = Block::Text(format!(
            "Recordings that could not be used: {}.",
            problems.join("; ")
        ));
        blocks.insert(after_sessions, text);
    }
    diagnostics_section(records, pseudonym, from, to, &mut blocks, &mut csv)?;
    scales_section(records, pseudonym, from, to, &mut blocks, &mut csv)?;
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

/// Analyses the period's sessions that have a recording and no indicators yet.
fn analyse_pending(
    records: &mut Records,
    pseudonym: &str,
    from: &str,
    to: &str,
    problems: &mut Vec<String>,
) -> Result<(), ReportError> {
    for s in records.sessions(pseudonym, Some(from), Some(to))? {
        if s.indicators.is_none()
            && let Some((_, recording)) = read_session_recording(&s, problems)
            && let Some(indicators) = session_indicators(&recording)
        {
            records.set_session_indicators(s.id, &indicators)?;
        }
    }
    Ok(())
}

/// The title, the period, the patient and the adherence.
fn header(
    title: &str,
    patient: &Patient,
    adherence: &Adherence,
    from: &str,
    to: &str,
    blinded: bool,
) -> Vec<Block> {
    vec![
        Block::Title(title.to_owned()),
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
    ]
}

/// The sessions of the period, one row each.
fn sessions_section(sessions: &[SessionRecord], blocks: &mut Vec<Block>, csv: &mut Csv) {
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
}

/// Each direction's indicators across the analysed sessions: a plot of the first, a table of all
/// with the change and whether it exceeds the MDC.
fn indicator_trends(sessions: &[SessionRecord], blocks: &mut Vec<Block>, csv: &mut Csv) {
    let analysed: Vec<(usize, &serde_json::Value)> = sessions
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.indicators.as_ref().map(|v| (i + 1, v)))
        // Sessions with movement indicators (not only EMG ones).
        .filter(|(_, v)| DIRECTIONS.iter().any(|d| v.get(*d).is_some()))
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
        let rows = trend_rows(&analysed);
        blocks.push(Block::Table(head.clone(), rows.clone()));
        blocks.push(Block::Text(
            "MDC: the minimal detectable change (Armeo study, 42.6 % for time, path and speed; \
             configurable per lab)."
                .into(),
        ));
        csv.push(("indicator_trends.csv".to_owned(), csv_of(&head, &rows)));
    }
}

/// The muscles' indicators across the sessions that recorded EMG (no minimal detectable change
/// is known for them).
fn emg_trends(sessions: &[SessionRecord], blocks: &mut Vec<Block>, csv: &mut Csv) {
    flat_trends(
        sessions,
        "emg",
        "Muscle activity across sessions (EMG)",
        "Activation: the envelope over the muscle's MVC (or the session's peak); median frequency \
         in Hz; fatigue index in Hz/s; co-contraction index of opposing muscles. No minimal \
         detectable change is known for these.",
        csv,
        blocks,
    );
}

/// The reconstructed arm's joint indicators across the sessions that have them.
fn joint_trends(sessions: &[SessionRecord], blocks: &mut Vec<Block>, csv: &mut Csv) {
    flat_trends(
        sessions,
        "joints",
        "The arm's joints across sessions",
        "Range of motion: the fraction of the joint's anatomical range (AAOS) used; coordination: \
         Pearson's r of two joints' angles (004); manipulability w1 in m³, w2 from 0 (isotropic) \
         to 1 (singular). No minimal detectable change is known for these.",
        csv,
        blocks,
    );
}

/// A section of the records' flat indicators (`section`: "emg", "joints") across the sessions
/// that have it: each one's first and last value and the change.
fn flat_trends(
    sessions: &[SessionRecord],
    section: &str,
    heading: &str,
    note: &str,
    csv: &mut Csv,
    blocks: &mut Vec<Block>,
) {
    let found: Vec<&serde_json::Map<String, serde_json::Value>> = sessions
        .iter()
        .filter_map(|s| s.indicators.as_ref()?.get(section)?.as_object())
        .collect();
    let Some(last) = found.last() else {
        return;
    };
    let rows: Vec<Vec<String>> = last
        .keys()
        .filter_map(|key| {
            let values: Vec<f64> = found.iter().filter_map(|m| m.get(key)?.as_f64()).collect();
            let (first, last) = (values.first()?, values.last()?);
            let change = if *first != 0.0 {
                format!("{:+.0} %", (last - first) / first * 100.0)
            } else {
                "–".into()
            };
            Some(vec![
                key.replace(['.', '_'], " "),
                values.len().to_string(),
                fmt(*first, 3),
                fmt(*last, 3),
                change,
            ])
        })
        .collect();
    let head: Vec<String> = ["indicator", "sessions", "first", "last", "change"]
        .map(str::to_owned)
        .to_vec();
    blocks.push(Block::Heading(heading.into()));
    blocks.push(Block::Table(head.clone(), rows.clone()));
    blocks.push(Block::Text(note.into()));
    csv.push((format!("{section}_trends.csv"), csv_of(&head, &rows)));
}

/// The trend table's rows: per direction and indicator, first, last, change and the MDC verdict.
fn trend_rows(analysed: &[(usize, &serde_json::Value)]) -> Vec<Vec<String>> {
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
    rows
}

/// The latest recorded session of the period: its hand paths and velocity profiles.
fn latest_session(sessions: &[SessionRecord], blocks: &mut Vec<Block>, problems: &mut Vec<String>) {
    if let Some((s, file, recording)) = sessions
        .iter()
        .rev()
        .find_map(|s| read_session_recording(s, problems).map(|(file, r)| (s, file, r)))
        && let Ok(latest) = session_report(&recording, &file)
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
}

/// Diagnostics in the period: the table, the range of motion over the measurements, the change.
fn diagnostics_section(
    records: &Records,
    pseudonym: &str,
    from: &str,
    to: &str,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) -> Result<(), ReportError> {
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
        blocks.push(range_of_motion_plot(&diagnostics));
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
    Ok(())
}

/// Range of motion per axis over the measurements.
fn range_of_motion_plot(diagnostics: &[Diagnostic]) -> Block {
    let mut axes: Vec<&str> = Vec::new();
    for d in diagnostics {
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
    Block::Plot(Plot {
        title: "Active range of motion per measurement".into(),
        x_label: "measurement (in the period)".into(),
        y_label: "range of motion (m)".into(),
        series,
        labels: Vec::new(),
        equal_axes: false,
        x_integer: true,
        height: 420,
    })
}

/// The clinical scales assessed in the period.
fn scales_section(
    records: &Records,
    pseudonym: &str,
    from: &str,
    to: &str,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) -> Result<(), ReportError> {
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
    Ok(())
}
