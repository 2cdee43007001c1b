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

/// The report over a period from the records, in `language`. Sessions whose indicators were not
/// stored yet are analysed from their recordings (and stored).
pub fn period_report(
    records: &mut Records,
    pseudonym: &str,
    (from, to): (&str, &str),
    blinded: bool,
    language: Language,
) -> Result<Report, ReportError> {
    let l = language;
    let patient = records.patient(pseudonym)?;
    let mut problems = Vec::new();
    analyse_pending(records, pseudonym, from, to, &mut problems)?;
    let sessions = records.sessions(pseudonym, Some(from), Some(to))?;
    check_present(&sessions, &mut problems);
    let adherence = records.adherence(pseudonym, from, to)?;
    let title = say(
        l,
        Phrase::new("report-period-title").words("patient", pseudonym),
    );
    let period = (l.date(from), l.date(to));
    let mut blocks = header(&title, &patient, &adherence, &period, blinded, l);
    let mut csv = Vec::new();
    sessions_section(&sessions, l, &mut blocks, &mut csv);
    let after_sessions = blocks.len();
    indicator_trends(&sessions, l, &mut blocks, &mut csv);
    emg_trends(&sessions, l, &mut blocks, &mut csv);
    joint_trends(&sessions, l, &mut blocks, &mut csv);
    latest_session(&sessions, l, &mut blocks, &mut problems);
    if !problems.is_empty() {
        problems.dedup();
        let text = Phrase::new("report-unusable").words("list", problems.join("; "));
        blocks.insert(after_sessions, Block::Text(say(l, text)));
    }
    diagnostics_section(records, pseudonym, (from, to), l, &mut blocks, &mut csv)?;
    scales_section(records, pseudonym, (from, to), l, &mut blocks, &mut csv)?;
    let footer = Phrase::new(if blinded {
        "report-period-footer-blinded"
    } else {
        "report-period-footer"
    })
    .words("title", &title)
    .words("from", &period.0)
    .words("to", &period.1)
    .words("version", env!("CARGO_PKG_VERSION"));
    Ok(Report {
        footer: say(l, footer),
        title,
        blocks,
        csv,
        language,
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

/// The title, the period (`(from, to)` in the language's dates), the patient and the adherence.
fn header(
    title: &str,
    patient: &Patient,
    adherence: &Adherence,
    (from, to): &(String, String),
    blinded: bool,
    l: Language,
) -> Vec<Block> {
    let date = |d: &Option<String>| d.as_deref().map_or("–".to_owned(), |d| l.date(d));
    let who = match (&patient.study_group, blinded) {
        (Some(g), false) => Phrase::new("report-patient-group").words("group", g),
        _ => Phrase::new("report-patient"),
    };
    let who = with_side(who, &patient.affected_side);
    let ratio = adherence.ratio().map_or_else(
        || word(l, "report-no-prescription"),
        |r| format!("{} %", fmt(l, r * 100.0, 0)),
    );
    let adherence = Phrase::new("report-adherence")
        .count("completed", adherence.completed)
        .number("planned", adherence.planned, 0)
        .words("ratio", ratio)
        .count("started", adherence.started)
        .number("minutes", adherence.active_minutes, 0);
    vec![
        Block::Title(title.to_owned()),
        Block::Text(say(
            l,
            Phrase::new("report-period")
                .words("from", from)
                .words("to", to),
        )),
        Block::Text(say(
            l,
            who.words("stroke", date(&patient.stroke_date))
                .words("admitted", date(&patient.admission_date)),
        )),
        Block::Heading(word(l, "report-adherence-heading")),
        Block::Text(say(l, adherence)),
    ]
}

/// The sessions of the period, one row each.
fn sessions_section(
    sessions: &[SessionRecord],
    language: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) {
    let table = |l: Language| {
        let head = heads(
            l,
            &[
                "report-date",
                "report-game",
                "report-status",
                "report-active-minutes",
                "report-cycles",
            ],
        );
        let rows: Vec<Vec<String>> = sessions
            .iter()
            .map(|s| {
                let status = format!("{:?}", s.status).to_lowercase();
                vec![
                    l.date(&s.started.get(..16).unwrap_or(&s.started).replace('T', " ")),
                    s.game.clone(),
                    word(l, &format!("report-status-{status}")),
                    fmt(l, s.active_seconds / 60.0, 1),
                    say(
                        l,
                        Phrase::new("report-of")
                            .count("done", s.cycles_done)
                            .count("total", s.cycles_planned),
                    ),
                ]
            })
            .collect();
        (head, rows)
    };
    blocks.push(Block::Heading(word(language, "report-sessions-heading")));
    if sessions.is_empty() {
        blocks.push(Block::Text(word(language, "report-no-sessions")));
    } else {
        let (head, rows) = table(language);
        blocks.push(Block::Table(head, rows));
        let (head, rows) = table(Language::English);
        csv.push(("sessions.csv".to_owned(), csv_of(&head, &rows)));
    }
}

/// Each direction's indicators across the analysed sessions: a plot of the first, a table of all
/// with the change and whether it exceeds the MDC.
fn indicator_trends(
    sessions: &[SessionRecord],
    l: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) {
    let analysed: Vec<(usize, &serde_json::Value)> = sessions
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.indicators.as_ref().map(|v| (i + 1, v)))
        // Sessions with movement indicators (not only EMG ones).
        .filter(|(_, v)| DIRECTIONS.iter().any(|d| v.get(*d).is_some()))
        .collect();
    if !analysed.is_empty() {
        blocks.push(Block::Heading(word(l, "report-trends-heading")));
        let (key, heading, _) = TREND_INDICATORS[0];
        let heading = word(l, heading);
        let series: Vec<Series> = DIRECTIONS
            .iter()
            .enumerate()
            .filter_map(|(d, name)| {
                let points: Vec<(f64, f64)> = analysed
                    .iter()
                    .filter_map(|(n, v)| Some((*n as f64, v.get(*name)?.get(key)?.as_f64()?)))
                    .collect();
                (!points.is_empty()).then(|| Series {
                    label: direction_name(l, name),
                    points,
                    colour: Some(d),
                    markers: true,
                })
            })
            .collect();
        blocks.push(Block::Plot(Plot {
            title: say(
                l,
                Phrase::new("report-per-direction").words("indicator", &heading),
            ),
            x_label: word(l, "report-session-axis"),
            y_label: heading,
            series,
            labels: Vec::new(),
            equal_axes: false,
            x_integer: true,
            height: 520,
        }));
        let table = |l: Language| {
            let head = heads(
                l,
                &[
                    "report-toward",
                    "report-indicator",
                    "report-first",
                    "report-last",
                    "report-change",
                    "report-beyond-mdc",
                ],
            );
            (head, trend_rows(&analysed, l))
        };
        let (head, rows) = table(l);
        blocks.push(Block::Table(head, rows));
        blocks.push(Block::Text(word(l, "report-mdc-note")));
        let (head, rows) = table(Language::English);
        csv.push(("indicator_trends.csv".to_owned(), csv_of(&head, &rows)));
    }
}

/// The muscles' indicators across the sessions that recorded EMG (no minimal detectable change
/// is known for them).
fn emg_trends(sessions: &[SessionRecord], l: Language, blocks: &mut Vec<Block>, csv: &mut Csv) {
    let words = ("report-emg-trends-heading", "report-emg-trends-note");
    flat_trends(sessions, "emg", words, l, csv, blocks);
}

/// The reconstructed arm's joint indicators across the sessions that have them.
fn joint_trends(sessions: &[SessionRecord], l: Language, blocks: &mut Vec<Block>, csv: &mut Csv) {
    let words = ("report-joint-trends-heading", "report-joint-trends-note");
    flat_trends(sessions, "joints", words, l, csv, blocks);
}

/// A section of the records' flat indicators (`section`: "emg", "joints") across the sessions
/// that have it: each one's first and last value and the change; `(heading, note)` are the
/// section's messages.
fn flat_trends(
    sessions: &[SessionRecord],
    section: &str,
    (heading, note): (&str, &str),
    language: Language,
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
    // The CSV (`for_csv`) keeps the records' keys, which a script can look up.
    let table = |l: Language, for_csv: bool| {
        let rows: Vec<Vec<String>> = last
            .keys()
            .filter_map(|key| {
                let values: Vec<f64> = found.iter().filter_map(|m| m.get(key)?.as_f64()).collect();
                let (first, last) = (values.first()?, values.last()?);
                Some(vec![
                    if for_csv {
                        key.clone()
                    } else {
                        indicator_name(l, key)
                    },
                    values.len().to_string(),
                    fmt(l, *first, 3),
                    fmt(l, *last, 3),
                    change(*first, *last),
                ])
            })
            .collect();
        let head = heads(
            l,
            &[
                "report-indicator",
                "report-sessions",
                "report-first",
                "report-last",
                "report-change",
            ],
        );
        (head, rows)
    };
    let (head, rows) = table(language, false);
    blocks.push(Block::Heading(word(language, heading)));
    blocks.push(Block::Table(head, rows));
    blocks.push(Block::Text(word(language, note)));
    let (head, rows) = table(Language::English, true);
    csv.push((format!("{section}_trends.csv"), csv_of(&head, &rows)));
}

/// The trend table's rows: per direction and indicator, first, last, change and the MDC verdict.
fn trend_rows(analysed: &[(usize, &serde_json::Value)], l: Language) -> Vec<Vec<String>> {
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
            // Time to the target is a time metric like the movement duration.
            let mdc_key = if key == "duration_s" {
                "movement_duration_s"
            } else {
                key
            };
            let beyond = match default_mdc(mdc_key) {
                Some(mdc) if values.len() >= 2 => {
                    if mdc.exceeded(*first, *last) {
                        "report-yes"
                    } else {
                        "report-no"
                    }
                }
                Some(_) => "report-one-session",
                None => "report-no-mdc",
            };
            rows.push(vec![
                direction_name(l, name),
                word(l, heading),
                fmt(l, first * scale, 3),
                fmt(l, last * scale, 3),
                change(*first, *last),
                word(l, beyond),
            ]);
        }
    }
    rows
}

