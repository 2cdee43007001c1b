//! A window session on record: its MCAP recording (begun at Start, ended a second after the game),
//! its row in the patient's records, and a recorder's failure reported at once.

use super::*;

impl RehabApp {
    /// Writes the running session's outcome to the records (once).
    pub(super) fn end_session_records(&mut self, stopped: bool) {
        self.check_recording_failure();
        let Some(start) = self.game_started_at.take() else {
            return;
        };
        let now = self
            .running
            .as_ref()
            .map_or(start, |r| r.shared.haptic_time());
        self.console
            .patients
            .session_ended(now - start, stopped, self.recording_failure.clone());
    }

    /// Reports the active recording's failure to the console the moment the writer has one.
    pub(super) fn check_recording_failure(&mut self) {
        if self.recording_failure.is_none()
            && let Some(f) = self.recording.as_ref().and_then(|a| a.recorder.failure())
        {
            let f = f.to_owned();
            self.console.log(format!(
                "RECORDING FAILED: {f}; the session goes on unrecorded"
            ));
            self.recording_failure = Some(f);
        }
    }

    /// Starts recording a session of `exercise` (unless recording is off); the haptic thread
    /// adopts the recorder before the game's first tick. Returns the line for the console log.
    pub(super) fn begin_recording(
        &mut self,
        exercise: &Exercise,
        game: &str,
        arm: Option<rehab_games::body::ArmGeometry>,
    ) -> Option<String> {
        self.end_recording();
        self.recording_failure = None;
        if !self.options.record {
            return None;
        }
        let r = self.running.as_ref()?;
        let virtual_patient = match &self.options.device {
            DeviceChoice::Embedded { patient, .. } => patient.clone(),
            DeviceChoice::Remote { .. } => None,
        };
        let info = SessionInfo::new(
            exercise,
            game,
            &r.link.profile,
            virtual_patient.as_deref(),
            &self.options.patient_id,
        )
        .with_emg(r.link.emg_montage.as_ref())
        .with_arm(arm);
        let path = recording_path(&self.options.data_dir, &info.header);
        match Recorder::start_with_live(&path, info, self.options.live.clone()) {
            Ok(recorder) => {
                if r.shared
                    .commands
                    .push(HapticCommand::Record(Some(recorder.handle())))
                    .is_err()
                {
                    return Some(self.say("log-not-recorded-queue", &[]));
                }
                let handle = recorder.handle();
                self.recording = Some(ActiveRecording { recorder, handle });
                self.recording_ends_at = None;
                Some(self.say("log-recording-to", &[("file", path.display().to_string())]))
            }
            Err(e) => {
                tracing::error!(error = %e, "the session is not recorded");
                Some(self.say("log-not-recorded", &[("error", e.to_string())]))
            }
        }
    }

    /// Ends the recording, if any: the haptic thread lets go of it and the file is closed in the
    /// background (the console hears when it is).
    pub(super) fn end_recording(&mut self) {
        self.check_recording_failure();
        self.recording_ends_at = None;
        let Some(active) = self.recording.take() else {
            return;
        };
        if let Some(r) = &self.running {
            let _ = r.shared.commands.push(HapticCommand::Record(None));
        }
        drop(active.handle);
        let done = self.recordings_closed.0.clone();
        let path = active.recorder.path().to_owned();
        let shown = path.display().to_string();
        let archive = self.options.archive.clone();
        #[allow(clippy::disallowed_methods)] // Closing (and archiving) must not hold up a frame.
        let spawned = std::thread::Builder::new()
            .name("recorder close".into())
            .spawn(move || {
                let result = active.recorder.finish();
                let ok = result.is_ok();
                let _ = done.send(ClosedRecording {
                    line: closed_line(&path, result),
                    archived: None,
                });
                // The ward's copy of a complete recording (a network share may be slow: here,
                // off the UI thread); the local file stays as it is whatever happens.
                if let (Some(archive), true) = (archive, ok) {
                    let local = path.display().to_string();
                    let closed =
                        match archive.archive(&path, &crate::clinic::archive::station_name()) {
                            Ok(a) => ClosedRecording {
                                line: format!(
                                    "archived to {} (SHA-256 {})",
                                    a.path.display(),
                                    a.sha256
                                ),
                                archived: Some((local, a)),
                            },
                            Err(e) => ClosedRecording {
                                line: format!("NOT ARCHIVED (kept at {local}): {e}"),
                                archived: None,
                            },
                        };
                    let _ = done.send(closed);
                }
            });
        match spawned {
            Ok(t) => self.closing.push(t),
            Err(e) => self
                .console
                .log(format!("closing the recording {shown}: {e}")),
        }
        self.closing.retain(|t| !t.is_finished());
    }
}
