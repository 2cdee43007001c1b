//! What the haptic thread and the device sent since the last frame, into the patient view, the
//! console, the assistant and the recording.

use super::*;
use crate::ui::{tr, tr_with};

impl RehabApp {
    /// Everything the haptic thread and the device sent since the last frame, into the patient
    /// view, the console, the assistant and the recording; then the session's end, if it came.
    pub(super) fn drain(&mut self, now: f64) {
        if self.running.is_none() {
            return;
        }
        let mut lines = Vec::new();
        self.drain_haptic(now, &mut lines);
        self.drain_device(now, &mut lines);
        for l in lines {
            self.console.log(l);
        }
        self.update_device_view();
        self.publish_summary(now);
        self.check_session_end(now);
    }

    /// What the session is doing, to the device's station summary for the ward (10 Hz).
    fn publish_summary(&mut self, now: f64) {
        let (snapshot, alert) = (self.snapshot.as_ref(), self.assistant_alert.is_some());
        let (patient, exercise) = (&self.options.patient_id, &self.playing_exercise);
        let started_at = self.game_started_at;
        if let Some(r) = &mut self.running {
            r.publish_summary(now, || {
                crate::live::station::session_summary(
                    snapshot, patient, exercise, started_at, alert,
                )
            });
        }
    }

    /// Snapshots, game events, plot points and statistics from the haptic thread.
    pub(super) fn drain_haptic(&mut self, now: f64, lines: &mut Vec<String>) {
        let Some(r) = &self.running else {
            return;
        };
        while let Some(s) = r.shared.snapshots.pop() {
            if self.snapshot.as_ref().is_none_or(|old| old.time != s.time) {
                self.last_state_at = now;
            }
            if let Some(a) = self.assistant.as_mut()
                && s.game.is_some()
                && !s.done
                && !s.paused
                && !s.resting
                && let Some(m) = a.observe(s.time, &s.hand)
            {
                self.assistant_pending.push(m);
            }
            self.console.device.arm = match s.arm {
                Some(a) if a.measured_swivel => tr(self.console.language, "device-arm-measured"),
                Some(_) => tr(self.console.language, "device-arm-estimated"),
                None => String::new(),
            };
            self.snapshot = Some(s);
        }
        while let Some(e) = r.shared.events.pop() {
            lines.push(describe(&e));
            self.console.patients.on_event(&e);
            if let Some(m) = self
                .assistant
                .as_mut()
                .and_then(|a| a.on_event(r.shared.haptic_time(), &e))
            {
                self.assistant_pending.push(m);
            }
        }
        // The console's sound settings to the haptic thread (it records them with each cue), and
        // the cues it sequenced played, ducked while the assistant speaks.
        let sound = &self.console.sound;
        r.shared
            .sound
            .set_volume(sound.settings.volume, sound.settings.muted);
        r.shared.sound.set_rhythm(sound.rhythm);
        r.shared.sound.set_neglect(sound.neglect);
        let speaking = self.speaker.as_mut().is_some_and(|s| s.is_speaking());
        while let Some(c) = r.shared.cues.pop() {
            self.sound.play(&c, &sound.settings, speaking);
        }
        while let Some(p) = r.shared.plot.pop() {
            self.console.push_plot(p);
        }
        while let Some(s) = r.stats.pop() {
            self.haptic_stats = s;
        }
    }

