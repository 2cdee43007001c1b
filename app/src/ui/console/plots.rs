//! The console's live plots: position, velocity and forces of the last [`PLOT_SECONDS`], fed by
//! the app. Shown smoothed for reading (a one-pole low-pass at [`DISPLAY_FILTER_HZ`], on by
//! default; the recording keeps the raw samples), thinned to about two points per pixel, on a time
//! axis in seconds before now, each trace named with its current value; "Freeze" holds the traces
//! so the therapist can zoom and drag back through them while the session goes on.

use super::*;

/// The display filter's cut-off, Hz: a resting hand's sensor noise (tens of Hz) is smoothed
/// away, a reach (under 2 Hz) is drawn as it is. Chosen; the console turns it off.
pub const DISPLAY_FILTER_HZ: f64 = 5.0;

/// One-pole low-pass of `samples` (time s, value) at `cutoff_hz`, by each step's own interval (the
/// plot's samples are not evenly spaced): y += (1 − e^(−Δt/τ)) (x − y), τ = 1/(2π f_c), starting
/// at the first sample. A step back in time restarts it.
pub fn low_pass(samples: &[(f64, f64)], cutoff_hz: f64) -> Vec<(f64, f64)> {
    let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff_hz.max(1e-3));
    let mut out = Vec::with_capacity(samples.len());
    let mut last: Option<(f64, f64)> = None;
    for &(t, x) in samples {
        let y = match last {
            Some((t0, y0)) if t >= t0 && y0.is_finite() => {
                let a = 1.0 - (-(t - t0) / tau).exp();
                y0 + a * (x - y0)
            }
            _ => x,
        };
        last = Some((t, y));
        out.push((t, y));
    }
    out
}

/// Every `k`-th sample, and the last, so that at most about `most` remain (a plot draws no more
/// points than its pixels can show).
pub fn thin(samples: Vec<(f64, f64)>, most: usize) -> Vec<(f64, f64)> {
    let most = most.max(2);
    if samples.len() <= most {
        return samples;
    }
    let k = samples.len().div_ceil(most);
    let last = samples.len() - 1;
    samples
        .into_iter()
        .enumerate()
        .filter(|(i, _)| i % k == 0 || *i == last)
        .map(|(_, s)| s)
        .collect()
}

impl ConsolePanel {
    /// Adds plot points, keeping [`PLOT_SECONDS`].
    pub fn push_plot(&mut self, p: PlotPoint) {
        self.plot.push_back(p);
        while let (Some(first), Some(last)) = (self.plot.front(), self.plot.back()) {
            if last.time - first.time > PLOT_SECONDS || last.time < first.time {
                self.plot.pop_front();
            } else {
                break;
            }
        }
    }

    /// The connected device's first three axes, by name, and whether they are all rotary (x, y,
    /// z in m before a device is connected).
    fn plot_axes(&self) -> (Vec<String>, bool) {
        match &self.device_profile {
            Some(p) => (
                p.axes.iter().take(3).map(|a| a.name.clone()).collect(),
                p.axes
                    .iter()
                    .take(3)
                    .all(|a| a.kind == rehab_device::profile::AxisKind::Rotary),
            ),
            None => (vec!["x".into(), "y".into(), "z".into()], false),
        }
    }

    /// The row above the plots: smoothed for reading, and Freeze.
    fn plot_controls(&mut self, ui: &mut Ui) {
        use crate::ui::tr;
        use rehab_games::language::{Phrase, phrase};
        let language = self.language;
        ui.horizontal(|ui| {
            ui.checkbox(
                &mut self.plot_smoothed,
                phrase(
                    language,
                    &Phrase::new("plot-smoothed").number("hz", DISPLAY_FILTER_HZ, 0),
                ),
            );
            let frozen = self.plot_frozen.is_some();
            if ui
                .selectable_label(
                    frozen,
                    tr(language, if frozen { "plot-frozen" } else { "plot-freeze" }),
                )
                .on_hover_text(tr(language, "plot-freeze-hint"))
                .clicked()
            {
                self.plot_frozen = if frozen {
                    None
                } else {
                    Some(self.plot.clone())
                };
            }
        });
    }

