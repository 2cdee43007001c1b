//! `rehab analyze FILE.mcap`: the movement indicators of every reach of a recorded clock-game
//! session, and their means per direction.
//!
//! A reach runs from its `target_shown` event to its `target_reached` or `reach_timed_out` event
//! (log times); its samples are the recorded device states in that window (position and the
//! measured interaction force). The desired path is the nominal one of the game: the clock's centre
//! to the target for an outward reach, the previous target back to the centre for a return.

use crate::recording::reader::Recording;
use rehab_games::activity::Activity;
use rehab_games::event::EventKind;
use rehab_games::exercise::Exercise;
use rehab_games::metrics::hand::{HandIndicators, HandOptions, hand_indicators};
use rehab_games::metrics::trajectory::Trajectory;
use serde::Serialize;
use std::collections::BTreeMap;

/// One reach of the session.
#[derive(Debug, Clone, Serialize)]
pub struct ReachAnalysis {
    /// Reach number (0-based, as in the game's events).
    pub reach: usize,
    /// Direction name (N, NE, …) or "centre" for a return.
    pub direction: String,
    /// From the target shown to reached (or timed out), s.
    pub duration_s: f64,
    /// Log time the target was shown, ns.
    pub from_ns: u64,
    /// Log time it was reached or timed out, ns.
    pub to_ns: u64,
    /// Whether the game counted it reached.
    pub reached: bool,
    /// Start of the desired path, m.
    pub start: [f64; 3],
    /// Target, m.
    pub target: [f64; 3],
    /// The indicators, or why they could not be computed (too short, no movement, …).
    pub indicators: Result<HandIndicators, String>,
}

/// The means over the outward reaches toward one direction.
#[derive(Debug, Clone, Serialize)]
pub struct DirectionSummary {
    /// Direction name.
    pub direction: String,
    /// Reaches toward it.
    pub reaches: usize,
    /// How many the game counted reached.
    pub reached: usize,
    /// Mean of every numeric indicator over the reaches whose indicators could be computed (the
    /// keys are [`HandIndicators`]' fields, plus `duration_s`).
    pub means: BTreeMap<String, f64>,
}

/// A session's analysis.
#[derive(Debug, Clone, Serialize)]
pub struct SessionAnalysis {
    /// The game.
    pub game: String,
    /// Every reach in order.
    pub reaches: Vec<ReachAnalysis>,
    /// Outward reaches per direction, in the game's target order.
    pub directions: Vec<DirectionSummary>,
    /// Where the recording was cut, or the corrupt chunk it stops at, if either.
    pub truncated: Option<String>,
}

