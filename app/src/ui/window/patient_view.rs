//! The patient's screen: the headline and STOP button, what the robot is doing, the progress and
//! the assistant's words, the 3D scene (the mouse as the hand) and the view choice.

use super::*;
use crate::patient::decoration::DecorationState;
use crate::ui::console::PatientViewStyle;
use crate::ui::tr;

impl RehabApp {
    /// The patient's screen: the headline with the STOP button, what the robot is doing, the
    /// progress and the assistant's words, the scene (the mouse as the hand), the view choice.
    pub(super) fn patient_view(&mut self, ui: &mut egui::Ui) {
        if self.console.view_style.high_contrast {
            ui.visuals_mut().override_text_color = Some(self.console.view_style.text());
        }
        let snapshot = self.snapshot.clone();
        self.headline_ui(ui, snapshot.as_ref());
        if !self.status_ui(ui, snapshot.as_ref()) {
            return;
        }
        self.scene_ui(ui, snapshot.as_ref());
        let language = self.console.view_style.language;
        // Wrapped where the view is narrow (the patient's half of an 800×600 window, Italian's
        // longer names); its height tells the scene next frame how much room to leave.
        let row = ui.horizontal_wrapped(|ui| {
            ui.label(tr(language, "view-choice"));
            for (p, name) in [
                (None, tr(language, "view-game")),
                (Some(CameraPreset::Top), tr(language, "view-top")),
                (
                    Some(CameraPreset::Perspective),
                    tr(language, "view-perspective"),
                ),
                (
                    Some(CameraPreset::FirstPerson),
                    tr(language, "view-first-person"),
                ),
                (
                    Some(CameraPreset::ThirdPerson),
                    tr(language, "view-third-person"),
                ),
            ] {
                ui.selectable_value(&mut self.camera, p, name);
            }
            ui.checkbox(
                &mut self.left_handed_view,
                tr(language, "view-console-left"),
            );
        });
        self.view_row_height = row.response.rect.height();
    }

    /// The game's first line of text (or the welcome) and the STOP button.
    pub(super) fn headline_ui(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        let language = self.console.view_style.language;
        let text = snapshot.and_then(|s| s.scene.text.first()).map_or_else(
            || tr(language, "patient-welcome"),
            |p| rehab_games::language::phrase(language, p),
        );
        if headline(ui, &text, &self.console.view_style) {
            self.act(ConsoleAction::EmergencyStop);
        }
    }

    /// The connection, the robot's state, the progress and the assistant's line; `false` when
    /// the robot is not connected (nothing else to show).
    pub(super) fn status_ui(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) -> bool {
        let style = self.console.view_style;
        let language = style.language;
        let big = |id: &str| {
            RichText::new(tr(language, id))
                .size(style.size(34.0))
                .strong()
        };
        let stopped = self.status.as_ref().is_some_and(|s| s.state.is_stopped());
        if let Some(e) = &self.error {
            ui.label(big("robot-not-connected").color(style.warning()));
            ui.label(RichText::new(e).size(style.size(18.0)).color(style.text()));
            if ui
                .button(RichText::new(tr(language, "try-again")).size(style.size(24.0)))
                .clicked()
            {
                let ctx = ui.ctx().clone();
                self.connect(&ctx);
            }
            return false;
        }
        if stopped {
            ui.label(big("stopped-rest").color(style.warning()));
        } else if self.console.device.state_age > 0.5 && self.running.is_some() {
            ui.label(big("robot-not-answering").color(style.warning()));
        }
        if let Some(s) = snapshot {
            let (done, total) = s.progress;
            if total > 0 {
                ui.horizontal(|ui| {
                    ui.label(
                        RichText::new(rehab_games::language::phrase(
                            language,
                            &rehab_games::language::Phrase::new("progress-of")
                                .count("done", done)
                                .count("total", total),
                        ))
                        .size(style.size(26.0))
                        .color(style.text()),
                    );
                    ui.add(
                        egui::ProgressBar::new(done as f32 / total as f32)
                            .desired_height(style.size(22.0))
                            .fill(Color32::from_rgb(60, 150, 90)),
                    );
                });
            }
            for line in s.scene.text.iter().skip(1) {
                ui.label(
                    RichText::new(rehab_games::language::phrase(language, line))
                        .size(style.size(24.0))
                        .color(style.text()),
                );
            }
        }
        let now = ui.input(|i| i.time);
        if let Some((line, until)) = &self.assistant_line {
            if now < *until {
                ui.label(
                    RichText::new(line)
                        .size(style.size(26.0))
                        .italics()
                        .color(style.assistant()),
                );
            } else {
                self.assistant_line = None;
            }
        }
        true
    }

