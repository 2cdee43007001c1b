//! Printed pages: an A4 page at 150 dpi drawn on a CPU bitmap with plotters (text through
//! ab_glyph with egui's bundled Ubuntu font), blocks laid out top to bottom and flowing onto new
//! pages. The same pixels go into the PDF and, as plot images, into the HTML, and CI compares a
//! page against a golden image.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use rehab_games::language::{Language, Phrase, phrase};
use std::sync::Once;

/// Page size at 150 dpi: A4 (210 × 297 mm).
pub const PAGE_WIDTH: u32 = 1240;
/// Page height, px.
pub const PAGE_HEIGHT: u32 = 1754;
const MARGIN: i32 = 90;
const FONT: &str = "sans-serif";

/// Errors drawing a page.
#[derive(Debug, thiserror::Error)]
#[error("drawing the report: {0}")]
pub struct DrawError(pub String);

fn draw_error<E: std::fmt::Debug>(e: E) -> DrawError {
    DrawError(format!("{e:?}"))
}

fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The bundled font parses (egui ships it); a failure would only lose text.
            let _ = register_font(FONT, style, epaint_default_fonts::UBUNTU_LIGHT);
        }
    });
}

/// A line series of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y) in the plot's units.
    pub points: Vec<(f64, f64)>,
    /// Colour index (direction order) or `None` for the desired path (grey, dashed).
    pub colour: Option<usize>,
    /// Whether to draw markers at the points (trends over sessions).
    pub markers: bool,
}

/// A plot: axes with units, series, labels at points.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Caption.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Text labels at points (direction names at the targets).
    pub labels: Vec<(String, (f64, f64))>,
    /// Same scale on both axes (a top view of the workspace).
    pub equal_axes: bool,
    /// The x axis counts (sessions, measurements): whole numbers only.
    pub x_integer: bool,
    /// Height on the page, px.
    pub height: u32,
}

/// One block of a page.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// The page title.
    Title(String),
    /// A section heading.
    Heading(String),
    /// A line of text.
    Text(String),
    /// A table: header and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A plot.
    Plot(Plot),
}

/// Distinct colours for the eight directions (and the series of trends), print-safe.
pub const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Characters of body text per printed line (Ubuntu Light at 21 px over the 1 060 px column).
const TEXT_COLUMNS: usize = 96;

