//! Diagnostics mode (ELISE 000 §4, mode 1): the active range of motion per axis with the device
//! transparent, then the maximum voluntary force in each direction against a handle held still
//! (the isometric rendering), for the records to store and show as % change from the first
//! measurement. Emits [`EventKind::Measurement`]s named `range_x`, `max_force_+x`, `max_force_-x`,
//! … (axes x, y, z of the handle).

use super::{HicRenderer, ImpedanceConfig, LineFrame, V3, force_bar, hand_item, unit_direction};
use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{CameraPreset, Phrase, Scene};
use rehab_physics::{AxisMode, AxisReference, HapticFrame};
use serde::{Deserialize, Serialize};

/// Parameters of a diagnostic session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiagnosticsConfig {
    /// Time to explore the range of motion, s (5–120). Default 20 s.
    pub range_time: f64,
    /// Directions to push in for the maximum force (each a unit vector along a handle axis, e.g.
    /// [1, 0, 0] for +x; 1–6). Default ±x and ±y (a planar device).
    pub directions: Vec<[f64; 3]>,
    /// Time to push in each direction, s (2–20). Default 4 s.
    pub push_time: f64,
    /// Rest between pushes, s (0–60). Default 3 s.
    pub rest_time: f64,
    /// The isometric law of the pushes; default K_d = 20 000 N/m.
    pub impedance: ImpedanceConfig,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for DiagnosticsConfig {
    fn default() -> Self {
        Self {
            range_time: 20.0,
            directions: vec![
                [1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, -1.0, 0.0],
            ],
            push_time: 4.0,
            rest_time: 3.0,
            impedance: ImpedanceConfig::with_stiffness(20_000.0),
            dt: 0.001,
        }
    }
}

const GAME: &str = "diagnostics";
const AXES: [&str; 3] = ["x", "y", "z"];

/// The axis (0–2) and sign a direction names, if it lies along an axis.
fn axis_of(direction: [f64; 3]) -> Option<(usize, f64)> {
    let i = (0..3).max_by(|&a, &b| direction[a].abs().total_cmp(&direction[b].abs()))?;
    let others: f64 = (0..3).filter(|&j| j != i).map(|j| direction[j].abs()).sum();
    (others < 1e-9 && direction[i] != 0.0).then(|| (i, direction[i].signum()))
}

impl DiagnosticsConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(GAME, field, value, lo, hi);
        range("range_time", self.range_time, 5.0, 120.0)?;
        range("directions", self.directions.len() as f64, 1.0, 6.0)?;
        for d in &self.directions {
            unit_direction(GAME, *d)?;
            if axis_of(*d).is_none() {
                return Err(ConfigError {
                    game: GAME,
                    field: "directions",
                    value: format!("{d:?}"),
                    message: "expected a direction along a handle axis ([±1, 0, 0], …)".into(),
                });
            }
        }
        range("push_time", self.push_time, 2.0, 20.0)?;
        range("rest_time", self.rest_time, 0.0, 60.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        self.impedance.validate(GAME)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Range,
    Rest(usize),
    Push(usize),
    Done,
}

/// A diagnostic session.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnosticsSession {
    config: DiagnosticsConfig,
    phase: Phase,
    phase_start: f64,
    time: f64,
    low: [f64; 3],
    high: [f64; 3],
    peak: f64,
    force: f64,
    law: Option<HicRenderer>,
    anchor: [f64; 3],
    started: bool,
}

