//! The ward view's windows: its own (`rehab ward view`, [`WardApp`]) and inside the bedside
//! app's console ([`WardConsole`]).
//!
//! The ward view inside the bedside app's console (`rehab --ward-console CONSOLE.json5`): a
//! therapist at one bed watches the whole ward from its console. The console's side panel shows
//! one line (how many stations, how many need attention, flashing red while one alarms) and a
//! button; the full ward view opens in a window of its own over the patient view (F3), placed
//! below the patient view's headline and STOP button so they stay in sight. The
//! ward's alarms sound whether the window is open or not.

use crate::ui::ward_view::{WardAction, WardView};
use crate::ward::Attention;
use egui::{Color32, RichText};

/// The ward view of a bedside console.
pub struct WardConsole {
    view: WardView,
    /// Whether the ward's window is open.
    pub open: bool,
}

impl WardConsole {
    /// The console's ward view, closed.
    pub fn new(view: WardView) -> Self {
        Self { view, open: false }
    }

    /// The view.
    pub fn view(&self) -> &WardView {
        &self.view
    }

    /// Opens or closes the ward's window (F3).
    pub fn toggle(&mut self) {
        self.open = !self.open;
    }

    /// Takes in what came from the ward and sounds its alarms: once a frame, whether the console
    /// and the ward's window are shown or not.
    pub fn poll(&mut self, now: f64) {
        self.view.poll(now);
    }

    /// The line in the console's panel, in the console's `language` (the ward's window speaks it
    /// too): the ward at a glance and the button that opens it.
    pub fn console_line(
        &mut self,
        ui: &mut egui::Ui,
        now: f64,
        language: rehab_games::language::Language,
    ) {
        use crate::ui::tr;
        use rehab_games::language::{Phrase, phrase};
        self.view.language = language;
        let board = self.view.board();
        let cards = board.cards(now);
        let needing = cards
            .iter()
            .filter(|c| !matches!(c.attention(now), Attention::Playing | Attention::Quiet))
            .count();
        let alarming = !board.alarming(now).is_empty();
        let flash_on = (now * 2.0).floor() as i64 % 2 == 0;
        let text = match (board.linked(), needing) {
            (false, _) => tr(language, "ward-line-not-linked"),
            (true, 0) => phrase(
                language,
                &Phrase::new("ward-line-all-well").count("stations", cards.len()),
            ),
            (true, n) => phrase(
                language,
                &Phrase::new("ward-line-attention")
                    .count("stations", cards.len())
                    .count("needing", n),
            ),
        };
        let colour = if !board.linked() || (alarming && flash_on) {
            Color32::from_rgb(200, 20, 20)
        } else if needing > 0 {
            Color32::from_rgb(190, 110, 0)
        } else {
            Color32::from_rgb(40, 120, 60)
        };
        ui.horizontal(|ui| {
            ui.label(RichText::new(text).strong().color(colour));
            let label = if self.open {
                "ward-close-window"
            } else {
                "ward-open-window"
            };
            if ui.button(tr(language, label)).clicked() {
                self.toggle();
            }
        });
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(250));
    }

    /// The ward's window, when open; returns what was clicked in it (already sent).
    pub fn window(&mut self, ctx: &egui::Context, now: f64) -> Vec<WardAction> {
        let mut open = self.open;
        let mut actions = Vec::new();
        egui::Window::new("Ward")
            .id(egui::Id::unique("ward console window"))
            .open(&mut open)
            // Below the patient view's headline and its STOP button, which stay in sight.
            .default_pos([12.0, 110.0])
            .default_size([800.0, 560.0])
            .resizable(true)
            .show(ctx, |ui| actions = self.view.draw(ui, now));
        self.open = open;
        actions
    }
}

/// The ward view as an eframe app (`rehab ward view`).
pub struct WardApp {
    view: WardView,
    quit_after: Option<f64>,
    screenshot: Option<std::path::PathBuf>,
    shot_taken: bool,
}

impl WardApp {
    /// A window on `view`; closes after `quit_after` s, saving a screenshot to `screenshot` first.
    pub fn new(
        view: WardView,
        quit_after: Option<f64>,
        screenshot: Option<std::path::PathBuf>,
    ) -> Self {
        Self {
            view,
            quit_after,
            screenshot,
            shot_taken: false,
        }
    }
}

impl eframe::App for WardApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let ctx = &ctx;
        let now = ctx.input(|i| i.time);
        egui::CentralPanel::default().show(ui, |ui| {
            self.view.ui(ui, now);
        });
        if let Some(q) = self.quit_after
            && now >= q
        {
            match self.screenshot.clone() {
                Some(path) if !self.shot_taken => {
                    self.shot_taken = true;
                    crate::ui::window::request_screenshot(ctx, path, true);
                }
                Some(_) => {}
                None => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
            }
        }
    }
}