/// Body text broken into printed lines at spaces.
pub fn wrap(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > TEXT_COLUMNS {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    lines.push(line);
    lines
}

fn block_height(block: &Block) -> u32 {
    match block {
        Block::Title(_) => 70,
        Block::Heading(_) => 62,
        Block::Text(t) => 30 * wrap(t).len() as u32,
        Block::Table(_, rows) => 34 * (rows.len() as u32 + 1) + 14,
        Block::Plot(p) => p.height + 16,
    }
}

/// Lays the blocks out on pages and draws them (the footer's page numbers and the plots' ticks
/// in `language`); returns the pages as RGB bitmaps.
pub fn render(
    blocks: &[Block],
    footer: &str,
    language: Language,
) -> Result<Vec<Vec<u8>>, DrawError> {
    register_fonts();
    // Split into pages.
    let usable = PAGE_HEIGHT as i32 - 2 * MARGIN - 40;
    let mut pages: Vec<Vec<&Block>> = vec![Vec::new()];
    let mut y = 0;
    for (i, b) in blocks.iter().enumerate() {
        let h = block_height(b) as i32;
        let page_is_empty = pages.last().is_none_or(Vec::is_empty);
        // A heading is kept with what follows it.
        let keep = match (b, blocks.get(i + 1)) {
            (Block::Heading(_), Some(next)) => block_height(next) as i32,
            _ => 0,
        };
        if y + h + keep > usable && !page_is_empty {
            pages.push(Vec::new());
            y = 0;
        }
        if let Some(p) = pages.last_mut() {
            p.push(b);
        }
        y += h;
    }
    let count = pages.len();
    pages
        .iter()
        .enumerate()
        .map(|(i, page)| {
            let footer = Phrase::new("report-page")
                .words("footer", footer)
                .count("page", i + 1)
                .count("pages", count);
            draw_page(page, &phrase(language, &footer), language)
        })
        .collect()
}

fn draw_page(blocks: &[&Block], footer: &str, language: Language) -> Result<Vec<u8>, DrawError> {
    let mut buffer = vec![255u8; (PAGE_WIDTH * PAGE_HEIGHT * 3) as usize];
    {
        let backend = BitMapBackend::with_buffer_and_format(&mut buffer, (PAGE_WIDTH, PAGE_HEIGHT))
            .map_err(draw_error)?;
        let root = backend.into_drawing_area();
        let mut y = MARGIN;
        for b in blocks {
            draw_block(&root, b, y, language)?;
            y += block_height(b) as i32;
        }
        root.draw(&Text::new(
            footer.to_owned(),
            (MARGIN, PAGE_HEIGHT as i32 - MARGIN + 20),
            (FONT, 18).into_font().color(&RGBColor(90, 90, 90)),
        ))
        .map_err(draw_error)?;
        root.present().map_err(draw_error)?;
    }
    Ok(buffer)
}

fn draw_block(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    block: &Block,
    y: i32,
    language: Language,
) -> Result<(), DrawError> {
    let width = PAGE_WIDTH as i32 - 2 * MARGIN;
    match block {
        Block::Title(t) => root
            .draw(&Text::new(
                t.clone(),
                (MARGIN, y),
                (FONT, 44).into_font().style(FontStyle::Bold).color(&BLACK),
            ))
            .map_err(draw_error),
        Block::Heading(t) => {
            root.draw(&Text::new(
                t.clone(),
                (MARGIN, y + 12),
                (FONT, 30).into_font().style(FontStyle::Bold).color(&BLACK),
            ))
            .map_err(draw_error)?;
            root.draw(&PathElement::new(
                vec![(MARGIN, y + 48), (MARGIN + width, y + 48)],
                RGBColor(160, 160, 160),
            ))
            .map_err(draw_error)
        }
        Block::Text(t) => {
            for (k, line) in wrap(t).into_iter().enumerate() {
                root.draw(&Text::new(
                    line,
                    (MARGIN, y + 30 * k as i32),
                    (FONT, 21).into_font().color(&BLACK),
                ))
                .map_err(draw_error)?;
            }
            Ok(())
        }
        Block::Table(header, rows) => draw_table(root, header, rows, y, width),
        Block::Plot(p) => {
            let area = root.clone().shrink((MARGIN, y), (width as u32, p.height));
            draw_plot(&area, p, language)
        }
    }
}

fn draw_table(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    header: &[String],
    rows: &[Vec<String>],
    y: i32,
    width: i32,
) -> Result<(), DrawError> {
    let n = header.len().max(1) as i32;
    // The first column is wider (row names).
    let first = (width / n).max(width * 2 / (n + 1)).min(width / 3);
    let rest = (width - first) / (n - 1).max(1);
    let x_of = |c: usize| {
        if c == 0 {
            MARGIN
        } else {
            MARGIN + first + rest * (c as i32 - 1)
        }
    };
    let line = RGBColor(190, 190, 190);
    for (r, cells) in std::iter::once(header)
        .chain(rows.iter().map(Vec::as_slice))
        .enumerate()
    {
        let ry = y + 34 * r as i32;
        if r == 0 {
            root.draw(&Rectangle::new(
                [(MARGIN, ry - 4), (MARGIN + width, ry + 30)],
                RGBColor(235, 238, 242).filled(),
            ))
            .map_err(draw_error)?;
        }
        for (c, cell) in cells.iter().enumerate() {
            let style = if r == 0 {
                (FONT, 19).into_font().style(FontStyle::Bold).color(&BLACK)
            } else {
                (FONT, 19).into_font().color(&BLACK)
            };
            root.draw(&Text::new(cell.clone(), (x_of(c) + 6, ry + 2), style))
                .map_err(draw_error)?;
        }
        root.draw(&PathElement::new(
            vec![(MARGIN, ry + 30), (MARGIN + width, ry + 30)],
            line,
        ))
        .map_err(draw_error)?;
    }
    Ok(())
}

fn bounds(plot: &Plot) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    let points = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .chain(plot.labels.iter().map(|l| l.1));
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        xs = (xs.0.min(x), xs.1.max(x));
        ys = (ys.0.min(y), ys.1.max(y));
    }
    let pad = |(lo, hi): (f64, f64)| {
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        // A single value (one session) still gets a readable range around it.
        let span = (hi - lo).max(0.2 * hi.abs().max(lo.abs())).max(1e-3);
        (lo - 0.08 * span, hi + 0.08 * span)
    };
    (pad(xs), pad(ys))
}

