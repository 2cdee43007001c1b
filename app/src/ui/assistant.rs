//! The virtual assistant (ELISE's optional module, 000 §4): onboarding for a first-time patient,
//! the rules of each game in a sentence or two, encouragement tied to real progress (a reach
//! faster than this session's earlier ones, a best score, a hold held, a cycle finished — never
//! at random), and an alert to the therapist's console when the patient stops cooperating (no
//! movement and no effort for a configurable time). Always on screen; spoken too where a
//! text-to-speech engine is installed (`espeak-ng` or `espeak` on the `PATH`).
//!
//! [`VirtualAssistant`] is pure (fed with times, hand states and game events); [`Speaker`] runs
//! the engine as a child process so the UI never waits for speech.

use rehab_games::clock::HandState;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::game::GameKind;
use rehab_games::language::Phrase;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// Settings of the assistant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssistantConfig {
    /// Alert the therapist after this long without movement or effort, s (5–600). Default 20 s
    /// (GAP: ELISE names the alert, not its delay).
    pub idle_alert_time: f64,
    /// Hand speed that counts as moving, m/s. Default 0.01 m/s.
    pub movement_threshold: f64,
    /// Interaction force that counts as effort, N. Default 1 N.
    pub effort_threshold: f64,
    /// Least time between two encouragements, s. Default 15 s.
    pub encouragement_gap: f64,
    /// Speak the messages (where an engine is installed).
    pub speak: bool,
}

impl Default for AssistantConfig {
    fn default() -> Self {
        Self {
            idle_alert_time: 20.0,
            movement_threshold: 0.01,
            effort_threshold: 1.0,
            encouragement_gap: 15.0,
            speak: true,
        }
    }
}

impl AssistantConfig {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let check = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!("assistant {name} = {v}: expected {lo} to {hi}"))
            }
        };
        check("idle_alert_time", self.idle_alert_time, 5.0, 600.0)?;
        check("movement_threshold", self.movement_threshold, 0.0, 1.0)?;
        check("effort_threshold", self.effort_threshold, 0.0, 100.0)?;
        check("encouragement_gap", self.encouragement_gap, 0.0, 600.0)
    }
}

/// What a message is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    /// Welcome for a first-time patient.
    Onboarding,
    /// How the game is played.
    Rules,
    /// Praise for real progress.
    Encouragement,
    /// For the therapist: the patient stopped cooperating.
    Alert,
}

/// One thing the assistant says.
#[derive(Debug, Clone, PartialEq)]
pub struct AssistantMessage {
    /// What it is for.
    pub kind: MessageKind,
    /// The words, before they are put into a language: the patient's for what they are told,
    /// the therapist's for an alert.
    pub text: Phrase,
}

/// The assistant's state over a session.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualAssistant {
    config: AssistantConfig,
    last_active: f64,
    alerted: bool,
    reach_times: Vec<f64>,
    best_score: Option<f64>,
    last_encouragement: f64,
}

impl VirtualAssistant {
    /// An assistant with these settings.
    pub fn new(config: AssistantConfig) -> Self {
        Self {
            config,
            last_active: 0.0,
            alerted: false,
            reach_times: Vec::new(),
            best_score: None,
            last_encouragement: f64::NEG_INFINITY,
        }
    }

    /// The settings.
    pub fn config(&self) -> &AssistantConfig {
        &self.config
    }

    /// A session of `game` starts at `time` (s): onboarding for a first-time patient, then the
    /// rules.
    pub fn session_started(
        &mut self,
        game: GameKind,
        first_time: bool,
        time: f64,
    ) -> Vec<AssistantMessage> {
        *self = Self::new(self.config);
        self.last_active = time;
        let mut out = Vec::new();
        if first_time {
            out.push(AssistantMessage {
                kind: MessageKind::Onboarding,
                text: Phrase::new("assistant-onboarding"),
            });
        }
        out.push(AssistantMessage {
            kind: MessageKind::Rules,
            text: game.rules(),
        });
        out
    }

    /// The hand at `time` (s): an alert once the patient has neither moved nor pushed for the
    /// configured time (once per idle spell).
    pub fn observe(&mut self, time: f64, hand: &HandState) -> Option<AssistantMessage> {
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let active = norm(hand.velocity) > self.config.movement_threshold
            || norm(hand.force) > self.config.effort_threshold;
        if active {
            self.last_active = time;
            self.alerted = false;
            return None;
        }
        let idle = time - self.last_active;
        if idle >= self.config.idle_alert_time && !self.alerted {
            self.alerted = true;
            return Some(AssistantMessage {
                kind: MessageKind::Alert,
                text: Phrase::new("assistant-idle-alert").number("seconds", idle, 0),
            });
        }
        None
    }