    /// The 3D scene in the rest of the view; a mouse drag in the top view moves the hand.
    pub(super) fn scene_ui(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        // The view choice's row stays on screen below the scene.
        let mut rect = ui.available_rect_before_wrap();
        let one_row = ui.spacing().interact_size.y;
        let row = self.view_row_height.max(one_row) + 2.0 * ui.spacing().item_spacing.y;
        rect.max.y = (rect.max.y - row).max(rect.min.y + 16.0);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let span = tracing::trace_span!(target: "rehab_app::frame", "frame.scene_build").entered();
        let scene = self.decorated_scene(snapshot);
        let preset = self.camera.unwrap_or(scene.camera);
        let scene = scene.with_room(preset);
        drop(span);
        let camera = Camera::for_scene(preset, &scene);
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            (rect.width() * ppp).round().max(16.0) as u32,
            (rect.height() * ppp).round().max(16.0) as u32,
        ];
        // Mouse drag as the hand (when the virtual patient does not play), in the top view: the
        // point under the pointer becomes the patient's target (a spring pulls the handle);
        // with Shift held, vertical mouse movement lifts or lowers the hand instead.
        if !response.dragged() {
            self.mouse_target = None;
        }
        if response.dragged()
            && let (Some(pos), Some(s), Some(r)) =
                (response.interact_pointer_pos(), snapshot, &self.running)
            && preset == CameraPreset::Top
            && let Some(h) = camera.orthographic_half_height
        {
            let aspect = f64::from(rect.width()) / f64::from(rect.height());
            let metres_per_point = 2.0 * h / f64::from(rect.height());
            let target = self.mouse_target.get_or_insert(s.hand.position);
            if ui.input(|i| i.modifiers.shift) {
                target[2] -= f64::from(response.drag_delta().y) * metres_per_point;
            } else {
                let u = f64::from((pos.x - rect.center().x) / (rect.width() / 2.0));
                let v = f64::from((rect.center().y - pos.y) / (rect.height() / 2.0));
                target[0] = camera.target[0] + u * h * aspect;
                target[1] = camera.target[1] + v * h;
            }
            let _ = r.link.client.patient_target(&*target, Some(0.15));
        }
        let arrow = self
            .console
            .sound
            .neglect
            .and_then(|side| neglect_arrow(&scene, &camera, rect, side));
        if !self.options.no_scene {
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                rect,
                SceneCallback {
                    scene: Arc::new(scene),
                    camera,
                    size,
                },
            ));
        }
        if let Some((tip, outward)) = arrow {
            draw_arrow(ui.painter(), tip, outward);
        }
    }

    /// The game's scene with the arm, NeReBot's wires (a wire-driven robot) and the force arrow
    /// at the hand, as the replay draws it (`patient::decoration::SceneDecoration`); the room at rest
    /// without a game.
    pub(super) fn decorated_scene(&self, snapshot: Option<&Snapshot>) -> Scene {
        let Some(s) = snapshot else {
            return Scene::idle([0.0; 3]);
        };
        let state = DecorationState {
            hand: s.hand.position,
            rendered_force: s.rendered_force,
            motor_force: s.motor_force,
            arm: s.arm.map(|a| a.segments),
        };
        if s.game.is_none() || s.scene.items.is_empty() {
            return self
                .decoration
                .decorate(Scene::idle(s.hand.position), &state, false);
        }
        self.decoration.decorate((*s.scene).clone(), &state, true)
    }
}

