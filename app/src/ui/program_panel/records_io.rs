//! What the program reads from and writes to the records, outside the drawing: the prescription,
//! the taught path, the period report, and the session of a registered patient from its start to
//! its outcome.

use super::*;

impl ProgramPanel {
    /// An outcome line in the panel's language, with its values as they came.
    fn say(&self, id: &str, values: &[(&str, String)]) -> String {
        crate::ui::tr_with(self.language, id, values)
    }

    /// Stores the form's prescription (what Prescribe does); a refusal names the field.
    pub fn prescribe(&mut self, records: &mut Records, pseudonym: &str) {
        let choices = self.choices();
        let f = &self.form;
        let exercises: Vec<Activity> = f
            .chosen
            .iter()
            .filter_map(|c| choices.iter().find(|(n, _)| n == c))
            .filter_map(|(_, e)| e.activity().cloned())
            .collect();
        let prescription = Prescription {
            id: 0,
            name: f.name.trim().to_owned(),
            plan: SessionPlan {
                name: f.name.trim().to_owned(),
                cycles: f.cycles,
                exercise_time: f.exercise_time,
                rest_time: f.rest_time,
                repetitions_per_cycle: f.repetitions_per_cycle,
                exercises,
                ..SessionPlan::default()
            },
            sessions_per_week: f.sessions_per_week,
            start_date: f.start_date.trim().to_owned(),
            end_date: (!f.end_date.trim().is_empty()).then(|| f.end_date.trim().to_owned()),
            active: true,
        };
        self.outcome = Some(match records.add_prescription(pseudonym, &prescription) {
            Ok(_) => (
                true,
                self.say("outcome-prescribed", &[("name", prescription.name.clone())]),
            ),
            Err(e) => (
                false,
                self.say("outcome-not-prescribed", &[("error", e.to_string())]),
            ),
        });
        self.reload(records, pseudonym);
    }

    /// Saves the taught path under the typed name.
    pub fn save_taught_path(&mut self, records: &mut Records, pseudonym: &str) {
        let Some(t) = &self.teaching else { return };
        let name = t.name.trim().to_owned();
        self.outcome = Some(match records.add_taught_path(pseudonym, &name, &t.points) {
            Ok(_) => {
                self.teaching = None;
                (
                    true,
                    self.say("outcome-path-saved", &[("name", name.clone())]),
                )
            }
            Err(e) => (
                false,
                self.say("outcome-path-not-saved", &[("error", e.to_string())]),
            ),
        });
        self.reload(records, pseudonym);
    }

    /// Writes the period report (what Write report does) into `reports/`.
    pub fn write_report(&mut self, records: &mut Records, pseudonym: &str) {
        let (from, to) = (
            self.report.from.trim().to_owned(),
            self.report.to.trim().to_owned(),
        );
        let dir = self.reports_dir.join(format!(
            "{pseudonym}_{from}_{to}{}",
            if self.report.blinded { "_blinded" } else { "" }
        ));
        // In the console's language: the therapist who asked reads it.
        let result = crate::clinic::report::period_report(
            records,
            pseudonym,
            (&from, &to),
            self.report.blinded,
            self.language,
        )
        .and_then(|r| r.write(&dir));
        self.outcome = Some(match result {
            Ok(_) => {
                let file = dir.join("report.pdf").display().to_string();
                (true, self.say("outcome-report-written", &[("file", file)]))
            }
            Err(e) => (
                false,
                self.say("outcome-no-report", &[("error", e.to_string())]),
            ),
        });
        self.reload(records, pseudonym);
    }

    /// Opens a report in the desktop's PDF viewer, to read or print it; the viewer is reaped off
    /// the UI thread.
    pub(super) fn open_report(&mut self, pdf: &Path) {
        match std::process::Command::new("xdg-open")
            .arg(pdf)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
        {
            Ok(mut child) => {
                let _ = std::thread::Builder::new()
                    .name("report viewer".into())
                    .spawn(move || child.wait());
            }
            Err(e) => {
                let values = [
                    ("file", pdf.display().to_string()),
                    ("error", e.to_string()),
                ];
                self.outcome = Some((false, self.say("outcome-cannot-open", &values)));
            }
        }
    }