    fn encourage(&mut self, time: f64, text: Phrase) -> Option<AssistantMessage> {
        if time - self.last_encouragement < self.config.encouragement_gap {
            return None;
        }
        self.last_encouragement = time;
        Some(AssistantMessage {
            kind: MessageKind::Encouragement,
            text,
        })
    }

    /// A game event at `time` (s): encouragement where it reflects progress.
    pub fn on_event(&mut self, time: f64, e: &GameEvent) -> Option<AssistantMessage> {
        match &e.kind {
            EventKind::TargetReached { duration, .. } => {
                let earlier = self.reach_times.clone();
                self.reach_times.push(*duration);
                // Faster than the mean of this session's earlier reaches by 10 % (at least 3).
                if earlier.len() >= 3 {
                    let mean = earlier.iter().sum::<f64>() / earlier.len() as f64;
                    if *duration < 0.9 * mean {
                        return self.encourage(
                            time,
                            Phrase::new("assistant-quicker").number("seconds", *duration, 1),
                        );
                    }
                }
                None
            }
            EventKind::Score { score, .. } => {
                let better = self.best_score.is_some_and(|b| *score > b + 0.05);
                self.best_score = Some(self.best_score.map_or(*score, |b| b.max(*score)));
                if better {
                    return self.encourage(
                        time,
                        Phrase::new("assistant-best").number("score", score * 100.0, 0),
                    );
                }
                None
            }
            EventKind::CycleEnded { finished: true, .. } => {
                self.encourage(time, Phrase::new("assistant-part-done"))
            }
            EventKind::Completed { reached, total } if *total > 0 => {
                // The end is always acknowledged, with what was done.
                self.last_encouragement = time;
                Some(AssistantMessage {
                    kind: MessageKind::Encouragement,
                    text: if reached == total {
                        Phrase::new("assistant-all-done").count("total", *total)
                    } else {
                        Phrase::new("assistant-some-done")
                            .count("reached", *reached)
                            .count("total", *total)
                    },
                })
            }
            _ => None,
        }
    }
}

/// A text-to-speech engine run as a child process (`espeak-ng`, else `espeak`).
#[derive(Debug)]
pub struct Speaker {
    program: PathBuf,
    speaking: Option<Child>,
}

impl Speaker {
    /// The engine on `path` (a `PATH`-style list), if one is installed.
    pub fn find_in(path: &std::ffi::OsStr) -> Option<Self> {
        for name in ["espeak-ng", "espeak"] {
            for dir in std::env::split_paths(path) {
                let candidate = dir.join(name);
                if is_executable(&candidate) {
                    return Some(Self {
                        program: candidate,
                        speaking: None,
                    });
                }
            }
        }
        None
    }

    /// The engine on this process's `PATH`, if any.
    pub fn find() -> Option<Self> {
        Self::find_in(&std::env::var_os("PATH")?)
    }

    /// The engine's program.
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// Whether it is still saying something.
    pub fn is_speaking(&mut self) -> bool {
        match self.speaking.as_mut().map(Child::try_wait) {
            Some(Ok(None)) => true,
            Some(Ok(Some(_)) | Err(_)) => {
                self.speaking = None;
                false
            }
            None => false,
        }
    }

    /// Says `text` in espeak-ng's `voice` (the language's: [`Language::voice`]), cutting off what
    /// it was still saying; never waits for the speech.
    ///
    /// [`Language::voice`]: rehab_games::language::Language::voice
    pub fn say(&mut self, text: &str, voice: &str) -> std::io::Result<()> {
        if let Some(mut previous) = self.speaking.take() {
            if previous.try_wait()?.is_none() {
                let _ = previous.kill();
            }
            let _ = previous.wait();
        }
        let child = Command::new(&self.program)
            .args(["-v", voice, "-s", "150", "--", text])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()?;
        self.speaking = Some(child);
        Ok(())
    }
}