/// The latest recorded session of the period: its hand paths and velocity profiles.
fn latest_session(
    sessions: &[SessionRecord],
    l: Language,
    blocks: &mut Vec<Block>,
    problems: &mut Vec<String>,
) {
    if let Some((s, file, recording)) = sessions
        .iter()
        .rev()
        .find_map(|s| read_session_recording(s, problems).map(|(file, r)| (s, file, r)))
        && let Ok(latest) = session_report(&recording, &file, l)
    {
        let date = l.date(s.started.get(..10).unwrap_or(&s.started));
        blocks.push(Block::Heading(say(
            l,
            Phrase::new("report-latest-session").words("date", date),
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
    (from, to): (&str, &str),
    l: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) -> Result<(), ReportError> {
    let diagnostics: Vec<_> = records
        .diagnostics(pseudonym)?
        .into_iter()
        .filter(|d| d.date.as_str() >= from && d.date.as_str() <= to)
        .collect();
    blocks.push(Block::Heading(word(l, "report-diagnostics-heading")));
    if diagnostics.is_empty() {
        blocks.push(Block::Text(word(l, "report-no-diagnostics")));
        return Ok(());
    }
    let table = |l: Language| {
        let head = heads(
            l,
            &[
                "report-date",
                "report-axis",
                "report-range-m",
                "report-force-positive",
                "report-force-negative",
            ],
        );
        let rows: Vec<Vec<String>> = diagnostics
            .iter()
            .map(|d| {
                vec![
                    l.date(&d.date),
                    d.axis.clone(),
                    fmt(l, d.range_of_motion, 3),
                    fmt(l, d.max_force_positive, 1),
                    fmt(l, d.max_force_negative, 1),
                ]
            })
            .collect();
        (head, rows)
    };
    let (head, rows) = table(l);
    blocks.push(Block::Table(head, rows));
    let (head, rows) = table(Language::English);
    csv.push(("diagnostics.csv".to_owned(), csv_of(&head, &rows)));
    blocks.push(range_of_motion_plot(&diagnostics, l));
    for (axis, rom, push, pull) in records.diagnostic_progress(pseudonym)? {
        let line = Phrase::new("report-diagnostic-change")
            .words("axis", axis)
            .words("range", rom.change_text())
            .words("push", push.change_text())
            .words("pull", pull.change_text());
        blocks.push(Block::Text(say(l, line)));
    }
    Ok(())
}

/// Range of motion per axis over the measurements.
fn range_of_motion_plot(diagnostics: &[Diagnostic], l: Language) -> Block {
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
            label: say(l, Phrase::new("report-axis-named").words("axis", *axis)),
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
        title: word(l, "report-rom-title"),
        x_label: word(l, "report-measurement-axis"),
        y_label: word(l, "report-rom-axis"),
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
    (from, to): (&str, &str),
    l: Language,
    blocks: &mut Vec<Block>,
    csv: &mut Csv,
) -> Result<(), ReportError> {
    let assessments: Vec<_> = records
        .assessments(pseudonym)?
        .into_iter()
        .filter(|a| a.date.as_str() >= from && a.date.as_str() <= to)
        .collect();
    blocks.push(Block::Heading(word(l, "report-scales-heading")));
    if assessments.is_empty() {
        blocks.push(Block::Text(word(l, "report-no-assessments")));
        return Ok(());
    }
    // The scales' names as they are published, in every language.
    let table = |l: Language| {
        let head: Vec<String> = vec![
            word(l, "report-date"),
            "Fugl-Meyer UE".into(),
            "Motor Power".into(),
            "MSS".into(),
            "FIM".into(),
            word(l, "report-vas-pain"),
            "MMSE".into(),
        ];
        let opt = |v: Option<String>| v.unwrap_or_else(|| "–".into());
        let rows: Vec<Vec<String>> = assessments
            .iter()
            .map(|a| {
                let s = &a.scales;
                vec![
                    l.date(&a.date),
                    opt(s.fugl_meyer.map(|f| f.total.to_string())),
                    opt(s.motor_power.map(|m| m.to_string())),
                    opt(s.mss.map(|m| fmt(l, m.shoulder_elbow + m.wrist_hand, 1))),
                    opt(s.fim.map(|f| f.total.to_string())),
                    opt(s.vas_pain.map(|v| fmt(l, v, 0))),
                    opt(s.mmse.map(|m| m.to_string())),
                ]
            })
            .collect();
        (head, rows)
    };
    let (head, rows) = table(l);
    blocks.push(Block::Table(head, rows));
    let (head, rows) = table(Language::English);
    csv.push(("scales.csv".to_owned(), csv_of(&head, &rows)));
    Ok(())
}
