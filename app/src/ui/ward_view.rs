//! The therapist's ward view (`rehab ward view`): one card per station, most urgent first, a card
//! that flashes (and a spoken alarm) on a fault, a station that cannot be reached or a patient
//! the assistant finds idle, an e-stop per station and one for the whole ward.

use crate::ui::tr;
use crate::ui::ward_live::{live_ui, session_lines};
use crate::ward::{Attention, StationCard, WardBoard, WardEvent, WardWatch};
use egui::{Color32, RichText};
use rehab_device::protocol::SessionAction;
use rehab_games::language::{Language, Phrase, phrase};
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
    /// The language the view speaks (and says the alarms in).
    pub language: Language,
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
            language: Language::English,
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
        let language = self.language;
        ui.horizontal(|ui| {
            let stations = self.board.cards(now).len();
            let heading = Phrase::new("ward-heading").count("stations", stations);
            ui.heading(RichText::new(phrase(language, &heading)).size(28.0));
            let (text, colour) = if self.board.linked() {
                ("ward-linked", Color32::from_rgb(40, 120, 60))
            } else {
                ("ward-not-linked", Color32::from_rgb(190, 30, 30))
            };
            ui.label(RichText::new(tr(language, text)).size(18.0).color(colour));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let stop_all = egui::Button::new(
                    RichText::new(tr(language, "ward-stop-all"))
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
        let language = self.language;
        let gap = ui.spacing().item_spacing.x;
        let available = ui.available_width();
        let per_row = ((available + gap) / (CARD_MIN_WIDTH + 2.0 * CARD_MARGIN + gap))
            .floor()
            .max(1.0);
        let width = (available + gap) / per_row - gap - 2.0 * CARD_MARGIN;
        egui::ScrollArea::vertical()
            .id_salt("ward cards")
            .show(ui, |ui| {
                // Rows of `per_row` cards (laid out here: a wrapping row does not wrap inside
                // a column narrower than the window).
                let cards = self.board.cards(now);
                for row in cards.chunks(per_row as usize) {
                    ui.horizontal_top(|ui| {
                        for card in row {
                            let followed = self.followed.contains(&card.id);
                            match card_ui(ui, card, now, flash_on, width, followed, language) {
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
            .id_salt("ward live")
            .show(ui, |ui| {
                let language = self.language;
                for id in &self.followed {
                    ui.horizontal(|ui| {
                        let live = Phrase::new("ward-live").words("station", id);
                        ui.label(RichText::new(phrase(language, &live)).size(22.0).strong());
                        let close = RichText::new(tr(language, "ward-close")).size(16.0);
                        if ui.button(close).clicked() {
                            actions.push(WardAction::Follow(id.clone(), false));
                        }
                    });
                    if let Some(card) = self.board.card(id) {
                        live_ui(ui, card, language);
                    }
                    ui.separator();
                }
            });
    }

    /// The confirmation of a pending session request; the request once confirmed.
    fn confirm_ui(&mut self, ui: &mut egui::Ui) -> Option<WardAction> {
        let (id, action) = self.confirm.clone()?;
        let language = self.language;
        let (verb, lower) = session_verb(action);
        let mut answer = None;
        let modal = egui::Modal::new(egui::Id::unique("ward confirm")).show(ui.ctx(), |ui| {
            let question = Phrase::new("ward-confirm")
                .message("verb", verb)
                .words("station", &id);
            ui.label(RichText::new(phrase(language, &question)).size(22.0));
            ui.label(tr(language, "ward-station-stop-wins"));
            ui.horizontal(|ui| {
                let yes = Phrase::new("ward-yes").message("verb", lower);
                if ui
                    .button(RichText::new(phrase(language, &yes)).size(20.0))
                    .clicked()
                {
                    answer = Some(true);
                }
                if ui
                    .button(RichText::new(tr(language, "ward-cancel")).size(20.0))
                    .clicked()
                {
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
        let language = self.language;
        let Some(w) = &self.watch else {
            self.note = tr(language, "ward-nothing-sent");
            return;
        };
        let (what, result) = match action {
            WardAction::Stop(id) => (
                Phrase::new("ward-stop-sent").words("station", id),
                w.estop(id, &self.who, "ward view stop button"),
            ),
            WardAction::StopAll => (
                Phrase::new("ward-stop-all-sent"),
                w.estop_all(&self.who, "ward view stop-all button"),
            ),
            WardAction::Session(id, a) => (
                Phrase::new("ward-asked")
                    .message("verb", session_verb(*a).0)
                    .words("station", id),
                w.session(id, *a, &self.who),
            ),
            WardAction::Follow(..) => return,
        };
        let what = phrase(language, &what);
        self.note = match result {
            Ok(()) => what,
            Err(e) => phrase(
                language,
                &Phrase::new("ward-failed")
                    .words("what", what)
                    .words("why", e.to_string()),
            ),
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
            let attention = self
                .board
                .cards(now)
                .into_iter()
                .find(|c| &c.id == id)
                .map(|c| c.attention(now));
            let what = attention.map_or("needs you", Attention::describe);
            tracing::warn!(station = %id, what, "ward alarm");
            if let Some(s) = self.speaker.as_mut() {
                let language = self.language;
                let said = Phrase::new("ward-alarm-spoken")
                    .words("station", id)
                    .message(
                        "what",
                        attention.map_or("ward-needs-you", Attention::message_id),
                    );
                let _ = s.say(&phrase(language, &said), language.voice());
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

/// The words for a session request (message ids): as a button, and inside a sentence.
fn session_verb(action: SessionAction) -> (&'static str, &'static str) {
    match action {
        SessionAction::Start => ("ward-start", "ward-start-lower"),
        SessionAction::Pause => ("ward-pause", "ward-pause-lower"),
        SessionAction::Resume => ("ward-resume", "ward-resume-lower"),
        SessionAction::Stop => ("ward-end", "ward-end-lower"),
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
    language: Language,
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
                card_lines(ui, card, now, (attention, colour), &mut click, language);
                let label = if followed {
                    "ward-close-live"
                } else {
                    "ward-open-live"
                };
                if ui
                    .button(RichText::new(tr(language, label)).size(16.0))
                    .clicked()
                {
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
    (attention, colour): (Attention, Color32),
    click: &mut Option<CardClick>,
    language: Language,
) {
    let say = |p: Phrase| phrase(language, &p);
    ui.horizontal(|ui| {
        ui.label(RichText::new(&card.id).size(26.0).strong());
        ui.label(
            RichText::new(tr(language, attention.message_id()))
                .size(20.0)
                .strong()
                .color(colour),
        );
    });
    match &card.summary {
        Some(s) => {
            // The state and cause are the protocol's words (armed, e_stop, …).
            let state = s.state.to_string();
            let robot = if s.cause.is_empty() || s.cause == state || s.cause == "none" {
                Phrase::new("ward-robot")
            } else {
                Phrase::new("ward-robot-cause").words("cause", &s.cause)
            };
            ui.label(RichText::new(say(robot.words("state", state))).size(16.0));
            match &s.session {
                Some(p) => session_lines(ui, p, language),
                None => {
                    ui.label(RichText::new(tr(language, "ward-no-app")).size(16.0));
                }
            }
        }
        None => {
            ui.label(RichText::new(tr(language, "ward-not-heard")).size(16.0));
        }
    }
    if !card.reachable(now) && card.heard_at.is_finite() {
        let heard = Phrase::new("ward-last-heard").number("seconds", now - card.heard_at, 0);
        ui.label(RichText::new(say(heard)).size(16.0).color(colour));
    }
    card_buttons(ui, card, now, attention, click, language);
}

/// A card's STOP and the session requests its station's state offers.
fn card_buttons(
    ui: &mut egui::Ui,
    card: &StationCard,
    now: f64,
    attention: Attention,
    click: &mut Option<CardClick>,
    language: Language,
) {
    let say = |p: Phrase| phrase(language, &p);
    let button = egui::Button::new(
        RichText::new(say(
            Phrase::new("ward-stop-station").words("station", &card.id)
        ))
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
            let label = Phrase::new("ward-action-station")
                .message("verb", session_verb(*a).0)
                .words("station", &card.id);
            let label = RichText::new(say(label)).size(18.0);
            if ui.button(label).clicked() {
                *click = Some(CardClick::Session(*a));
            }
        }
    });
}