impl DiagnosticsSession {
    /// Validates the configuration.
    pub fn new(config: DiagnosticsConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            phase: Phase::Range,
            phase_start: 0.0,
            time: 0.0,
            low: [f64::INFINITY; 3],
            high: [f64::NEG_INFINITY; 3],
            peak: 0.0,
            force: 0.0,
            law: None,
            anchor: [0.0; 3],
            started: false,
        })
    }

    /// Whether it is over.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn direction(&self, k: usize) -> [f64; 3] {
        self.config
            .directions
            .get(k)
            .copied()
            .and_then(|d| unit_direction(GAME, d).ok())
            .unwrap_or([1.0, 0.0, 0.0])
    }

    fn enter(&mut self, phase: Phase, events: &mut Vec<GameEvent>) {
        let name = match phase {
            Phase::Range => "range".to_owned(),
            Phase::Rest(_) => "rest".to_owned(),
            Phase::Push(k) => format!("push_{}", direction_name(self.direction(k))),
            Phase::Done => "done".to_owned(),
        };
        events.push(GameEvent::phase_changed(
            self.time,
            name,
            self.time - self.phase_start,
        ));
        self.phase = phase;
        self.phase_start = self.time;
    }

    fn measure(&self, what: String, value: f64, unit: &str, events: &mut Vec<GameEvent>) {
        events.push(GameEvent::measurement(self.time, what, value, unit));
    }

    /// One haptic step: `None` while the device is transparent (range), the isometric proxy
    /// while pushing.
    pub fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> Option<HapticFrame> {
        if !self.started {
            self.started = true;
            self.enter(Phase::Range, events);
        }
        self.time += self.config.dt;
        let in_phase = self.time - self.phase_start;
        match self.phase {
            Phase::Range => {
                for i in 0..3 {
                    self.low[i] = self.low[i].min(hand.position[i]);
                    self.high[i] = self.high[i].max(hand.position[i]);
                }
                if in_phase >= self.config.range_time {
                    for (i, axis) in AXES.iter().enumerate() {
                        self.measure(
                            format!("range_{axis}"),
                            self.high[i] - self.low[i],
                            "m",
                            events,
                        );
                    }
                    self.enter(Phase::Rest(0), events);
                }
                None
            }
            Phase::Rest(k) => {
                if in_phase >= self.config.rest_time {
                    self.anchor = hand.position;
                    self.law = HicRenderer::new(
                        LineFrame::new(self.anchor, self.direction(k)),
                        &self.config.impedance,
                        self.config.dt,
                        GAME,
                    )
                    .ok();
                    self.peak = 0.0;
                    self.enter(Phase::Push(k), events);
                }
                None
            }
            Phase::Push(k) => {
                let d = self.direction(k);
                self.force = V3::from(hand.force).dot(&V3::from(d));
                self.peak = self.peak.max(self.force);
                let frame = self
                    .law
                    .as_mut()
                    .map(|law| law.step(hand, AxisMode::Position, AxisReference::default(), 0.0));
                if in_phase >= self.config.push_time {
                    self.measure(
                        format!("max_force_{}", direction_name(d)),
                        self.peak,
                        "N",
                        events,
                    );
                    self.law = None;
                    if k + 1 < self.config.directions.len() {
                        self.enter(Phase::Rest(k + 1), events);
                    } else {
                        self.enter(Phase::Done, events);
                        events.push(GameEvent {
                            time: self.time,
                            kind: EventKind::Completed {
                                reached: self.config.directions.len(),
                                total: self.config.directions.len(),
                            },
                        });
                    }
                }
                frame
            }
            Phase::Done => None,
        }
    }

    /// (steps done, steps).
    pub fn progress(&self) -> (usize, usize) {
        let n = self.config.directions.len();
        let done = match self.phase {
            Phase::Range => 0,
            Phase::Rest(k) | Phase::Push(k) => k + 1,
            Phase::Done => n + 1,
        };
        (done, n + 1)
    }

    /// Where a virtual patient should aim: sweeping to the corners of a 0.4 m square while
    /// exploring the range, beyond the handle while pushing.
    pub fn patient_aim(&self) -> [f64; 3] {
        match self.phase {
            Phase::Range => {
                let corners = [[0.2, 0.0], [-0.2, 0.0], [0.0, 0.2], [0.0, -0.2]];
                let k = ((self.time - self.phase_start) / 2.5) as usize % corners.len();
                [corners[k][0], corners[k][1], self.anchor[2]]
            }
            Phase::Push(k) => {
                <[f64; 3]>::from(V3::from(self.anchor) + V3::from(self.direction(k)) * (0.05))
            }
            Phase::Rest(_) | Phase::Done => self.anchor,
        }
    }

    /// What to draw.
    pub fn scene(&self, hand: &HandState) -> Scene {
        let mut items = Vec::new();
        let text = match self.phase {
            Phase::Range => vec![
                Phrase::new("diagnostics-range").number(
                    "seconds",
                    (self.config.range_time - (self.time - self.phase_start))
                        .max(0.0)
                        .ceil(),
                    0,
                ),
            ],
            Phase::Rest(k) => vec![
                Phrase::new("diagnostics-rest")
                    .message("direction", direction_words(self.direction(k))),
            ],
            Phase::Push(k) => {
                let base = [self.anchor[0] + 0.08, self.anchor[1] - 0.05, self.anchor[2]];
                // The bar fills toward a nominal 10 N.
                items.extend(force_bar(base, self.force / 10.0, 0.1, false));
                vec![
                    Phrase::new("diagnostics-push")
                        .message("direction", direction_words(self.direction(k)))
                        .number("force", self.force.max(0.0), 1),
                ]
            }
            Phase::Done => vec![Phrase::new("diagnostics-done")],
        };
        items.push(hand_item(hand));
        Scene {
            items,
            text,
            camera: CameraPreset::Top,
        }
    }
}

