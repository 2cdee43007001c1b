//! The therapist's ward view (`rehab ward view`): one card per station, most urgent first, a card
//! that flashes (and a spoken alarm) on a fault, a station that cannot be reached or a patient
//! the assistant finds idle, an e-stop per station and one for the whole ward.

use crate::ward::{Attention, StationCard, WardBoard, WardEvent, WardWatch};
use egui::{Color32, RichText};
use rehab_device::protocol::SessionAction;
use std::collections::BTreeSet;

/// Narrowest card, points: wide enough for a playing station's buttons on one line (STOP,
/// Pause, End); three to a row on a 1280-point screen, two beside a live view.
const CARD_MIN_WIDTH: f32 = 340.0;

/// What a click on the view asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WardAction {
    /// Stop station `id`'s robot.
    Stop(String),
    /// Stop every robot.
    StopAll,
    /// Ask station `id`'s app to start, pause, resume or end its session (after a confirmation).
    Session(String, SessionAction),
    /// Open (`true`) or close station `id`'s live plots and event log: while open the station
    /// sends its state, downsampled, through the router.
    Follow(String, bool),
}

/// The ward view's state.
pub struct WardView {
    board: WardBoard,
    watch: Option<WardWatch>,
    /// Who this console is (in the e-stops' log lines).
    pub who: String,
    /// The last thing a button did, for the status line.
    pub note: String,
    alarmed: BTreeSet<String>,
    speaker: Option<crate::ui::assistant::Speaker>,
    /// A session request waiting for the therapist's confirmation.
    confirm: Option<(String, SessionAction)>,
    /// The stations whose live plots and event log are open.
    followed: BTreeSet<String>,
}

impl WardView {
    /// A view fed by `watch` (none: fed by [`Self::apply`] only, as the tests do); `speak`:
    /// say the alarms aloud where espeak-ng is installed.
    pub fn new(watch: Option<WardWatch>, who: &str, speak: bool) -> Self {
        Self {
            board: WardBoard::default(),
            watch,
            who: who.to_owned(),
            note: String::new(),
            alarmed: BTreeSet::new(),
            confirm: None,
            followed: BTreeSet::new(),
            speaker: speak.then(crate::ui::assistant::Speaker::find).flatten(),
        }
    }

    /// Opens station `id`'s live view (as its card's button does).
    pub fn follow(&mut self, id: &str) {
        self.send(&WardAction::Follow(id.to_owned(), true));
    }

    /// Applies events from the ward at `now` (s).
    pub fn apply(&mut self, events: Vec<WardEvent>, now: f64) {
        for e in events {
            self.board.apply(e, now);
        }
    }

    /// The board.
    pub fn board(&self) -> &WardBoard {
        &self.board
    }

    /// Takes in what came from the ward and sounds the alarms of stations newly needing
    /// attention; each frame, whether the view is shown or not.
    pub fn poll(&mut self, now: f64) {
        if let Some(w) = &self.watch {
            let events = w.events();
            self.apply(events, now);
        }
        self.sound_alarms(now);
    }

    /// Takes in what came ([`Self::poll`]) and draws the view at `now` (s); returns what was
    /// clicked (already sent when linked).
    pub fn ui(&mut self, ui: &mut egui::Ui, now: f64) -> Vec<WardAction> {
        self.poll(now);
        self.draw(ui, now)
    }

