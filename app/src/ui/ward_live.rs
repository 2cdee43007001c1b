//! A ward card's insides that take room: a followed station's live plots and event log, and the
//! lines of its session (in the view's language).

use crate::ui::tr;
use crate::ward::StationCard;
use egui::{Color32, RichText};
use rehab_games::language::{Language, Phrase, phrase};

/// A followed station's live view: its position and the person's force over the last seconds
/// (downsampled at the station), and its event log.
pub(crate) fn live_ui(ui: &mut egui::Ui, card: &StationCard, language: Language) {
    use egui_plot::{Legend, Line, Plot, PlotPoints};
    let Some(last) = card.trace.back() else {
        ui.label(RichText::new(tr(language, "ward-waiting-state")).size(16.0));
        return;
    };
    let t0 = last.time;
    let dof = last.dof.min(3);
    // The station's axes by name and in their units, once its profile came.
    let name = |i: usize| {
        card.axes
            .get(i)
            .map_or_else(|| format!("axis {i}"), |(n, _)| n.clone())
    };
    let rotary: Vec<bool> = (0..dof)
        .map(|i| card.axes.get(i).is_some_and(|(_, r)| *r))
        .collect();
    let unit = |linear: &'static str, angular: &'static str| {
        if card.axes.is_empty() {
            format!("{linear} or {angular}")
        } else if rotary.iter().all(|r| *r) {
            angular.to_owned()
        } else if rotary.iter().any(|r| *r) {
            format!("{linear} or {angular}")
        } else {
            linear.to_owned()
        }
    };
    let titled = |id: &str, unit: String| phrase(language, &Phrase::new(id).words("unit", unit));
    for (k, (title, pick)) in [
        (
            titled("ward-position", unit("m", "rad")),
            &(|p: &crate::ward::TracePoint, i: usize| p.position[i])
                as &dyn Fn(&crate::ward::TracePoint, usize) -> f64,
        ),
        (titled("ward-force", unit("N", "N·m")), &|p, i| p.force[i]),
    ]
    .into_iter()
    .enumerate()
    {
        ui.label(RichText::new(&title).size(16.0));
        // The plot's id stays the same whatever the language.
        Plot::new((card.id.as_str(), k))
            .height(120.0)
            .legend(Legend::default())
            .allow_scroll(false)
            .x_axis_label("s")
            .show(ui, |plot| {
                for i in 0..dof {
                    let points: PlotPoints<'static> = card
                        .trace
                        .iter()
                        .map(|p| [p.time - t0, pick(p, i)])
                        .collect();
                    plot.line(Line::new(name(i), points));
                }
            });
    }
    ui.label(
        RichText::new(tr(language, "ward-events"))
            .size(16.0)
            .strong(),
    );
    egui::ScrollArea::vertical()
        .max_height(140.0)
        .stick_to_bottom(true)
        .show(ui, |ui| {
            if card.log.is_empty() {
                ui.label(tr(language, "ward-no-events"));
            }
            for line in &card.log {
                ui.label(line);
            }
        });
}

pub(crate) fn session_lines(
    ui: &mut egui::Ui,
    p: &rehab_device::protocol::SessionSummaryMsg,
    language: Language,
) {
    let say = |p: Phrase| phrase(language, &p);
    let patient = Phrase::new("ward-patient").words("patient", &p.patient);
    ui.label(RichText::new(say(patient)).size(18.0));
    if p.activity == "idle" {
        ui.label(RichText::new(tr(language, "ward-no-exercise")).size(16.0));
        return;
    }
    // The exercise and the activity as the station names them (a preset, `playing`).
    let line = Phrase::new("ward-exercise-line")
        .words("exercise", &p.exercise)
        .words("activity", &p.activity)
        .number("minutes", (p.elapsed / 60.0).floor(), 0)
        .words("seconds", format!("{:02.0}", p.elapsed % 60.0));
    ui.label(RichText::new(say(line)).size(16.0));
    if p.total > 0 {
        ui.add(
            egui::ProgressBar::new(p.done as f32 / p.total as f32)
                .desired_width(ui.available_width())
                .desired_height(18.0)
                .text(say(Phrase::new("progress-of")
                    .count("done", p.done)
                    .count("total", p.total))),
        );
    }
    if p.idle_alert {
        ui.label(
            RichText::new(tr(language, "ward-patient-idle"))
                .size(16.0)
                .color(Color32::from_rgb(200, 120, 0)),
        );
    }
}
