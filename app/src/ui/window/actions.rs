//! The therapist's actions (from the console, the keys, the STOP button) carried out: the
//! device commands, starting and stopping a game with its recording and records, the assistant's
//! words.

use super::*;

impl RehabApp {
    /// An event-log line in the console's language ([`crate::ui::tr_with`]).
    pub(super) fn say(&self, id: &str, values: &[(&str, String)]) -> String {
        crate::ui::tr_with(self.console.language, id, values)
    }

    pub(super) fn act(&mut self, action: ConsoleAction) {
        let Some(r) = &self.running else {
            return;
        };
        match action {
            ConsoleAction::Start(exercise) => self.start_exercise(&exercise, None),
            ConsoleAction::StartFor {
                exercise,
                patient,
                prescription_id,
            } => {
                if self.options.patient_id != patient {
                    let line = self.say("log-recorded-for", &[("patient", patient.clone())]);
                    self.console.log(line);
                    self.options.patient_id = patient.clone();
                    self.console.patients.in_use = Some(patient);
                }
                self.start_exercise(&exercise, prescription_id);
            }
            ConsoleAction::MarkViaPoint => {
                let _ = r.shared.commands.push(HapticCommand::MarkViaPoint);
            }
            ConsoleAction::FinishTeaching => {
                let _ = r.shared.commands.push(HapticCommand::FinishTeaching);
            }
            ConsoleAction::Pause(p) => {
                let _ = r.shared.commands.push(HapticCommand::Pause(p));
            }
            ConsoleAction::Stop => {
                let _ = r.shared.commands.push(HapticCommand::Stop);
                self.console.set_running(false);
                self.end_session_records(true);
                self.end_recording();
            }
            ConsoleAction::EmergencyStop => {
                let line = send_emergency_stop(&r.link.client);
                self.console.log(line);
            }
            ConsoleAction::Reset => {
                let _ = r.link.client.control(ControlAction::Reset);
                if let Some(r) = &mut self.running {
                    r.request_arm();
                }
                self.console.log(self.say("log-reset-arming", &[]));
            }
            ConsoleAction::AutoPlay(a) => {
                let _ = r.shared.commands.push(HapticCommand::AutoPlay(a));
            }
            ConsoleAction::SavePreset(path, exercise) => {
                let line = match save_preset(&path, &exercise) {
                    Ok(()) => {
                        self.console.preset_saved(&path);
                        self.say("log-preset-saved", &[("file", path.display().to_string())])
                    }
                    Err(e) => self.say("log-preset-not-saved", &[("error", e.to_string())]),
                };
                self.console.log(line);
            }
            ConsoleAction::SelectPatient(p) => {
                let line = self.say("log-recorded-for", &[("patient", p.clone())]);
                self.console.log(line);
                self.options.patient_id = p;
            }
            ConsoleAction::RestartDevice { profile, patient } => {
                let (ward, emg) = match &self.options.device {
                    DeviceChoice::Embedded { ward, emg, .. } => (ward.clone(), emg.clone()),
                    DeviceChoice::Remote { .. } => (None, None),
                };
                self.options.device = DeviceChoice::Embedded {
                    profile,
                    patient: Some(patient),
                    ward,
                    emg,
                };
                self.console.set_running(false);
                self.restart_pending = true;
            }
        }
    }

    /// Starts `exercise` (recorded, and written to the patient's records when the patient is
    /// registered), from a prescription if given.
    pub(super) fn start_exercise(&mut self, exercise: &Exercise, prescription_id: Option<i64>) {
        // A replayed path is held to the device's own tracking tolerance.
        let mut exercise = exercise.clone();
        if let (Exercise::Activity(Activity::Path(c)), Some(r)) = (&mut exercise, &self.running) {
            c.tracking_tolerance = r.link.profile.control.tracking_tolerance.clamp(0.001, 0.1);
        }
        let exercise = &exercise;
        let game = match exercise.start() {
            Ok(game) => game,
            Err(e) => {
                self.console
                    .log(self.say("log-cannot-start", &[("error", e.to_string())]));
                return;
            }
        };
        // The exercise's forces and speeds against this device's stops.
        if let Some(r) = &self.running
            && let Err(e) = crate::live::exercise_limits::check_exercise(exercise, &r.link.profile)
        {
            self.console
                .log(self.say("log-cannot-start", &[("error", e.to_string())]));
            return;
        }
        // A session still open in the records ends here.
        self.end_session_records(true);
        if let Some(r) = &mut self.running {
            r.request_arm();
        }
        let game_kind = game.kind().as_str();
        // The arm reconstructed: the game's, with the patient's own limb lengths (their record).
        let limbs = self.console.patient_limbs;
        let arm = self.running.as_ref().and_then(|r| {
            crate::patient::arm::recorded_arm(&r.link.profile, game.arm(), limbs.as_ref())
        });
        let recording = self.begin_recording(exercise, game_kind, arm);
        let Some(r) = &self.running else {
            return;
        };
        if let Some(line) = recording {
            self.console.log(line);
        }
        let _ = r.shared.commands.push(HapticCommand::PatientLimbs(limbs));
        if r.shared.commands.push(HapticCommand::Start(game)).is_ok() {
            let started_at = r.shared.haptic_time();
            self.game_started_at = Some(started_at);
            self.playing_exercise = self
                .console
                .selected_preset_name()
                .unwrap_or(game_kind)
                .to_owned();
            if let Some(a) = self.assistant.as_mut() {
                let first_time = self
                    .console
                    .patients
                    .program
                    .sessions_count(&self.options.patient_id)
                    == Some(0);
                let messages = a.session_started(exercise.kind(), first_time, started_at);
                self.assistant_pending.extend(messages);
            }
            let file = self
                .recording
                .as_ref()
                .map(|a| a.recorder.path().display().to_string());
            self.console.patients.session_started(
                &self.options.patient_id,
                prescription_id,
                exercise,
                file.as_deref(),
            );
            self.console.set_running(true);
            self.done_seen_at = None;
            self.console.log(self.say("log-exercise-started", &[]));
        }
    }

    /// Shows (and speaks) what the assistant says; an alert goes to the therapist.
    pub(super) fn assistant_says(
        &mut self,
        m: crate::ui::assistant::AssistantMessage,
        now: f64,
        lines: &mut Vec<String>,
    ) {
        use crate::ui::assistant::MessageKind;
        use rehab_games::language::phrase;
        // The therapist reads the log and the alert in the console's language; the patient
        // reads and hears the rest in theirs.
        let console = phrase(self.console.language, &m.text);
        if m.kind == MessageKind::Alert {
            lines.push(self.say("log-assistant-alert", &[("alert", console)]));
            self.assistant_alert = Some(m.text);
            return;
        }
        lines.push(self.say("log-assistant", &[("words", console)]));
        let patient = self.console.view_style.language;
        let words = phrase(patient, &m.text);
        if let Some(s) = self.speaker.as_mut()
            && let Err(e) = s.say(&words, patient.voice())
        {
            let program = s.program().display().to_string();
            let error = e.to_string();
            lines.push(crate::ui::tr_with(
                self.console.language,
                "log-speech-failed",
                &[("program", program), ("error", error)],
            ));
            self.speaker = None;
        }
        self.assistant_line = Some((words, now + 8.0));
    }
}
