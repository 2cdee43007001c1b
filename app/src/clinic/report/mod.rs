//! Reports for the therapist: per session, from its recording — the hand paths drawn over
//! the desired paths, the velocity profiles averaged per direction, the indicators per direction;
//! or for an exercise type its measurements — and over a period, from the records — sessions and
//! adherence, each direction's indicators across sessions with whether the change exceeds the
//! minimal detectable change, diagnostics and clinical scales over time.
//!
//! A report is a list of [`page::Block`]s written three ways: a printable PDF (A4 pages drawn at
//! 150 dpi, [`page::render`]), one self-contained HTML file (the same tables as text, the plots as
//! inline PNG images) and CSV. A blinded report hides the study group (ids are pseudonymous
//! everywhere).
//!
//! The PDF and the HTML are in the therapist's language (`report.ftl`: its words, its decimal
//! mark, its dates); the CSV files stay in English with decimal points, whatever the language:
//! they are data, read by scripts and spreadsheets that must not depend on who wrote them.

pub mod page;
mod period;
mod session;
mod session_files;

pub use period::period_report;
pub use session::session_report;

use crate::analysis::session::{COLUMNS, analyze_recording};
use crate::clinic::records::{RecordError, Records};
use crate::recording::reader::Recording;
use base64::Engine as _;
use page::{Block, Plot, Series};
use rehab_games::event::EventKind;
use rehab_games::language::{Language, Phrase, phrase};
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
    /// The language of the printed and HTML report.
    pub language: Language,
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

/// `x` with `decimals` decimals in the language's way; "–" when it is not finite.
fn fmt(language: Language, x: f64, decimals: u8) -> String {
    language.number(x, decimals)
}

/// The report's message `id` in `language`.
fn word(language: Language, id: &str) -> String {
    rehab_games::language::text(language, id)
}

/// A phrase of the report in `language`.
fn say(language: Language, p: Phrase) -> String {
    phrase(language, &p)
}

/// `p` with its placeable `side` the word for the side (`left`, `right`) in the report's
/// language, or the record's word as it is.
fn with_side(p: Phrase, side: &str) -> Phrase {
    match side {
        "left" | "right" => p.message("side", &format!("side-{side}")),
        other => p.words("side", other),
    }
}

/// A table's heading row: the report's messages `ids` in `language`.
fn heads(language: Language, ids: &[&str]) -> Vec<String> {
    ids.iter().map(|id| word(language, id)).collect()
}

/// A change from `first` to `last` in per cent (`+12 %`), "–" from 0.
fn change(first: f64, last: f64) -> String {
    if first != 0.0 {
        format!("{:+.0} %", (last - first) / first * 100.0)
    } else {
        "–".into()
    }
}

/// One of the clock's directions (`NE`) in `language` (`NE`, Italian's `NE`; `SW`: `SO`).
fn direction_name(language: Language, direction: &str) -> String {
    rehab_games::language::text_if_known(
        language,
        &format!("report-compass-{}", direction.to_lowercase()),
    )
    .unwrap_or_else(|| direction.to_owned())
}