    /// Draws the view at `now` (s) as the last [`Self::poll`] left it; returns what was clicked
    /// (already sent when linked).
    pub fn draw(&mut self, ui: &mut egui::Ui, now: f64) -> Vec<WardAction> {
        let mut actions = Vec::new();
        ui.horizontal(|ui| {
            let stations = self.board.cards(now).len();
            ui.heading(RichText::new(format!("Ward — {stations} stations")).size(28.0));
            let (text, colour) = if self.board.linked() {
                (
                    "linked to the ward's router",
                    Color32::from_rgb(40, 120, 60),
                )
            } else {
                (
                    "NOT linked to the ward's router",
                    Color32::from_rgb(190, 30, 30),
                )
            };
            ui.label(RichText::new(text).size(18.0).color(colour));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let stop_all = egui::Button::new(
                    RichText::new("STOP ALL ROBOTS")
                        .size(24.0)
                        .strong()
                        .color(Color32::WHITE),
                )
                .fill(Color32::from_rgb(200, 20, 20));
                if ui.add(stop_all).clicked() {
                    actions.push(WardAction::StopAll);
                }
            });
        });
        if !self.note.is_empty() {
            ui.label(RichText::new(&self.note).size(16.0));
        }
        ui.separator();
        // The cards, and at their right the followed stations' live views.
        let total = ui.available_width();
        let live = if self.followed.is_empty() {
            0.0
        } else {
            (total * 0.4).clamp(360.0, 520.0)
        };
        let height = ui.available_height();
        let top_down = egui::Layout::top_down(egui::Align::Min);
        ui.horizontal_top(|ui| {
            let cards = total - live - if live > 0.0 { 16.0 } else { 0.0 };
            ui.allocate_ui_with_layout(egui::vec2(cards, height), top_down, |ui| {
                ui.set_max_width(cards);
                self.cards_ui(ui, now, &mut actions);
            });
            if live > 0.0 {
                ui.separator();
                ui.allocate_ui_with_layout(egui::vec2(live, height), top_down, |ui| {
                    ui.set_max_width(live);
                    self.live_column(ui, &mut actions);
                });
            }
        });
        if let Some(action) = self.confirm_ui(ui) {
            actions.push(action);
        }
        for a in &actions {
            self.send(a);
        }
        // Flashing and staleness need frames even when nothing comes in.
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(250));
        actions
    }

    /// The cards, as many to a row as fit, sharing the width.
    fn cards_ui(&mut self, ui: &mut egui::Ui, now: f64, actions: &mut Vec<WardAction>) {
        let flash_on = (now * 2.0).floor() as i64 % 2 == 0;
        let gap = ui.spacing().item_spacing.x;
        let available = ui.available_width();
        let per_row = ((available + gap) / (CARD_MIN_WIDTH + 2.0 * CARD_MARGIN + gap))
            .floor()
            .max(1.0);
        let width = (available + gap) / per_row - gap - 2.0 * CARD_MARGIN;
        egui::ScrollArea::vertical()
            .id_salt("ward-cards")
            .show(ui, |ui| {
                // Rows of `per_row` cards (laid out here: a wrapping row does not wrap inside
                // a column narrower than the window).
                let cards = self.board.cards(now);
                for row in cards.chunks(per_row as usize) {
                    ui.horizontal_top(|ui| {
                        for card in row {
                            let followed = self.followed.contains(&card.id);
                            match card_ui(ui, card, now, flash_on, width, followed) {
                                Some(CardClick::Stop) => {
                                    actions.push(WardAction::Stop(card.id.clone()));
                                }
                                Some(CardClick::Session(a)) => {
                                    self.confirm = Some((card.id.clone(), a));
                                }
                                Some(CardClick::Follow(on)) => {
                                    actions.push(WardAction::Follow(card.id.clone(), on));
                                }
                                None => {}
                            }
                        }
                    });
                }
            });
    }

    /// The followed stations' live plots and event logs (each with its Close).
    fn live_column(&self, ui: &mut egui::Ui, actions: &mut Vec<WardAction>) {
        egui::ScrollArea::vertical()
            .id_salt("ward-live")
            .show(ui, |ui| {
                for id in &self.followed {
                    ui.horizontal(|ui| {
                        ui.label(RichText::new(format!("{id} — live")).size(22.0).strong());
                        if ui.button(RichText::new("Close").size(16.0)).clicked() {
                            actions.push(WardAction::Follow(id.clone(), false));
                        }
                    });
                    if let Some(card) = self.board.card(id) {
                        live_ui(ui, card);
                    }
                    ui.separator();
                }
            });
    }

    /// The confirmation of a pending session request; the request once confirmed.
    fn confirm_ui(&mut self, ui: &mut egui::Ui) -> Option<WardAction> {
        let (id, action) = self.confirm.clone()?;
        let verb = session_verb(action);
        let mut answer = None;
        let modal = egui::Modal::new(egui::Id::unique("ward-confirm")).show(ui.ctx(), |ui| {
            ui.label(RichText::new(format!("{verb} the session at {id}?")).size(22.0));
            ui.label("The station's own STOP always wins.");
            ui.horizontal(|ui| {
                if ui
                    .button(RichText::new(format!("Yes, {}", verb.to_lowercase())).size(20.0))
                    .clicked()
                {
                    answer = Some(true);
                }
                if ui.button(RichText::new("Cancel").size(20.0)).clicked() {
                    answer = Some(false);
                }
            });
        });
        if modal.should_close() && answer.is_none() {
            answer = Some(false);
        }
        match answer? {
            true => {
                self.confirm = None;
                Some(WardAction::Session(id, action))
            }
            false => {
                self.confirm = None;
                None
            }
        }
    }

    fn send(&mut self, action: &WardAction) {
        if let WardAction::Follow(id, on) = action {
            if *on {
                self.followed.insert(id.clone());
            } else {
                self.followed.remove(id);
            }
            if let Some(w) = &self.watch {
                w.follow(id, *on);
            }
            return;
        }
        let Some(w) = &self.watch else {
            self.note = "not linked to a ward: nothing sent".into();
            return;
        };
        let (what, result) = match action {
            WardAction::Stop(id) => (
                format!("STOP sent to {id}"),
                w.estop(id, &self.who, "ward view stop button"),
            ),
            WardAction::StopAll => (
                "STOP sent to every robot of the ward".to_owned(),
                w.estop_all(&self.who, "ward view stop-all button"),
            ),
            WardAction::Session(id, a) => (
                format!("{} asked of {id}", session_verb(*a)),
                w.session(id, *a, &self.who),
            ),
            WardAction::Follow(..) => return,
        };
        self.note = match result {
            Ok(()) => what,
            Err(e) => format!("{what} FAILED: {e}"),
        };
        tracing::warn!(note = %self.note, "ward view");
    }

    /// Says each station that starts alarming, once per alarm.
    fn sound_alarms(&mut self, now: f64) {
        let alarming: BTreeSet<String> = self
            .board
            .alarming(now)
            .into_iter()
            .map(str::to_owned)
            .collect();
        for id in alarming.difference(&self.alarmed) {
            let what = self
                .board
                .cards(now)
                .into_iter()
                .find(|c| &c.id == id)
                .map_or("needs you", |c| c.attention(now).describe());
            tracing::warn!(station = %id, what, "ward alarm");
            if let Some(s) = self.speaker.as_mut() {
                // The ward's words are English for now (not yet in the translation files).
                let voice = rehab_games::language::Language::English.voice();
                let _ = s.say(&format!("Station {id}: {what}"), voice);
            }
        }
        self.alarmed = alarming;
    }
}

