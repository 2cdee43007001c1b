//! The console's live plots: position, velocity and forces of the last seconds, fed by the app.

use super::*;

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

    pub(super) fn plots(&self, ui: &mut Ui) {
        use egui_plot::{Legend, Line, Plot, PlotPoints};
        let t0 = self.plot.back().map_or(0.0, |p| p.time);
        let series = |f: &dyn Fn(&PlotPoint) -> f64| -> PlotPoints<'static> {
            self.plot.iter().map(|p| [p.time - t0, f(p)]).collect()
        };
        let height = 110.0;
        // The connected device's axes (the first three, as the hand has), by name, in their
        // units; x, y, z in m before a device is connected.
        let (names, rotary): (Vec<String>, bool) = match &self.device_profile {
            Some(p) => (
                p.axes.iter().take(3).map(|a| a.name.clone()).collect(),
                p.axes
                    .iter()
                    .take(3)
                    .all(|a| a.kind == rehab_device::profile::AxisKind::Rotary),
            ),
            None => (vec!["x".into(), "y".into(), "z".into()], false),
        };
        let (length, speed, force) = if rotary {
            ("rad", "rad/s", "N·m")
        } else {
            ("m", "m/s", "N")
        };
        for (title, unit, pick) in [
            (
                "Position",
                length,
                [
                    &(|p: &PlotPoint| p.position[0]) as &dyn Fn(&PlotPoint) -> f64,
                    &|p: &PlotPoint| p.position[1],
                    &|p: &PlotPoint| p.position[2],
                ],
            ),
            (
                "Velocity",
                speed,
                [
                    &(|p: &PlotPoint| p.velocity[0]) as &dyn Fn(&PlotPoint) -> f64,
                    &|p: &PlotPoint| p.velocity[1],
                    &|p: &PlotPoint| p.velocity[2],
                ],
            ),
            (
                "Measured force",
                force,
                [
                    &(|p: &PlotPoint| p.measured_force[0]) as &dyn Fn(&PlotPoint) -> f64,
                    &|p: &PlotPoint| p.measured_force[1],
                    &|p: &PlotPoint| p.measured_force[2],
                ],
            ),
            (
                "Coupling force",
                force,
                [
                    &(|p: &PlotPoint| p.rendered_force[0]) as &dyn Fn(&PlotPoint) -> f64,
                    &|p: &PlotPoint| p.rendered_force[1],
                    &|p: &PlotPoint| p.rendered_force[2],
                ],
            ),
        ] {
            ui.label(format!("{title} [{unit}]"));
            Plot::new(title)
                .height(height)
                .legend(Legend::default())
                .allow_scroll(false)
                .show(ui, |plot| {
                    for (axis, f) in names.iter().zip(pick) {
                        plot.line(Line::new(axis.as_str(), series(f)));
                    }
                });
        }
    }
}