/// An indicator's name as the records keep it (`elbow_flexion.rom`,
/// `co_contraction.triceps/biceps`) in words of `language`: each part its `report-term-*`
/// message where there is one (a muscle's channel name has none and stays), the first part's
/// qualifier after a comma ("elbow flexion, range of motion").
fn indicator_name(language: Language, key: &str) -> String {
    let term = |part: &str| {
        rehab_games::language::text_if_known(
            language,
            &format!("report-term-{}", part.replace('_', "-")),
        )
        .unwrap_or_else(|| part.replace('_', " "))
    };
    key.split('.')
        .map(|part| part.split('/').map(term).collect::<Vec<_>>().join(" / "))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The indicators of a recording as the records keep them: a clock game's
/// `{direction: {indicator: mean}}`, with EMG `"emg": {"<channel>.<indicator>": value,
/// "co_contraction.<agonist>/<antagonist>": index}`, with a reconstructed arm `"joints":
/// {"<joint>.rom": …}` ([`joint_indicators`]); `None` with none of them.
pub fn session_indicators(recording: &Recording) -> Option<serde_json::Value> {
    let mut map: serde_json::Map<String, serde_json::Value> =
        match analyze_recording(recording, &HandOptions::default()) {
            Ok(analysis) => direction_means(&analysis),
            Err(_) => serde_json::Map::new(),
        };
    if let Some(Ok(emg)) = crate::analysis::emg::analyze_emg(recording) {
        map.insert(
            "emg".into(),
            serde_json::Value::Object(emg_indicators(&emg)),
        );
    }
    if let Some(joints) = crate::analysis::joints::analyze_joints(recording) {
        map.insert(
            "joints".into(),
            serde_json::Value::Object(joint_indicators(&joints)),
        );
    }
    (!map.is_empty()).then_some(serde_json::Value::Object(map))
}

/// The joint-space indicators the records keep, flat: `<joint>.rom` (of its anatomical range),
/// `coordination.<first>/<second>`, `manipulability_w1` (m³) and `manipulability_w2`.
fn joint_indicators(
    joints: &crate::analysis::joints::JointAnalysis,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    for r in &joints.ranges {
        m.insert(format!("{}.rom", r.joint), r.rom.into());
    }
    for p in &joints.coordination {
        if let Some(c) = p.coordination {
            m.insert(format!("coordination.{}/{}", p.first, p.second), c.into());
        }
    }
    m.insert("manipulability_w1".into(), joints.manipulability_w1.into());
    m.insert("manipulability_w2".into(), joints.manipulability_w2.into());
    m
}

/// The EMG indicators the records keep, flat: `<channel>.<indicator>` and
/// `co_contraction.<agonist>/<antagonist>`.
fn emg_indicators(
    emg: &crate::analysis::emg::EmgAnalysis,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    for c in &emg.channels {
        m.insert(
            format!("{}.mean_activation", c.name),
            c.mean_activation.into(),
        );
        if let Some(f) = c.median_frequency_hz {
            m.insert(format!("{}.median_frequency_hz", c.name), f.into());
        }
        if let Some(f) = c.fatigue_index_hz_per_s {
            m.insert(format!("{}.fatigue_index_hz_per_s", c.name), f.into());
        }
    }
    for p in &emg.co_contraction {
        m.insert(
            format!("co_contraction.{}/{}", p.agonist, p.antagonist),
            p.index.into(),
        );
    }
    m
}

/// A clock session's means per direction, as the records keep them.
fn direction_means(
    analysis: &crate::analysis::session::SessionAnalysis,
) -> serde_json::Map<String, serde_json::Value> {
    analysis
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
        .collect()
}

/// The indicators a period report follows across sessions: (key, message of its heading with
/// unit, scale).
const TREND_INDICATORS: [(&str, &str, f64); 4] = [
    ("duration_s", "report-trend-time", 1.0),
    ("path_length_ratio", "report-trend-path-ratio", 1.0),
    ("speed_metric", "report-trend-speed-metric", 1.0),
    ("peak_speed_m_s", "report-trend-peak-speed", 1.0),
];

/// The headings of [`COLUMNS`] (the session analysis's indicators), as the report's messages.
const COLUMN_HEADS: [&str; 7] = [
    "report-column-time",
    "report-column-aim",
    "report-column-nmd",
    "report-column-speed-metric",
    "report-column-peaks",
    "report-column-sparc",
    "report-column-path-ratio",
];

impl Report {
    /// The printed pages (RGB, [`page::PAGE_WIDTH`] × [`page::PAGE_HEIGHT`]).
    pub fn pages(&self) -> Result<Vec<image::RgbImage>, ReportError> {
        page::render(&self.blocks, &self.footer, self.language)?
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
            "<!DOCTYPE html>\n<html lang=\"{}\"><head><meta charset=\"utf-8\"><title>{}</title>\n\
             <style>body{{font-family:Ubuntu,Arial,sans-serif;max-width:60em;margin:2em auto;color:#111}}\
             table{{border-collapse:collapse;margin:0.5em 0}}th,td{{border-bottom:1px solid #ccc;\
             padding:0.25em 0.8em;text-align:left}}th{{background:#eef0f3}}img{{max-width:100%}}\
             h2{{border-bottom:1px solid #aaa;margin-top:1.5em}}\
             @media print{{body{{margin:0}}h2{{break-after:avoid}}img,table{{break-inside:avoid}}}}\
             </style></head><body>\n",
            self.language.code(),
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
                    let raw = page::render_plot(p, width, self.language)?;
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