/// The plot's axis ranges (whole numbers centred on the ticks for an integer x axis; the same
/// metres per pixel on both axes for an equal-axes plot) and the number of x labels.
fn plot_ranges(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    plot: &Plot,
) -> ((f64, f64), (f64, f64), usize) {
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(plot);
    let mut x_labels = 8;
    if plot.x_integer {
        let (lo, hi) = (
            (x0 + x1) / 2.0 - (x1 - x0) / 2.0,
            (x0 + x1) / 2.0 + (x1 - x0) / 2.0,
        );
        (x0, x1) = ((lo + 0.5).floor() - 0.5, (hi - 0.5).ceil() + 0.5);
        x_labels = ((x1 - x0).round() as usize).clamp(2, 10);
    }
    if plot.equal_axes {
        // Same metres per pixel on both axes: widen the narrower range.
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = (
            f64::from(w.saturating_sub(110)),
            f64::from(h.saturating_sub(110)),
        );
        let per_px = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        (x0, x1) = (cx - per_px * pw / 2.0, cx + per_px * pw / 2.0);
        (y0, y1) = (cy - per_px * ph / 2.0, cy + per_px * ph / 2.0);
    }
    ((x0, x1), (y0, y1), x_labels)
}

/// Each series: a dashed grey line without a colour (a desired path), else a coloured line with
/// its legend entry and, if asked, markers.
fn draw_series(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    plot: &Plot,
) -> Result<(), DrawError> {
    for s in &plot.series {
        let points = s.points.iter().copied();
        match s.colour {
            None => {
                let style = RGBColor(110, 110, 110).stroke_width(3);
                chart
                    .draw_series(DashedLineSeries::new(points, 10, 7, style))
                    .map_err(draw_error)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + 24, y)],
                            RGBColor(110, 110, 110).stroke_width(3),
                        )
                    });
            }
            Some(i) => {
                let colour = COLOURS[i % COLOURS.len()];
                let series = chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(draw_error)?;
                if !s.label.is_empty() {
                    series.label(s.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                    });
                }
                if s.markers {
                    chart
                        .draw_series(s.points.iter().map(|&p| Circle::new(p, 5, colour.filled())))
                        .map_err(draw_error)?;
                }
            }
        }
    }
    Ok(())
}

fn draw_plot(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    plot: &Plot,
    language: Language,
) -> Result<(), DrawError> {
    let ((x0, x1), (y0, y1), x_labels) = plot_ranges(area, plot);
    let mut chart = ChartBuilder::on(area)
        .caption(
            plot.title.clone(),
            (FONT, 24).into_font().style(FontStyle::Bold),
        )
        .margin(8)
        .x_label_area_size(56)
        .y_label_area_size(86)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.clone())
        .y_desc(plot.y_label.clone())
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 19))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(x_labels)
        .y_labels(8)
        .x_label_formatter(&|v| {
            if plot.x_integer {
                if (v - v.round()).abs() < 1e-6 {
                    format!("{}", v.round() as i64)
                } else {
                    String::new()
                }
            } else {
                tick_label(*v, language)
            }
        })
        .y_label_formatter(&|v| tick_label(*v, language))
        .draw()
        .map_err(draw_error)?;
    draw_series(&mut chart, plot)?;
    for (text, at) in &plot.labels {
        chart
            .draw_series(std::iter::once(Text::new(
                text.clone(),
                *at,
                (FONT, 20).into_font().style(FontStyle::Bold).color(&BLACK),
            )))
            .map_err(draw_error)?;
    }
    if plot.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FONT, 17))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(190, 190, 190))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_error)?;
    }
    Ok(())
}

/// An axis tick's text: up to three decimals, no "-0", the language's decimal mark.
fn tick_label(v: f64, language: Language) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    language.with_decimal_mark(if s == "-0" { "0".into() } else { s.to_owned() })
}

/// A plot alone as an RGB bitmap (for the HTML report).
pub fn render_plot(plot: &Plot, width: u32, language: Language) -> Result<Vec<u8>, DrawError> {
    register_fonts();
    let mut buffer = vec![255u8; (width * plot.height * 3) as usize];
    {
        let backend = BitMapBackend::with_buffer_and_format(&mut buffer, (width, plot.height))
            .map_err(draw_error)?;
        let root = backend.into_drawing_area();
        draw_plot(&root, plot, language)?;
        root.present().map_err(draw_error)?;
    }
    Ok(buffer)
}