impl Drop for Speaker {
    fn drop(&mut self) {
        if let Some(mut c) = self.speaking.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::language::Language;

    fn still() -> HandState {
        HandState::default()
    }

    #[test]
    fn the_alert_trips_after_the_idle_time_once_and_effort_resets_it() {
        let mut a = VirtualAssistant::new(AssistantConfig {
            idle_alert_time: 10.0,
            ..AssistantConfig::default()
        });
        a.session_started(GameKind::Clock, false, 0.0);
        let mut alerts = Vec::new();
        for k in 0..=300 {
            let t = f64::from(k) * 0.1;
            // Pushing (no motion) between 12 and 13 s counts as effort.
            let hand = if (12.0..13.0).contains(&t) {
                HandState {
                    force: [0.0, 3.0, 0.0],
                    ..still()
                }
            } else {
                still()
            };
            if let Some(m) = a.observe(t, &hand) {
                assert_eq!(m.kind, MessageKind::Alert);
                alerts.push(t);
            }
        }
        // At 10 s, then again 10 s after the effort ended (13 s → 23 s).
        assert_eq!(alerts.len(), 2, "{alerts:?}");
        assert!(
            (alerts[0] - 10.0).abs() < 0.11 && (alerts[1] - 23.0).abs() < 0.11,
            "{alerts:?}"
        );
    }

    #[test]
    fn encouragement_follows_real_progress_only() {
        let mut a = VirtualAssistant::new(AssistantConfig {
            encouragement_gap: 0.0,
            ..AssistantConfig::default()
        });
        let reached = |duration| GameEvent {
            time: 0.0,
            kind: EventKind::TargetReached { reach: 0, duration },
        };
        let said: Vec<_> = [3.0, 3.1, 2.9, 3.2, 3.0, 2.0]
            .iter()
            .enumerate()
            .filter_map(|(i, d)| a.on_event(i as f64, &reached(*d)))
            .collect();
        // Only the 2.0 s reach beats the earlier mean (≈ 3.04 s) by 10 %.
        assert_eq!(said.len(), 1, "{said:?}");
        assert!(said[0].text.english().contains("2.0 s"), "{said:?}");
        let italian = rehab_games::language::phrase(Language::Italian, &said[0].text);
        assert!(italian.contains("2,0 s"), "{italian}");
        // A score is praised only when it beats the best so far.
        let score = |s| GameEvent {
            time: 0.0,
            kind: EventKind::Score {
                what: "maze".into(),
                score: s,
            },
        };
        assert!(a.on_event(10.0, &score(0.6)).is_none());
        assert!(a.on_event(11.0, &score(0.5)).is_none());
        assert!(a.on_event(12.0, &score(0.8)).is_some());
    }

    #[test]
    fn first_time_patients_get_onboarding_and_every_game_has_rules() {
        let mut a = VirtualAssistant::new(AssistantConfig::default());
        let m = a.session_started(GameKind::Isometric, true, 0.0);
        assert_eq!(m[0].kind, MessageKind::Onboarding);
        assert_eq!(m[1].text, GameKind::Isometric.rules());
        assert_eq!(a.session_started(GameKind::Clock, false, 0.0).len(), 1);
        for game in GameKind::ALL {
            for l in Language::ALL {
                let rules = rehab_games::language::phrase(l, &game.rules());
                assert!(
                    rules.len() > 20 && !rules.starts_with('['),
                    "{game}, {l}: {rules}"
                );
            }
        }
    }

    #[test]
    fn the_speaker_runs_the_installed_engine_with_the_words() {
        let dir = std::env::temp_dir().join(format!("rehab-speaker-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(
            Speaker::find_in(dir.as_os_str()).is_none(),
            "no engine there yet"
        );
        let out = dir.join("said.txt");
        let script = dir.join("espeak-ng");
        std::fs::write(
            &script,
            format!("#!/bin/sh\nprintf '%s\\n' \"$@\" > {}\n", out.display()),
        )
        .unwrap();
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
        let mut s = Speaker::find_in(dir.as_os_str()).unwrap();
        s.say("Bravo, ben fatto", "it").unwrap();
        // Wait for the child (what Drop does after a kill; here it finishes on its own).
        let mut child = s.speaking.take().unwrap();
        child.wait().unwrap();
        let said = std::fs::read_to_string(&out).unwrap();
        // The words, the speed and the patient's language's voice, one argument a line.
        assert!(
            said.contains("Bravo, ben fatto") && said.contains("-s"),
            "{said}"
        );
        assert!(said.contains("-v\nit\n"), "{said}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