/// Analyses a recorded session. Only reaching games have movements to analyse (the clock game);
/// others are refused with the game named.
pub fn analyze_recording(
    recording: &Recording,
    options: &HandOptions,
) -> Result<SessionAnalysis, String> {
    let game = recording
        .header
        .as_ref()
        .map_or_else(|| "unknown".to_owned(), |h| h.game.clone());
    // A clock game, or a session plan with clock-game cycles (its other exercises' events are
    // left out: their "targets" are not reaches).
    let (config, in_plan) = match &recording.exercise {
        Some(Exercise::Activity(Activity::Clock(c))) => (c, false),
        Some(Exercise::Plan(p)) => match p.exercises.iter().find_map(|e| match e {
            Activity::Clock(c) => Some(c),
            _ => None,
        }) {
            Some(c) => (c, true),
            None => {
                return Err(format!(
                    "per-movement indicators need reaching movements (the clock game); this \
                     plan has none ({})",
                    p.exercises
                        .iter()
                        .map(Activity::name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        },
        _ => {
            return Err(format!(
                "per-movement indicators need reaching movements (the clock game); this recording \
                 is of the {game} game"
            ));
        }
    };
    let targets = config.targets();
    let position_of = |direction: &str| {
        if direction == "centre" {
            Some(config.centre)
        } else {
            targets.iter().find(|t| t.0 == direction).map(|t| t.1)
        }
    };
    // (reach, direction, shown at ns, ended at ns, reached)
    let mut windows: Vec<(usize, String, u64, Option<u64>, bool)> = Vec::new();
    for (t, e) in &recording.events {
        match &e.kind {
            EventKind::TargetShown { reach, direction } => {
                windows.push((*reach, direction.clone(), *t, None, false));
            }
            EventKind::TargetReached { reach, .. } | EventKind::ReachTimedOut { reach } => {
                let reached = matches!(e.kind, EventKind::TargetReached { .. });
                if let Some(w) = windows
                    .iter_mut()
                    .rev()
                    .find(|w| w.0 == *reach && w.3.is_none())
                {
                    w.3 = Some(*t);
                    w.4 = reached;
                }
            }
            // A plan's cycle ends: a reach it cut off is not finished by a later exercise's
            // events (their reach numbers start again); it is left out.
            EventKind::CycleEnded { .. } => windows.retain(|w| w.3.is_some()),
            _ => {}
        }
    }
    let mut reaches = Vec::new();
    let mut previous_target: Option<[f64; 3]> = None;
    for (reach, direction, from, to, reached) in windows {
        // A reach the recording ends in the middle of is left out.
        let Some(to) = to else { continue };
        let Some(target) = position_of(&direction) else {
            if in_plan {
                continue;
            }
            return Err(format!(
                "reach {reach}: direction {direction:?} is not a target of the recorded clock game"
            ));
        };
        let start = if direction == "centre" {
            previous_target.unwrap_or(config.centre)
        } else {
            config.centre
        };
        previous_target = Some(target);
        let first = recording.states.partition_point(|s| s.0 < from);
        let last = recording.states.partition_point(|s| s.0 <= to);
        let window = recording.states.get(first..last).unwrap_or(&[]);
        let three = |v: &[f64; 6]| [v[0], v[1], v[2]];
        let trajectory = Trajectory::new(
            window.iter().map(|(_, s)| s.time).collect(),
            window.iter().map(|(_, s)| three(&s.position)).collect(),
            Some(
                window
                    .iter()
                    .map(|(_, s)| three(&s.measured_force))
                    .collect(),
            ),
        );
        let indicators = trajectory
            .and_then(|t| hand_indicators(&t, start, target, options))
            .map_err(|e| e.to_string());
        reaches.push(ReachAnalysis {
            reach,
            direction,
            duration_s: (to.saturating_sub(from)) as f64 * 1e-9,
            from_ns: from,
            to_ns: to,
            reached,
            start,
            target,
            indicators,
        });
    }
    let directions = targets
        .iter()
        .map(|(name, _)| summarise(name, &reaches))
        .filter(|d| d.reaches > 0)
        .collect();
    Ok(SessionAnalysis {
        game,
        reaches,
        directions,
        truncated: recording.incomplete().map(str::to_owned),
    })
}

fn summarise(direction: &str, reaches: &[ReachAnalysis]) -> DirectionSummary {
    let mine: Vec<&ReachAnalysis> = reaches
        .iter()
        .filter(|r| r.direction == direction)
        .collect();
    let mut sums: BTreeMap<String, (f64, usize)> = BTreeMap::new();
    for r in &mine {
        let Ok(ind) = &r.indicators else { continue };
        let mut add = |k: &str, v: f64| {
            let e = sums.entry(k.to_owned()).or_insert((0.0, 0));
            e.0 += v;
            e.1 += 1;
        };
        add("duration_s", r.duration_s);
        if let Ok(serde_json::Value::Object(map)) = serde_json::to_value(ind) {
            for (k, v) in map {
                match v {
                    serde_json::Value::Number(n) => {
                        if let Some(f) = n.as_f64() {
                            add(&k, f);
                        }
                    }
                    serde_json::Value::Bool(b) => add(&k, if b { 1.0 } else { 0.0 }),
                    _ => {}
                }
            }
        }
    }
    DirectionSummary {
        direction: direction.to_owned(),
        reaches: mine.len(),
        reached: mine.iter().filter(|r| r.reached).count(),
        means: sums
            .into_iter()
            .map(|(k, (s, n))| (k, s / n as f64))
            .collect(),
    }
}

/// The columns of the text tables and reports: (indicator key, heading, scale to the shown unit).
pub const COLUMNS: [(&str, &str, f64); 7] = [
    ("duration_s", "time s", 1.0),
    ("aiming_angle_rad", "aim °", 180.0 / std::f64::consts::PI),
    ("nmd_by_path_length", "NMD", 1.0),
    ("speed_metric", "speed m.", 1.0),
    ("n_speed_peaks", "peaks", 1.0),
    ("sparc", "SPARC", 1.0),
    ("path_length_ratio", "path ratio", 1.0),
];

impl std::fmt::Display for SessionAnalysis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "game: {}; {} reaches", self.game, self.reaches.len())?;
        if let Some(cut) = &self.truncated {
            writeln!(f, "warning: {cut}")?;
        }
        write!(f, "{:>5} {:>7} {:>8}", "reach", "toward", "reached")?;
        for (_, heading, _) in COLUMNS {
            write!(f, " {heading:>10}")?;
        }
        writeln!(f)?;
        for r in &self.reaches {
            write!(
                f,
                "{:>5} {:>7} {:>8}",
                r.reach,
                r.direction,
                if r.reached { "yes" } else { "no" }
            )?;
            match &r.indicators {
                Ok(ind) => {
                    let v = serde_json::to_value(ind).unwrap_or_default();
                    for (key, _, scale) in COLUMNS {
                        let x = if key == "duration_s" {
                            Some(r.duration_s)
                        } else {
                            v.get(key).and_then(serde_json::Value::as_f64)
                        };
                        match x {
                            Some(x) => write!(f, " {:>10.3}", x * scale)?,
                            None => write!(f, " {:>10}", "–")?,
                        }
                    }
                    writeln!(f)?;
                }
                Err(e) => writeln!(f, " {:>10.3} (no indicators: {e})", r.duration_s)?,
            }
        }
        writeln!(f, "\nmeans of the outward reaches per direction")?;
        write!(f, "{:>7} {:>8}", "toward", "reached")?;
        for (_, heading, _) in COLUMNS {
            write!(f, " {heading:>10}")?;
        }
        writeln!(f)?;
        for d in &self.directions {
            write!(
                f,
                "{:>7} {:>8}",
                d.direction,
                format!("{}/{}", d.reached, d.reaches)
            )?;
            for (key, _, scale) in COLUMNS {
                match d.means.get(key) {
                    Some(x) => write!(f, " {:>10.3}", x * scale)?,
                    None => write!(f, " {:>10}", "–")?,
                }
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_device::protocol::DeviceStateMsg;
    use rehab_games::event::GameEvent;
    use rehab_games::plan::SessionPlan;
    use rehab_games::therapy::IsometricConfig;

    /// A plan's clock cycle is analysed; the isometric cycle's "push" windows are not reaches, and
    /// a reach cut off by the end of its cycle is not closed by the next exercise's events.
    #[test]
    fn a_plans_clock_cycles_are_analysed_and_its_other_exercises_left_out() {
        let clock = rehab_games::clock::ClockConfig::default();
        let target = clock.targets()[0].1;
        let ms = 1_000_000u64;
        let event = |t: u64, kind| (t * ms, GameEvent { time: 0.0, kind });
        let mut recording = Recording {
            header: None,
            arm: None,
            profile: None,
            exercise: Some(Exercise::Plan(SessionPlan {
                exercises: vec![
                    Activity::Clock(clock.clone()),
                    Activity::Isometric(IsometricConfig::default()),
                ],
                ..SessionPlan::default()
            })),
            states: Vec::new(),
            ticks: Vec::new(),
            proxies: Vec::new(),
            assistances: Vec::new(),
            controls: Vec::new(),
            scenes: Vec::new(),
            emg: Vec::new(),
            emg_montage: None,
            arm_joints: Vec::new(),
            cues: Vec::new(),
            arm_truth: Vec::new(),
            events: vec![
                event(
                    0,
                    EventKind::TargetShown {
                        reach: 0,
                        direction: "N".into(),
                    },
                ),
                event(
                    1500,
                    EventKind::TargetReached {
                        reach: 0,
                        duration: 1.5,
                    },
                ),
                event(
                    1600,
                    EventKind::TargetShown {
                        reach: 1,
                        direction: "centre".into(),
                    },
                ),
                event(
                    2000,
                    EventKind::CycleEnded {
                        cycle: 0,
                        game: "clock".into(),
                        done: 1,
                        total: 16,
                        finished: false,
                        duration: 2.0,
                    },
                ),
                event(
                    3000,
                    EventKind::TargetShown {
                        reach: 0,
                        direction: "push".into(),
                    },
                ),
                event(
                    4000,
                    EventKind::TargetReached {
                        reach: 0,
                        duration: 1.0,
                    },
                ),
                event(
                    4500,
                    EventKind::TargetReached {
                        reach: 1,
                        duration: 2.9,
                    },
                ),
            ],
            messages: 0,
            lost: 0,
            truncated: None,
            corrupt: None,
        };
        // A minimum-jerk reach from the centre to the N target over 1.5 s, at 1 kHz.
        for k in 0..=1500u64 {
            let s = k as f64 / 1500.0;
            let shape = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let mut m = DeviceStateMsg {
                time: k as f64 * 1e-3,
                ..DeviceStateMsg::default()
            };
            for i in 0..3 {
                m.position[i] = clock.centre[i] + shape * (target[i] - clock.centre[i]);
            }
            recording.states.push((k * ms, m));
        }
        let a = analyze_recording(&recording, &HandOptions::default()).unwrap();
        assert_eq!(a.reaches.len(), 1, "{:?}", a.reaches);
        assert_eq!(a.reaches[0].direction, "N");
        assert!(a.reaches[0].reached);
        // A plan without a clock game is refused by name.
        recording.exercise = Some(Exercise::Plan(SessionPlan {
            exercises: vec![Activity::Isometric(IsometricConfig::default())],
            ..SessionPlan::default()
        }));
        let e = analyze_recording(&recording, &HandOptions::default()).unwrap_err();
        assert!(e.contains("isometric"), "{e}");
    }
}