    pub(super) fn plots(&mut self, ui: &mut Ui) {
        let _span = tracing::trace_span!(target: "rehab_app::frame", "frame.plots").entered();
        use crate::ui::tr;
        use egui_plot::{Legend, Line, Plot, PlotPoints};
        let language = self.language;
        self.plot_controls(ui);
        let points = self.plot_frozen.as_ref().unwrap_or(&self.plot);
        let t0 = points.back().map_or(0.0, |p| p.time);
        let (names, rotary) = self.plot_axes();
        let (length, speed, force) = if rotary {
            ("rad", "rad/s", "N·m")
        } else {
            ("m", "m/s", "N")
        };
        let most = (ui.available_width() * 2.0) as usize;
        let smoothed = self.plot_smoothed;
        let frozen = self.plot_frozen.is_some();
        type Pick = fn(&PlotPoint) -> [f64; 3];
        // By message id: the id is also the plot's (the same whatever the language).
        let rows: [(&str, &str, Pick); 4] = [
            ("plot-position", length, |p| p.position),
            ("plot-velocity", speed, |p| p.velocity),
            ("plot-measured-force", force, |p| p.measured_force),
            ("plot-coupling-force", force, |p| p.rendered_force),
        ];
        let time_axis = tr(language, "plot-time");
        let reference_name = tr(language, "plot-reference");
        for (id, unit, pick) in rows {
            ui.label(format!("{} [{unit}]", tr(language, id)));
            // The assistance's reference beside the hand on the position plot, dashed in the
            // axis's colour (shape and legend say it as well as the colour).
            let references = if id == "plot-position" {
                reference_traces(points, t0, &names, &reference_name, most)
            } else {
                Vec::new()
            };
            let traces: Vec<(String, Vec<(f64, f64)>)> = names
                .iter()
                .enumerate()
                .map(|(i, axis)| {
                    let raw: Vec<(f64, f64)> =
                        points.iter().map(|p| (p.time - t0, pick(p)[i])).collect();
                    let shown = if smoothed {
                        low_pass(&raw, DISPLAY_FILTER_HZ)
                    } else {
                        raw
                    };
                    let now = shown.last().map_or(String::new(), |(_, v)| {
                        let sign = if *v < 0.0 { '-' } else { '+' };
                        format!(" {sign}{} {unit}", language.number(v.abs(), 3))
                    });
                    (format!("{axis}{now}"), thin(shown, most))
                })
                .collect();
            Plot::new(id)
                .height(110.0)
                .legend(Legend::default())
                .x_axis_label(time_axis.as_str())
                .y_axis_label(unit)
                .allow_scroll(frozen)
                .allow_drag(frozen)
                .allow_zoom(frozen)
                .show(ui, |plot| {
                    let points = |trace: Vec<(f64, f64)>| -> PlotPoints<'static> {
                        trace.into_iter().map(|(t, v)| [t, v]).collect()
                    };
                    for (i, (name, trace)) in traces.into_iter().enumerate() {
                        plot.line(Line::new(name, points(trace)).color(axis_colour(i)));
                    }
                    for (i, name, trace) in references {
                        plot.line(
                            Line::new(name, points(trace))
                                .color(axis_colour(i))
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                    }
                });
        }
    }
}

/// A plot's line: (time before now, s; value) pairs.
type Trace = Vec<(f64, f64)>;

/// The assistance's reference per axis (index, legend name, points thinned to `most`), for the
/// axes that have samples of it.
fn reference_traces(
    points: &VecDeque<PlotPoint>,
    t0: f64,
    names: &[String],
    reference_name: &str,
    most: usize,
) -> Vec<(usize, String, Trace)> {
    (0..names.len())
        .filter_map(|i| {
            let r: Vec<(f64, f64)> = points
                .iter()
                .filter_map(|p| Some((p.time - t0, p.reference?.get(i).copied()?)))
                .collect();
            let name = format!("{} {reference_name}", names.get(i)?);
            (!r.is_empty()).then(|| (i, name, thin(r, most)))
        })
        .collect()
}

/// The colour of axis `i`'s traces: Okabe and Ito's vermillion, bluish green and blue (apart
/// under the common colour blindnesses; the legend names each axis too).
fn axis_colour(i: usize) -> Color32 {
    match i % 3 {
        0 => Color32::from_rgb(213, 94, 0),
        1 => Color32::from_rgb(0, 158, 115),
        _ => Color32::from_rgb(0, 114, 178),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_display_filter_passes_a_reach_and_smooths_sensor_noise() {
        // 200 Hz samples: a 0.1 m step, and ±1 mm noise at 50 Hz on top.
        let samples: Vec<(f64, f64)> = (0..400)
            .map(|k| {
                let t = f64::from(k) / 200.0;
                let noise = if k % 4 < 2 { 1e-3 } else { -1e-3 };
                (t, if t >= 0.5 { 0.1 } else { 0.0 } + noise)
            })
            .collect();
        let y = low_pass(&samples, DISPLAY_FILTER_HZ);
        // One time constant (31.8 ms) after the step: ~63 % of it.
        let tau = 1.0 / (2.0 * std::f64::consts::PI * DISPLAY_FILTER_HZ);
        let at = |t: f64| y.iter().find(|(s, _)| *s >= t).map(|(_, v)| *v).unwrap();
        assert!(
            (at(0.5 + tau) / 0.1 - 0.63).abs() < 0.1,
            "{}",
            at(0.5 + tau)
        );
        // Five time constants on: the whole reach.
        assert!((at(0.5 + 5.0 * tau) - 0.1).abs() < 2e-3);
        // Before the step the noise is down from 1 mm to a fraction.
        let before = y[50..100].iter().map(|(_, v)| v.abs()).fold(0.0, f64::max);
        assert!(before < 0.3e-3, "noise left: {before}");
        // A step back in time restarts the filter rather than running backwards.
        let restarted = low_pass(&[(1.0, 5.0), (0.5, 7.0)], DISPLAY_FILTER_HZ);
        assert_eq!(restarted[1].1, 7.0);
    }

    #[test]
    fn thinning_keeps_about_the_pixels_worth_and_the_last_sample() {
        let samples: Vec<(f64, f64)> = (0..2000).map(|k| (f64::from(k), 0.0)).collect();
        let t = thin(samples.clone(), 600);
        assert!(t.len() <= 601, "{}", t.len());
        assert_eq!(t.last(), samples.last());
        assert_eq!(thin(samples[..10].to_vec(), 600).len(), 10);
    }
}
