//! Parts of each frame around the patient view: the keys, the console panel at the side, and the
//! window tests' hooks (screenshots, quit after).

use super::*;

impl RehabApp {
    /// The keyboard: space is the emergency stop, F2 the console, F3 the ward (with
    /// `--ward-console`), F4 the console in its own window or beside the game, F11 full screen,
    /// M a via point while teaching (unless typing into a field).
    pub(super) fn keys(&mut self, ctx: &egui::Context) {
        let (space, f2, f3, f4, f11, mark) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::F2),
                i.key_pressed(egui::Key::F3),
                i.key_pressed(egui::Key::F4),
                i.key_pressed(egui::Key::F11),
                i.key_pressed(egui::Key::M),
            )
        });
        if f4 {
            self.layout.console_window = !self.layout.console_window;
        }
        if f3 && let Some(ward) = self.ward.as_mut() {
            ward.toggle();
        }
        // M marks a via point while teaching (unless typing into a field).
        if mark
            && !ctx.egui_wants_keyboard_input()
            && self
                .snapshot
                .as_ref()
                .is_some_and(|s| s.game == Some(GameKind::Teach))
        {
            self.act(ConsoleAction::MarkViaPoint);
        }
        if space {
            self.act(ConsoleAction::EmergencyStop);
        }
        if f2 {
            self.show_console = !self.show_console;
        }
        if f11 {
            self.options.fullscreen = !self.options.fullscreen;
            ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(self.options.fullscreen));
        }
    }

    /// The therapist's console at the side (with the assistant's alert above it), or in a
    /// window of its own ([`super::console_window`]).
    pub(super) fn console_panel(&mut self, ui: &mut egui::Ui) {
        if !self.show_console {
            return;
        }
        if self.layout.console_window {
            let ctx = ui.ctx().clone();
            self.console_in_its_window(&ctx);
            return;
        }
        let side = if self.left_handed_view {
            egui::Panel::left("console")
        } else {
            egui::Panel::right("console")
        };
        let (frame, fill) = self.opaque_panel(egui::Frame::side_top_panel(ui.style()), ui);
        let actions = side
            .frame(frame)
            .resizable(true)
            .default_size(460.0)
            .show(ui, |ui| {
                paint_panel_fill(ui, fill);
                self.console_contents(ui)
            })
            .inner;
        // What the console's panels asked of the records, after the drawing.
        self.console.apply_requests();
        for a in actions {
            self.act(a);
        }
    }

    /// The console's panel `frame` and its fill: with the scene renderer registered, egui's
    /// fill is left transparent and [`paint_panel_fill`] draws it opaque with the renderer's
    /// `FillCallback` — on a CPU rasteriser egui's blended fill of the panel was most of what the
    /// console cost a frame (BENCHMARKS.md, issue 22).
    pub(super) fn opaque_panel(
        &self,
        frame: egui::Frame,
        ui: &egui::Ui,
    ) -> (egui::Frame, Option<(Color32, egui::Margin)>) {
        if self.opaque_fills {
            let fill = (ui.visuals().panel_fill, frame.inner_margin);
            (frame.fill(Color32::TRANSPARENT), Some(fill))
        } else {
            (frame, None)
        }
    }

    /// What the console shows, beside the game or in its own window: the assistant's alert, the
    /// ward's line, the console itself.
    pub(super) fn console_contents(&mut self, ui: &mut egui::Ui) -> Vec<ConsoleAction> {
        let language = self.console.language;
        let tr = |id: &str| crate::ui::tr(language, id);
        if let Some(alert) = self.assistant_alert.clone() {
            let alert = rehab_games::language::Phrase::new("console-assistant-alert")
                .words("alert", rehab_games::language::phrase(language, &alert));
            egui::Frame::default()
                .fill(Color32::from_rgb(250, 225, 200))
                .inner_margin(6.0)
                .show(ui, |ui| {
                    ui.label(
                        RichText::new(rehab_games::language::phrase(language, &alert))
                            .strong()
                            .color(Color32::from_rgb(150, 40, 0)),
                    );
                    if ui.button(tr("console-acknowledge")).clicked() {
                        self.assistant_alert = None;
                    }
                });
        }
        if let Some(ward) = self.ward.as_mut() {
            let now = ui.ctx().input(|i| i.time);
            ward.console_line(ui, now, self.console.language);
            ui.separator();
        }
        let own = self.layout.console_window;
        let label = tr(if own {
            "console-beside-game"
        } else {
            "console-own-window"
        });
        if ui.button(label).clicked() {
            self.layout.console_window = !own;
        }
        egui::ScrollArea::vertical()
            .id_salt("console scroll")
            .show(ui, |ui| self.console.ui(ui))
            .inner
    }

    /// Window tests: a screenshot while playing, one once the game is over, then quit
    /// (`--screenshot-dir`, `--quit-after`).
    pub(super) fn test_hooks(&mut self, ctx: &egui::Context, now: f64) {
        // Window tests: a screenshot while playing, one once the game is over, then quit.
        if let Some(dir) = self.options.screenshot_dir.clone() {
            // Early in the first reach: the hand is still near the centre, so neither it nor the
            // patient's arm hides the first target (4 s in, they covered all but a pixel of it in
            // CI; 1.5 s in, the healthy virtual patient's hand already covers half of it).
            let playing_for = self.snapshot.as_ref().map_or(0.0, |s| s.time);
            if self.screenshot_dir_shots == 0 && self.console_running() && playing_for > 0.5 {
                self.screenshot_dir_shots = 1;
                request_screenshot(ctx, dir.join("playing.png"), false);
            }
            if let Some(done_at) = self.done_seen_at
                && now - done_at > 1.0
                && self.screenshot_dir_shots < 2
            {
                self.screenshot_dir_shots = 2;
                request_screenshot(ctx, dir.join("done.png"), true);
            }
        }
        if let Some(q) = self.options.quit_after
            && now - self.started_at > q
        {
            tracing::warn!(seconds = q, "quitting after --quit-after");
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

/// Fills the panel `ui` is the inside of (its inner margin around it) with an opaque colour,
/// before anything else in it is drawn ([`RehabApp::opaque_panel`]).
pub(super) fn paint_panel_fill(ui: &egui::Ui, fill: Option<(Color32, egui::Margin)>) {
    if let Some((colour, margin)) = fill {
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            ui.max_rect() + margin,
            crate::render::FillCallback { colour },
        ));
    }
}
