//! The console on a second screen: with `--console-window` (or F4, or the console's own button)
//! the therapist's console is a window of its own (an egui viewport), so the patient's screen
//! shows only the game; closing it puts the console back beside the game. The space bar stops
//! the device from either window. Where each window went (its position and size, so the screen
//! it went to) is kept in the data directory's `window_layout.json` when the app ends, and
//! given back at the next start; a missing or unreadable file is a first start (said in the log).

use super::frame::paint_panel_fill;
use super::*;
use serde::{Deserialize, Serialize};

/// Where the windows were, in screen points.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowLayout {
    /// The console in a window of its own.
    pub console_window: bool,
    /// The console window's top-left corner.
    pub console_position: Option<[f32; 2]>,
    /// The console window's inner size.
    pub console_size: Option<[f32; 2]>,
    /// The patient's window's top-left corner.
    pub patient_position: Option<[f32; 2]>,
}

impl WindowLayout {
    /// The file in `data_dir`.
    pub fn path(data_dir: &std::path::Path) -> std::path::PathBuf {
        data_dir.join("window_layout.json")
    }

    /// The layout saved in `data_dir`, or the default one (a first start, or a file that does
    /// not read: logged with the file and why).
    pub fn load(data_dir: &std::path::Path) -> Self {
        let path = Self::path(data_dir);
        match std::fs::read_to_string(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Self::default(),
            Err(e) => {
                tracing::warn!(path = %path.display(), "the window layout does not read: {e}");
                Self::default()
            }
            Ok(text) => serde_json::from_str(&text).unwrap_or_else(|e| {
                tracing::warn!(path = %path.display(), "the window layout is not valid: {e}");
                Self::default()
            }),
        }
    }

    /// Writes it into `data_dir` (beside, then renamed).
    pub fn save(&self, data_dir: &std::path::Path) -> Result<(), String> {
        let path = Self::path(data_dir);
        let text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        std::fs::create_dir_all(data_dir).map_err(|e| format!("{}: {e}", data_dir.display()))?;
        let tmp = path.with_extension("json.partial");
        std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, &path).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The console window's viewport.
fn console_viewport() -> egui::ViewportId {
    egui::ViewportId::from_hash_of("therapist console")
}

/// The console window's title (what a window manager, and the window test, find it by).
pub const CONSOLE_WINDOW_TITLE: &str = "rehab: therapist console";

impl RehabApp {
    /// The console in its own window (see the module); its actions are carried out after.
    pub(super) fn console_in_its_window(&mut self, ctx: &egui::Context) {
        let mut builder = egui::ViewportBuilder::default()
            .with_title(CONSOLE_WINDOW_TITLE)
            .with_inner_size(self.layout.console_size.unwrap_or([560.0, 760.0]));
        if let Some(p) = self.layout.console_position {
            builder = builder.with_position(p);
        }
        let actions = ctx.show_viewport_immediate(console_viewport(), builder, |ui, _class| {
            let (space, f4, closed, rect) = ui.ctx().input(|i| {
                (
                    i.key_pressed(egui::Key::Space),
                    i.key_pressed(egui::Key::F4),
                    i.viewport().close_requested(),
                    (i.viewport().outer_rect, i.viewport().inner_rect),
                )
            });
            if let (Some(outer), Some(inner)) = rect {
                self.layout.console_position = Some([outer.min.x, outer.min.y]);
                self.layout.console_size = Some([inner.width(), inner.height()]);
            }
            let mut actions = Vec::new();
            // The stop works from this window as from the patient's.
            if space && !ui.ctx().egui_wants_keyboard_input() {
                actions.push(ConsoleAction::EmergencyStop);
            }
            if closed || f4 {
                self.layout.console_window = false;
            }
            let (frame, fill) = self.opaque_panel(egui::Frame::central_panel(ui.style()), ui);
            let drawn = egui::CentralPanel::default()
                .frame(frame)
                .show(ui, |ui| {
                    paint_panel_fill(ui, fill);
                    self.console_contents(ui)
                })
                .inner;
            actions.extend(drawn);
            actions
        });
        self.console.apply_requests();
        for a in actions {
            self.act(a);
        }
    }

    /// Remembers where the patient's window is (for [`WindowLayout`]).
    pub(super) fn note_patient_window(&mut self, ctx: &egui::Context) {
        if let Some(outer) = ctx.input(|i| i.viewport().outer_rect) {
            self.layout.patient_position = Some([outer.min.x, outer.min.y]);
        }
    }

    /// Saves where the windows are, at the end.
    pub(super) fn save_layout(&self) {
        if let Err(e) = self.layout.save(&self.options.data_dir) {
            tracing::warn!("the window layout was not saved: {e}");
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_comes_back_as_it_was_saved_and_a_bad_file_is_a_first_start() {
        let dir = std::env::temp_dir().join(format!("rehab-layout-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(WindowLayout::load(&dir), WindowLayout::default());
        let layout = WindowLayout {
            console_window: true,
            console_position: Some([1920.0, 0.0]),
            console_size: Some([600.0, 900.0]),
            patient_position: Some([0.0, 0.0]),
        };
        layout.save(&dir).unwrap();
        assert_eq!(WindowLayout::load(&dir), layout);
        std::fs::write(WindowLayout::path(&dir), "{ not json").unwrap();
        assert_eq!(WindowLayout::load(&dir), WindowLayout::default());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