    /// A session of `exercise` started for `pseudonym` (if registered): writes it as running.
    pub fn session_started(
        &mut self,
        records: &mut Records,
        pseudonym: &str,
        prescription_id: Option<i64>,
        exercise: &Exercise,
        recording: Option<&str>,
    ) {
        self.open_session = None;
        if !matches!(exercise, Exercise::Teach(_)) {
            self.teaching = None;
        }
        // A ward's server that cannot be reached: the session's rows wait on disk.
        match records.patient_id(pseudonym) {
            Ok(Some(_)) | Err(crate::clinic::records::RecordError::Unreachable { .. }) => {}
            Ok(None) | Err(_) => return,
        }
        match records.start_session(pseudonym, prescription_id, exercise, recording) {
            Ok(key) => {
                self.open_session = Some(OpenSession {
                    key,
                    pseudonym: pseudonym.to_owned(),
                    log: SessionLog::new(exercise),
                });
            }
            Err(e) => {
                let line = self.say("outcome-session-not-recorded", &[("error", e.to_string())]);
                self.outcome = Some((false, line));
            }
        }
    }

    /// An event of the running game.
    pub fn on_event(&mut self, e: &GameEvent) {
        if let Some(t) = &mut self.teaching {
            match &e.kind {
                EventKind::ViaPointMarked { position, .. } => {
                    t.points.push(*position);
                    t.refusal = None;
                }
                EventKind::Feedback { cue } if cue.contains("via_point") => {
                    t.refusal = Some(cue.replace('_', " "));
                }
                EventKind::Completed { .. } => {
                    t.finished = true;
                    if t.name.is_empty() {
                        t.name = format!("path {}", self.paths.len() + 1);
                    }
                }
                _ => {}
            }
        }
        if let Some(s) = &mut self.open_session {
            s.log.on_event(e);
        }
    }

    /// The running session ended after `elapsed` s of game time (stopped by the therapist when
    /// `stopped`; failed, with the reason, when its recording could not be written): writes its
    /// outcome and, for diagnostics, the measurements.
    pub fn session_ended(
        &mut self,
        records: &mut Records,
        elapsed: f64,
        stopped: bool,
        failure: Option<String>,
    ) {
        let Some(s) = self.open_session.take() else {
            return;
        };
        let outcome = s.log.outcome(elapsed, stopped, failure);
        let mut result = records.finish_session(&s.key, &outcome);
        if result.is_ok() && s.log.kind() == GameKind::Diagnostics && s.log.completed() {
            result = records.add_diagnostics(&s.pseudonym, &diagnostics_of(s.log.measurements()));
            if result.is_ok() {
                self.outcome = Some((true, self.say("outcome-diagnostics-stored", &[])));
            }
        }
        if let Err(e) = result {
            let line = self.say("outcome-session-not-written", &[("error", e.to_string())]);
            self.outcome = Some((false, line));
        } else if let Some(queue) = records.pending().filter(|q| !q.is_empty()) {
            self.outcome = Some((
                false,
                format!(
                    "the records server cannot be reached: {} session rows wait in {} and are \
                     written when it is back",
                    queue.len(),
                    queue.path().display()
                ),
            ));
        }
        self.reload(records, &s.pseudonym);
    }
}

/// The diagnostic rows of a diagnostics session's measurements (axes that moved or were pushed).
fn diagnostics_of(measurements: &[(String, f64)]) -> Vec<Diagnostic> {
    let date = rehab_device::timekeeping::rfc3339_now()[..10].to_owned();
    let get = |k: &str| {
        measurements
            .iter()
            .rev()
            .find(|(w, _)| w == k)
            .map(|(_, v)| *v)
    };
    ["x", "y", "z"]
        .iter()
        .filter_map(|axis| {
            let rom = get(&format!("range_{axis}"));
            let push = get(&format!("max_force_+{axis}"));
            let pull = get(&format!("max_force_-{axis}"));
            (push.is_some() || pull.is_some()).then(|| Diagnostic {
                date: date.clone(),
                axis: (*axis).to_owned(),
                range_of_motion: rom.unwrap_or(0.0).max(0.0),
                max_force_positive: push.unwrap_or(0.0).max(0.0),
                max_force_negative: pull.unwrap_or(0.0).max(0.0),
                recording: None,
            })
        })
        .collect()
}