/// "+x", "-y", …
fn direction_name(d: [f64; 3]) -> String {
    match axis_of(d) {
        Some((i, s)) => format!("{}{}", if s > 0.0 { "+" } else { "-" }, AXES[i]),
        None => "?".into(),
    }
}

/// Words for the patient: their message id.
fn direction_words(d: [f64; 3]) -> &'static str {
    match axis_of(d) {
        Some((0, s)) if s > 0.0 => "direction-right",
        Some((0, _)) => "direction-left",
        Some((1, s)) if s > 0.0 => "direction-forward",
        Some((1, _)) => "direction-back",
        Some((_, s)) if s > 0.0 => "direction-up",
        _ => "direction-down",
    }
}

impl crate::game::Game for DiagnosticsSession {
    fn kind(&self) -> crate::game::GameKind {
        crate::game::GameKind::Diagnostics
    }

    fn step(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> crate::game::GameOutput {
        crate::game::GameOutput {
            frame: DiagnosticsSession::step(self, hand, events),
            assistance: None,
        }
    }

    fn scene(&self, hand: &HandState) -> Scene {
        DiagnosticsSession::scene(self, hand)
    }

    fn is_done(&self) -> bool {
        DiagnosticsSession::is_done(self)
    }

    fn progress(&self) -> (usize, usize) {
        DiagnosticsSession::progress(self)
    }

    fn patient_aim(&self, _hand: &HandState, _time: f64) -> Option<[f64; 3]> {
        Some(DiagnosticsSession::patient_aim(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_then_a_push_per_direction() {
        let mut d = DiagnosticsSession::new(DiagnosticsConfig {
            range_time: 5.0,
            directions: vec![[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
            push_time: 2.0,
            rest_time: 0.5,
            ..DiagnosticsConfig::default()
        })
        .unwrap();
        let mut events = Vec::new();
        let mut t = 0.0;
        while !d.is_done() && t < 30.0 {
            // The hand sweeps ±0.1 m in x during the range phase and pushes 6 N along +x and
            // 4 N along −y.
            let hand = HandState {
                position: [0.1 * (t * 2.0_f64).sin(), 0.02, 0.0],
                velocity: [0.0; 3],
                force: [6.0, -4.0, 0.0],
            };
            d.step(&hand, &mut events);
            t += 0.001;
        }
        assert!(d.is_done());
        let m: Vec<(String, f64)> = events
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Measurement { what, value, .. } => Some((what.clone(), *value)),
                _ => None,
            })
            .collect();
        let get = |k: &str| m.iter().find(|(w, _)| w == k).map(|(_, v)| *v).unwrap();
        assert!((get("range_x") - 0.2).abs() < 1e-3, "{m:?}");
        assert_eq!(get("range_y"), 0.0);
        assert_eq!(get("max_force_+x"), 6.0);
        assert_eq!(get("max_force_-y"), 4.0);
    }

    #[test]
    fn a_diagonal_direction_is_refused() {
        let e = DiagnosticsSession::new(DiagnosticsConfig {
            directions: vec![[1.0, 1.0, 0.0]],
            ..DiagnosticsConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "directions");
    }
}