/// What a click on a card asked for.
enum CardClick {
    Stop,
    Session(SessionAction),
    Follow(bool),
}

/// The word for a session request.
fn session_verb(action: SessionAction) -> &'static str {
    match action {
        SessionAction::Start => "Start",
        SessionAction::Pause => "Pause",
        SessionAction::Resume => "Resume",
        SessionAction::Stop => "End",
    }
}

/// A card's inner margin and border, points.
const CARD_MARGIN: f32 = 13.0;

/// Draws one card `width` wide; returns what was clicked on it.
fn card_ui(
    ui: &mut egui::Ui,
    card: &StationCard,
    now: f64,
    flash_on: bool,
    width: f32,
    followed: bool,
) -> Option<CardClick> {
    let attention = card.attention(now);
    let colour = match attention {
        Attention::Fault | Attention::Stopped => Color32::from_rgb(190, 30, 30),
        Attention::Unreachable => Color32::from_rgb(150, 90, 0),
        Attention::IdleAlert => Color32::from_rgb(200, 120, 0),
        Attention::Playing => Color32::from_rgb(40, 120, 60),
        Attention::Quiet => Color32::from_gray(90),
    };
    let fill = if attention.alarms() && flash_on {
        Color32::from_rgb(95, 30, 20)
    } else {
        ui.visuals().extreme_bg_color
    };
    let mut click = None;
    egui::Frame::group(ui.style())
        .fill(fill)
        .stroke(egui::Stroke::new(3.0, colour))
        .inner_margin(10.0)
        .show(ui, |ui| {
            ui.set_width(width);
            ui.vertical(|ui| {
                card_lines(ui, card, now, attention, colour, &mut click);
                let label = if followed {
                    "Close live view"
                } else {
                    "Live plots and events"
                };
                if ui.button(RichText::new(label).size(16.0)).clicked() {
                    click = Some(CardClick::Follow(!followed));
                }
            });
        });
    click
}