/// The neglect cue (003 §1.3): where a target waiting on the patient's neglected `side` of the
/// scene lies, an arrow at that edge of `rect`, at the target's height on the screen, pointing
/// out towards it: its tip and its direction (−1 left, 1 right). `None` when no target waits on
/// that side.
pub(crate) fn neglect_arrow(
    scene: &Scene,
    camera: &Camera,
    rect: egui::Rect,
    side: rehab_games::body::Side,
) -> Option<(egui::Pos2, f32)> {
    let offset = scene.target_offset_x()?;
    if !crate::live::haptic::on_side(offset, side) {
        return None;
    }
    let p = scene.waiting_target()?.position;
    let aspect = f64::from(rect.width() / rect.height().max(1.0));
    let clip = camera.view_projection(aspect)
        * nalgebra::Vector4::new(p[0] as f32, p[1] as f32, p[2] as f32, 1.0);
    let y = if clip.w.abs() > 1e-6 {
        rect.center().y - clip.y / clip.w * rect.height() / 2.0
    } else {
        rect.center().y
    };
    let y = y.clamp(rect.top() + ARROW_SIZE, rect.bottom() - ARROW_SIZE);
    Some(match side {
        rehab_games::body::Side::Left => (egui::pos2(rect.left() + 8.0, y), -1.0),
        rehab_games::body::Side::Right => (egui::pos2(rect.right() - 8.0, y), 1.0),
    })
}

/// The neglect arrow's length, points.
const ARROW_SIZE: f32 = 56.0;

/// A large, high-contrast arrow with its tip at `tip`, pointing along `outward` (±1 in x).
fn draw_arrow(painter: &egui::Painter, tip: egui::Pos2, outward: f32) {
    let back = tip.x - outward * ARROW_SIZE;
    let head = tip.x - outward * ARROW_SIZE * 0.55;
    let (half, shaft) = (ARROW_SIZE * 0.45, ARROW_SIZE * 0.18);
    let points = vec![
        tip,
        egui::pos2(head, tip.y - half),
        egui::pos2(head, tip.y - shaft),
        egui::pos2(back, tip.y - shaft),
        egui::pos2(back, tip.y + shaft),
        egui::pos2(head, tip.y + shaft),
        egui::pos2(head, tip.y + half),
    ];
    painter.add(egui::Shape::convex_polygon(
        points,
        Color32::from_rgb(242, 140, 30),
        egui::Stroke::new(3.0, Color32::WHITE),
    ));
}

/// Below this width (points) the STOP button takes a row of its own above the headline.
const NARROW_VIEW: f32 = 560.0;