    /// Status, statistics, refusals and button presses from the device; closed recordings.
    pub(super) fn drain_device(&mut self, now: f64, lines: &mut Vec<String>) {
        let Some(r) = &mut self.running else {
            return;
        };
        let rec = self.recording.as_ref().map(|a| &a.handle);
        let language = self.console.language;
        let (status, device) = (&mut self.status, &mut self.console.device);
        let loop_stats = &mut self.device_loop_stats;
        r.poll_device(
            now,
            rec,
            |s| {
                if status.as_ref().is_none_or(|o| o.state != s.state) {
                    let values = [("state", s.state.to_string()), ("cause", s.cause.clone())];
                    lines.push(tr_with(language, "log-safety", &values));
                }
                *status = Some(s.clone());
            },
            |s| {
                *loop_stats = *s;
                let n = |x: f64| language.number(x, 0);
                let values = [
                    ("rate", n(s.rate_hz)),
                    ("p99", n(s.lateness_p99 * 1e6)),
                    ("max", n(s.lateness_max * 1e6)),
                    ("overruns", s.overruns.to_string()),
                    ("drops", s.samples_dropped.to_string()),
                ];
                device.stats = tr_with(language, "device-loop-stats", &values);
            },
        );
        while let Ok(m) = r.rejected.try_recv() {
            let values = [("key", m.key.clone()), ("reason", m.reason.clone())];
            lines.push(tr_with(language, "log-device-refused", &values));
        }
        // The therapist's button on the device marks a via point while teaching.
        let teaching = self
            .snapshot
            .as_ref()
            .is_some_and(|s| s.game == Some(GameKind::Teach));
        while let Ok(m) = r.input.try_recv() {
            if m.pressed && teaching {
                let _ = r.shared.commands.push(HapticCommand::MarkViaPoint);
                lines.push(tr(language, "log-via-point-button"));
            }
        }
        let requests: Vec<SessionRequestMsg> = r.session_requests.try_iter().collect();
        while let Ok(closed) = self.recordings_closed.1.try_recv() {
            lines.push(closed.line);
            if let Some((local, a)) = &closed.archived {
                lines.extend(self.console.patients.recording_archived(
                    local,
                    &a.path.display().to_string(),
                    &a.sha256,
                ));
            }
        }
        for m in requests {
            lines.push(self.on_session_request(&m));
        }
    }

    /// A console on the ward asks to start, pause, resume or end the session; returns the line
    /// for the event log. The station's own STOP wins: nothing starts while the robot is stopped.
    fn on_session_request(&mut self, m: &SessionRequestMsg) -> String {
        let who = &m.source;
        let stopped = self.status.as_ref().is_some_and(|s| s.state.is_stopped());
        let running = self.console.is_running();
        match m.action {
            SessionAction::Start if stopped => format!(
                "{who} asked to start: refused, the robot is stopped at the station (reset it \
                 here first)"
            ),
            SessionAction::Start if running => {
                format!("{who} asked to start: refused, a session is running")
            }
            SessionAction::Start => match self.console.exercise() {
                Ok(e) => {
                    self.act(ConsoleAction::Start(Box::new(e)));
                    format!("session started from the ward by {who}")
                }
                Err((field, why)) => {
                    format!(
                        "{who} asked to start: refused, the exercise is not valid ({field}: {why})"
                    )
                }
            },
            SessionAction::Pause | SessionAction::Resume if running => {
                let pause = m.action == SessionAction::Pause;
                self.console.set_paused(pause);
                self.act(ConsoleAction::Pause(pause));
                format!(
                    "session {} from the ward by {who}",
                    if pause { "paused" } else { "resumed" }
                )
            }
            SessionAction::Stop if running => {
                self.act(ConsoleAction::Stop);
                format!("session ended from the ward by {who}")
            }
            _ => format!(
                "{who} asked to {:?} the session: nothing is running",
                m.action
            ),
        }
    }

    /// The console's device lines.
    pub(super) fn update_device_view(&mut self) {
        if self.running.is_none() {
            return;
        }
        let h = self.haptic_stats;
        let language = self.console.language;
        let values = [
            ("ticks", h.ticks.to_string()),
            ("overruns", h.overruns.to_string()),
            ("late", language.number(h.lateness_max * 1e6, 0)),
            ("work", language.number(h.work_mean * 1e6, 1)),
        ];
        self.console.device.haptic = tr_with(language, "haptic-thread-stats", &values);
        if let Some(s) = &self.status {
            self.console.device.state = Some(s.state);
            self.console.device.cause = s.cause.clone();
            self.console.device.insecure_listen = s.insecure_listen.clone();
        }
    }

    /// A game that is over ends the session (its records, and its recording a second later).
    pub(super) fn check_session_end(&mut self, now: f64) {
        self.console.device.state_age = now - self.last_state_at;
        if let Some(s) = &self.snapshot
            && s.done
            && self.done_seen_at.is_none()
        {
            self.done_seen_at = Some(now);
            self.console.set_running(false);
            self.end_session_records(false);
            if self.recording.is_some() {
                // A second more on record after the end.
                self.recording_ends_at = Some(now + 1.0);
            }
        }
        self.check_recording_failure();
        if self.recording_ends_at.is_some_and(|t| now >= t) {
            self.end_recording();
        }
    }
}