fn card_lines(
    ui: &mut egui::Ui,
    card: &StationCard,
    now: f64,
    attention: Attention,
    colour: Color32,
    click: &mut Option<CardClick>,
) {
    ui.horizontal(|ui| {
        ui.label(RichText::new(&card.id).size(26.0).strong());
        ui.label(
            RichText::new(attention.describe())
                .size(20.0)
                .strong()
                .color(colour),
        );
    });
    match &card.summary {
        Some(s) => {
            let state = s.state.to_string();
            let cause = if s.cause.is_empty() || s.cause == state || s.cause == "none" {
                String::new()
            } else {
                format!(" — {}", s.cause)
            };
            ui.label(RichText::new(format!("robot: {}{cause}", s.state)).size(16.0));
            match &s.session {
                Some(p) => session_lines(ui, p),
                None => {
                    ui.label(RichText::new("no app connected").size(16.0));
                }
            }
        }
        None => {
            ui.label(RichText::new("not heard from yet").size(16.0));
        }
    }
    if !card.reachable(now) && card.heard_at.is_finite() {
        ui.label(
            RichText::new(format!("last heard {:.0} s ago", now - card.heard_at))
                .size(16.0)
                .color(colour),
        );
    }
    let button = egui::Button::new(
        RichText::new(format!("STOP {}", card.id))
            .size(20.0)
            .strong()
            .color(Color32::WHITE),
    )
    .fill(Color32::from_rgb(200, 20, 20));
    ui.horizontal(|ui| {
        if ui.add(button).clicked() {
            *click = Some(CardClick::Stop);
        }
        if !card.reachable(now) {
            return;
        }
        let activity = card
            .summary
            .as_ref()
            .and_then(|s| s.session.as_ref())
            .map(|p| p.activity.as_str());
        let stopped = attention == Attention::Fault || attention == Attention::Stopped;
        let offered: &[SessionAction] = match activity {
            Some("playing" | "resting") => &[SessionAction::Pause, SessionAction::Stop],
            Some("paused") => &[SessionAction::Resume, SessionAction::Stop],
            Some(_) if !stopped => &[SessionAction::Start],
            _ => &[],
        };
        for a in offered {
            let label = RichText::new(format!("{} {}", session_verb(*a), card.id)).size(18.0);
            if ui.button(label).clicked() {
                *click = Some(CardClick::Session(*a));
            }
        }
    });
}

/// A followed station's live view: its position and the person's force over the last seconds
/// (downsampled at the station), and its event log.
fn live_ui(ui: &mut egui::Ui, card: &StationCard) {
    use egui_plot::{Legend, Line, Plot, PlotPoints};
    let Some(last) = card.trace.back() else {
        ui.label(RichText::new("waiting for the station's state…").size(16.0));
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
    for (title, pick) in [
        (
            format!("Position [{}]", unit("m", "rad")),
            &(|p: &crate::ward::TracePoint, i: usize| p.position[i])
                as &dyn Fn(&crate::ward::TracePoint, usize) -> f64,
        ),
        (
            format!("Person's force [{}]", unit("N", "N·m")),
            &|p, i| p.force[i],
        ),
    ] {
        ui.label(RichText::new(&title).size(16.0));
        Plot::new((card.id.as_str(), title.as_str()))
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
    ui.label(RichText::new("Events").size(16.0).strong());
    egui::ScrollArea::vertical()
        .max_height(140.0)
        .stick_to_bottom(true)
        .show(ui, |ui| {
            if card.log.is_empty() {
                ui.label("none since the view opened");
            }
            for line in &card.log {
                ui.label(line);
            }
        });
}

fn session_lines(ui: &mut egui::Ui, p: &rehab_device::protocol::SessionSummaryMsg) {
    ui.label(RichText::new(format!("patient {}", p.patient)).size(18.0));
    if p.activity == "idle" {
        ui.label(RichText::new("no exercise running").size(16.0));
        return;
    }
    ui.label(
        RichText::new(format!(
            "{} — {} — {:.0} min {:02.0} s",
            p.exercise,
            p.activity,
            (p.elapsed / 60.0).floor(),
            p.elapsed % 60.0
        ))
        .size(16.0),
    );
    if p.total > 0 {
        ui.add(
            egui::ProgressBar::new(p.done as f32 / p.total as f32)
                .desired_width(ui.available_width())
                .desired_height(18.0)
                .text(format!("{} of {}", p.done, p.total)),
        );
    }
    if p.idle_alert {
        ui.label(
            RichText::new("the patient has not moved for a while")
                .size(16.0)
                .color(Color32::from_rgb(200, 120, 0)),
        );
    }
}