/// The headline and the STOP button: the button first, on the right, so it always has its place;
/// the headline wraps in the width left (never under the button), or, in a narrow view (the
/// console beside the game on a small screen), on its own rows below the button, smaller. True
/// when STOP was pressed.
pub(crate) fn headline(ui: &mut egui::Ui, text: &str, style: &PatientViewStyle) -> bool {
    let stop = |ui: &mut egui::Ui| {
        let button = egui::Button::new(
            RichText::new(format!("  {}  ", tr(style.language, "emergency-stop")))
                .size(style.size(34.0))
                .strong()
                .color(Color32::WHITE),
        )
        .fill(Color32::from_rgb(190, 30, 30))
        .stroke(if style.high_contrast {
            egui::Stroke::new(3.0, Color32::WHITE)
        } else {
            egui::Stroke::NONE
        })
        .min_size(egui::vec2(180.0, 64.0) * style.text_scale.clamp(1.0, 2.0));
        ui.add(button)
            .on_hover_text(tr(style.language, "emergency-stop-hint"))
            .clicked()
    };
    let line = |ui: &mut egui::Ui, size: f32| {
        ui.add(
            egui::Label::new(
                RichText::new(text)
                    .size(style.size(size))
                    .strong()
                    .color(style.text()),
            )
            .wrap(),
        );
    };
    let mut stop_pressed = false;
    if ui.available_width() < NARROW_VIEW * style.text_scale.max(1.0) {
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Min), |ui| {
            stop_pressed = stop(ui);
        });
        line(ui, 24.0);
        return stop_pressed;
    }
    ui.with_layout(egui::Layout::right_to_left(egui::Align::Min), |ui| {
        stop_pressed = stop(ui);
        ui.with_layout(egui::Layout::left_to_right(egui::Align::Min), |ui| {
            line(ui, 34.0);
        });
    });
    stop_pressed
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use rehab_games::scene::{Colour, SceneItem, Shape};

    #[test]
    fn a_target_on_the_neglected_side_gets_an_arrow_at_that_edge() {
        use rehab_games::body::Side;
        let item = |name: &str, x: f64, colour| SceneItem {
            name: name.into(),
            shape: Shape::Sphere { radius: 0.01 },
            position: [x, 0.1, 0.0],
            colour,
            material: Default::default(),
        };
        let scene = Scene {
            items: vec![
                item("target_W", -0.14, Colour::TARGET),
                item("target_E", 0.14, Colour::INACTIVE),
                item("centre", 0.0, Colour::INACTIVE),
            ],
            camera: CameraPreset::Top,
            ..Scene::default()
        };
        let mut scene = scene;
        // The others lie nearer: the target is above the middle of the view.
        scene.items[1].position[1] = 0.0;
        scene.items[2].position[1] = 0.0;
        let camera = Camera::for_scene(CameraPreset::Top, &scene);
        let rect = egui::Rect::from_min_size(egui::pos2(100.0, 50.0), egui::vec2(800.0, 500.0));
        let (tip, outward) = neglect_arrow(&scene, &camera, rect, Side::Left).unwrap();
        assert_eq!(outward, -1.0);
        assert!(tip.x < rect.left() + 20.0, "{tip:?}");
        // At the target's height: above the middle (y forward is up on the screen).
        assert!(tip.y < rect.center().y, "{tip:?}");
        assert_eq!(neglect_arrow(&scene, &camera, rect, Side::Right), None);
        // A target in the middle is on neither side.
        let mut middle = scene.clone();
        middle.items[0].position[0] = 0.0;
        middle
            .items
            .push(item("target_W2", -0.14, Colour::INACTIVE));
        assert_eq!(neglect_arrow(&middle, &camera, rect, Side::Left), None);
    }

    #[test]
    fn the_headline_never_runs_under_the_stop_button() {
        let long = "Move the ball to the yellow target, then back to the centre, and keep going";
        // The whole window, and the patient's half of it beside the console at 800×600, at every
        // text size, in both colour schemes.
        let styles = PatientViewStyle::TEXT_SCALES.map(|(text_scale, _)| PatientViewStyle {
            text_scale,
            high_contrast: text_scale > 1.2,
            ..PatientViewStyle::default()
        });
        for (style, (w, h)) in styles.iter().flat_map(|s| {
            [
                (340.0, 600.0),
                (800.0, 600.0),
                (1280.0, 720.0),
                (1920.0, 1080.0),
            ]
            .map(|size| (s, size))
        }) {
            let welcome = tr(style.language, "patient-welcome");
            for text in [welcome.as_str(), long] {
                let mut harness = Harness::builder()
                    .with_size(egui::vec2(w, h))
                    .build_ui(|ui| {
                        headline(ui, text, style);
                    });
                harness.run();
                let stop = harness.get_by_label("  STOP  ").rect();
                let line = harness.get_by_label(text).rect();
                assert!(
                    !line.intersects(stop) && line.min.x >= 0.0 && line.max.x <= w,
                    "{w}×{h} at {style:?}: the headline {line:?} overlaps STOP {stop:?} or leaves \
                     the view"
                );
                assert!(
                    stop.max.x <= w && stop.min.x >= 0.0,
                    "{w}×{h} at {style:?}: STOP {stop:?} off screen"
                );
            }
        }
    }
}
