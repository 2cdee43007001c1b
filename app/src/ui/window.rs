//! The native window: the bedside patient view (the game's 3D scene, one instruction at a time in
//! large type, progress, and the stop button — also the space bar — always visible) and the
//! therapist console beside it (F2 shows or hides it; F11 toggles full screen).

use crate::live::device_link::{DeviceChoice, DeviceLink, connect};
use crate::live::haptic::{HapticCommand, HapticShared, HapticStats, Snapshot, run_haptic_loop};
use crate::recording::{
    Record, Recorder, RecorderHandle, RecordingSummary, SessionInfo, recording_path,
};
use crate::render::{Camera, SceneCallback, WindowScene};
use crate::ui::console::{ConsoleAction, ConsolePanel, DeviceView, save_preset};
use crossbeam_queue::ArrayQueue;
use egui::{Color32, RichText};
use rehab_device::protocol::{ControlAction, StatsMsg, StatusMsg};
use rehab_games::activity::Activity;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;
use rehab_games::scene::{CameraPreset, Colour, Scene, SceneItem, Shape};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc;

/// Force arrow scale, m per N.
const ARROW_M_PER_N: f64 = 0.008;

/// Options of the window.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    /// Which device.
    pub device: DeviceChoice,
    /// Start full screen.
    pub fullscreen: bool,
    /// Show the console at start.
    pub console: bool,
    /// Exercise preset to select at start (by name).
    pub exercise: Option<String>,
    /// Start it at once with the virtual patient playing (demos and window tests).
    pub autostart: bool,
    /// Window tests: save `playing.png` here 4 s into the exercise and `done.png` once it is
    /// over, then quit.
    pub screenshot_dir: Option<std::path::PathBuf>,
    /// Quit after this many seconds whatever happens (window tests).
    pub quit_after: Option<f64>,
    /// Do not draw the 3D scene (text and console only): low-power PCs and benchmarks.
    pub no_scene: bool,
    /// Pseudonymous id of the patient playing (written in the recordings).
    pub patient_id: String,
    /// The data directory: every session is recorded to its `recordings/`.
    pub data_dir: std::path::PathBuf,
    /// Record the sessions (on unless asked otherwise).
    pub record: bool,
    /// The virtual assistant's settings (`None`: no assistant).
    pub assistant: Option<crate::ui::assistant::AssistantConfig>,
}

/// The session being recorded.
struct ActiveRecording {
    recorder: Recorder,
    /// The UI's end: safety status and loop statistics.
    handle: RecorderHandle,
}

struct Running {
    link: DeviceLink,
    shared: Arc<HapticShared>,
    stats: Arc<ArrayQueue<HapticStats>>,
    thread: Option<std::thread::JoinHandle<()>>,
    status: mpsc::Receiver<StatusMsg>,
    device_stats: mpsc::Receiver<StatsMsg>,
    rejected: mpsc::Receiver<rehab_device::protocol::RejectedMsg>,
    input: mpsc::Receiver<rehab_device::protocol::InputMsg>,
}

impl Running {
    fn start(choice: &DeviceChoice) -> Result<Self, String> {
        let (link, streams) = connect(choice).map_err(|e| e.to_string())?;
        let shared = Arc::new(HapticShared::default());
        let stats = Arc::new(ArrayQueue::new(4));
        let client = Arc::clone(&link.client);
        let (thread_shared, thread_stats) = (Arc::clone(&shared), Arc::clone(&stats));
        let state = streams.state;
        #[allow(clippy::disallowed_methods)] // The haptic thread is the app's one real-time thread.
        let thread = std::thread::Builder::new()
            .name("haptic".into())
            .spawn(move || run_haptic_loop(&thread_shared, &client, &state, &thread_stats))
            .map_err(|e| format!("starting the haptic thread: {e}"))?;
        let _ = link.client.control(ControlAction::Arm);
        Ok(Self {
            link,
            shared,
            stats,
            thread: Some(thread),
            status: streams.status,
            device_stats: streams.stats,
            rejected: streams.rejected,
            input: streams.input,
        })
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The app.
pub struct RehabApp {
    options: WindowOptions,
    running: Option<Running>,
    error: Option<String>,
    console: ConsolePanel,
    show_console: bool,
    snapshot: Option<Snapshot>,
    status: Option<StatusMsg>,
    last_state_at: f64,
    haptic_stats: HapticStats,
    camera: Option<CameraPreset>,
    left_handed_view: bool,
    started_at: f64,
    done_seen_at: Option<f64>,
    /// Haptic time the running game started at, s (for the records' active time).
    game_started_at: Option<f64>,
    assistant: Option<crate::ui::assistant::VirtualAssistant>,
    speaker: Option<crate::ui::assistant::Speaker>,
    /// The assistant's latest words for the patient, until (UI time, s).
    assistant_line: Option<(String, f64)>,
    /// The assistant's alert for the therapist, until acknowledged.
    assistant_alert: Option<String>,
    /// Assistant messages waiting for the next frame's clock.
    assistant_pending: Vec<crate::ui::assistant::AssistantMessage>,
    restart_pending: bool,
    /// Where the mouse drags the hand to, m (while dragging).
    mouse_target: Option<[f64; 3]>,
    /// Arm once the device reports idle (it needs our heartbeats first).
    arm_pending: bool,
    last_arm_at: f64,
    /// Frame intervals, s (for the summary at exit).
    frame_times: Vec<f64>,
    last_frame_at: Option<f64>,
    screenshot_dir_shots: u8,
    recording: Option<ActiveRecording>,
    /// When the recording of a finished game ends (a second after the end, on record).
    recording_ends_at: Option<f64>,
    /// Lines from recorders closing in the background.
    recordings_closed: (mpsc::Sender<String>, mpsc::Receiver<String>),
    /// The running session's recording failed (a full disk): reported once, written to the
    /// session's records.
    recording_failure: Option<String>,
    /// The threads closing them (joined at exit, so no file is left half-written).
    closing: Vec<std::thread::JoinHandle<()>>,
}

impl RehabApp {
    /// Builds the app: connects the device (starting the embedded one), starts the haptic thread,
    /// and registers the scene renderer with egui-wgpu.
    pub fn new(cc: &eframe::CreationContext<'_>, options: WindowOptions) -> Self {
        let assistant_config = options.assistant;
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            let scene = WindowScene::new(&rs.device, rs.target_format);
            rs.renderer.write().callback_resources.insert(scene);
        }
        cc.egui_ctx.set_zoom_factor(1.0);
        let (profile, patient) = match &options.device {
            DeviceChoice::Embedded { profile, patient } => (
                profile.clone(),
                patient.clone().unwrap_or_else(|| "healthy".into()),
            ),
            DeviceChoice::Remote { .. } => (String::new(), "healthy".into()),
        };
        let dir = rehab_device::profile::default_profile_dir().join("../exercises");
        let mut console = ConsolePanel::new(&dir, &profile, &patient);
        console
            .patients
            .open_records(&crate::clinic::records::Records::default_path(
                &options.data_dir,
            ));
        if let Some(e) = &options.exercise
            && !console.select(e)
        {
            console.log(format!("no exercise preset named {e:?}"));
        }
        let mut app = Self {
            show_console: options.console,
            options,
            running: None,
            error: None,
            console,
            snapshot: None,
            status: None,
            last_state_at: 0.0,
            haptic_stats: HapticStats::default(),
            camera: None,
            left_handed_view: false,
            started_at: 0.0,
            done_seen_at: None,
            game_started_at: None,
            assistant: assistant_config.map(crate::ui::assistant::VirtualAssistant::new),
            speaker: assistant_config
                .filter(|a| a.speak)
                .and_then(|_| crate::ui::assistant::Speaker::find()),
            assistant_line: None,
            assistant_alert: None,
            assistant_pending: Vec::new(),
            restart_pending: false,
            mouse_target: None,
            arm_pending: true,
            last_arm_at: f64::NEG_INFINITY,
            frame_times: Vec::new(),
            last_frame_at: None,
            screenshot_dir_shots: 0,
            recording: None,
            recording_ends_at: None,
            recordings_closed: mpsc::channel(),
            recording_failure: None,
            closing: Vec::new(),
        };
        app.connect(&cc.egui_ctx);
        if app.options.autostart {
            app.act(ConsoleAction::AutoPlay(true));
            if let Ok(e) = app.console.exercise() {
                app.act(ConsoleAction::Start(Box::new(e)));
            }
        }
        app
    }

    fn connect(&mut self, ctx: &egui::Context) {
        self.end_recording();
        self.running = None;
        match Running::start(&self.options.device) {
            Ok(r) => {
                self.console.device = DeviceView {
                    id: r.link.client.keys().id.clone(),
                    profile: r.link.profile.name.clone(),
                    embedded: r.link.embedded.is_some(),
                    ..DeviceView::default()
                };
                self.console.log(format!(
                    "connected to {} ({})",
                    r.link.client.keys().id,
                    r.link.profile.name
                ));
                self.running = Some(r);
                self.error = None;
                self.last_state_at = ctx.input(|i| i.time);
            }
            Err(e) => self.error = Some(e),
        }
    }

    fn act(&mut self, action: ConsoleAction) {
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
                    self.console
                        .log(format!("sessions are now recorded for patient {patient}"));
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
                self.arm_pending = true;
                self.console.log("reset; arming".into());
            }
            ConsoleAction::AutoPlay(a) => {
                let _ = r.shared.commands.push(HapticCommand::AutoPlay(a));
            }
            ConsoleAction::SavePreset(path, exercise) => {
                let line = match save_preset(&path, &exercise) {
                    Ok(()) => format!("preset saved to {}", path.display()),
                    Err(e) => format!("preset not saved: {e}"),
                };
                self.console.log(line);
            }
            ConsoleAction::SelectPatient(p) => {
                self.console
                    .log(format!("sessions are now recorded for patient {p}"));
                self.options.patient_id = p;
            }
            ConsoleAction::RestartDevice { profile, patient } => {
                self.options.device = DeviceChoice::Embedded {
                    profile,
                    patient: Some(patient),
                };
                self.console.set_running(false);
                self.restart_pending = true;
            }
        }
    }

    /// Starts `exercise` (recorded, and written to the patient's records when the patient is
    /// registered), from a prescription if given.
    fn start_exercise(&mut self, exercise: &Exercise, prescription_id: Option<i64>) {
        // A replayed path is held to the device's own tracking tolerance.
        let mut exercise = exercise.clone();
        if let (Exercise::Activity(Activity::Path(c)), Some(r)) = (&mut exercise, &self.running) {
            c.tracking_tolerance = r.link.profile.control.tracking_tolerance.clamp(0.001, 0.1);
        }
        let exercise = &exercise;
        let game = match exercise.start() {
            Ok(game) => game,
            Err(e) => {
                self.console.log(format!("cannot start: {e}"));
                return;
            }
        };
        // The exercise's forces and speeds against this device's stops.
        if let Some(r) = &self.running
            && let Err(e) = crate::live::exercise_limits::check_exercise(exercise, &r.link.profile)
        {
            self.console.log(format!("cannot start: {e}"));
            return;
        }
        // A session still open in the records ends here.
        self.end_session_records(true);
        self.arm_pending = true;
        let recording = self.begin_recording(exercise, game.kind().as_str());
        let Some(r) = &self.running else {
            return;
        };
        if let Some(line) = recording {
            self.console.log(line);
        }
        if r.shared.commands.push(HapticCommand::Start(game)).is_ok() {
            let started_at = r.shared.haptic_time();
            self.game_started_at = Some(started_at);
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
            self.console.log("exercise started".into());
        }
    }

    /// Shows (and speaks) what the assistant says; an alert goes to the therapist.
    fn assistant_says(
        &mut self,
        m: crate::ui::assistant::AssistantMessage,
        now: f64,
        lines: &mut Vec<String>,
    ) {
        use crate::ui::assistant::MessageKind;
        if m.kind == MessageKind::Alert {
            lines.push(format!("ASSISTANT ALERT: {}", m.text));
            self.assistant_alert = Some(m.text);
            return;
        }
        lines.push(format!("assistant: {}", m.text));
        if let Some(s) = self.speaker.as_mut()
            && let Err(e) = s.say(&m.text)
        {
            lines.push(format!("speech ({}): {e}", s.program().display()));
            self.speaker = None;
        }
        self.assistant_line = Some((m.text, now + 8.0));
    }

    /// Writes the running session's outcome to the records (once).
    fn end_session_records(&mut self, stopped: bool) {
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
    fn check_recording_failure(&mut self) {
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
    fn begin_recording(&mut self, exercise: &Exercise, game: &str) -> Option<String> {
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
        );
        let path = recording_path(&self.options.data_dir, &info.header);
        match Recorder::start(&path, info) {
            Ok(recorder) => {
                if r.shared
                    .commands
                    .push(HapticCommand::Record(Some(recorder.handle())))
                    .is_err()
                {
                    return Some("NOT RECORDED: the haptic thread's command queue is full".into());
                }
                let handle = recorder.handle();
                self.recording = Some(ActiveRecording { recorder, handle });
                self.recording_ends_at = None;
                Some(format!("recording to {}", path.display()))
            }
            Err(e) => {
                tracing::error!(error = %e, "the session is not recorded");
                Some(format!("NOT RECORDED: {e}"))
            }
        }
    }

    /// Ends the recording, if any: the haptic thread lets go of it and the file is closed in the
    /// background (the console hears when it is).
    fn end_recording(&mut self) {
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
        #[allow(clippy::disallowed_methods)] // Closing the file must not hold up a frame.
        let spawned = std::thread::Builder::new()
            .name("recorder close".into())
            .spawn(move || {
                let _ = done.send(closed_line(&path, active.recorder.finish()));
            });
        match spawned {
            Ok(t) => self.closing.push(t),
            Err(e) => self
                .console
                .log(format!("closing the recording {shown}: {e}")),
        }
        self.closing.retain(|t| !t.is_finished());
    }

    fn console_running(&self) -> bool {
        self.snapshot
            .as_ref()
            .is_some_and(|s| s.game.is_some() && !s.done)
    }

    fn drain(&mut self, now: f64) {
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
            self.snapshot = Some(s);
        }
        let mut lines = Vec::new();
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
        while let Some(p) = r.shared.plot.pop() {
            self.console.push_plot(p);
        }
        while let Some(s) = r.stats.pop() {
            self.haptic_stats = s;
        }
        let rec = self.recording.as_ref().map(|a| &a.handle);
        while let Ok(s) = r.status.try_recv() {
            if let Some(h) = rec {
                h.record(r.shared.haptic_time(), Record::Status(s.clone()));
            }
            if self.status.as_ref().is_none_or(|o| o.state != s.state) {
                lines.push(format!("safety: {} ({})", s.state, s.cause));
            }
            self.status = Some(s);
        }
        while let Ok(s) = r.device_stats.try_recv() {
            if let Some(h) = rec {
                h.record(r.shared.haptic_time(), Record::Stats(s));
            }
            self.console.device.stats = format!(
                "device loop {:.0} Hz: p99 late {:.0} µs, max {:.0} µs, overruns {}, drops {}",
                s.rate_hz,
                s.lateness_p99 * 1e6,
                s.lateness_max * 1e6,
                s.overruns,
                s.samples_dropped
            );
        }
        while let Ok(m) = r.rejected.try_recv() {
            lines.push(format!("device refused {}: {}", m.key, m.reason));
        }
        // The therapist's button on the device marks a via point while teaching.
        let teaching = self
            .snapshot
            .as_ref()
            .is_some_and(|s| s.game == Some(GameKind::Teach));
        while let Ok(m) = r.input.try_recv() {
            if m.pressed && teaching {
                let _ = r.shared.commands.push(HapticCommand::MarkViaPoint);
                lines.push("via point marked from the device's button".into());
            }
        }
        while let Ok(line) = self.recordings_closed.1.try_recv() {
            lines.push(line);
        }
        for l in lines {
            self.console.log(l);
        }
        let h = self.haptic_stats;
        self.console.device.haptic = format!(
            "haptic thread {} ticks: overruns {}, max late {:.0} µs, work {:.1} µs",
            h.ticks,
            h.overruns,
            h.lateness_max * 1e6,
            h.work_mean * 1e6
        );
        if let Some(s) = &self.status {
            self.console.device.state = s.state.clone();
            self.console.device.cause = s.cause.clone();
            self.console.device.insecure_listen = s.insecure_listen.clone();
            if self.arm_pending {
                if s.state == "armed" {
                    self.arm_pending = false;
                } else if s.state == "idle" && now - self.last_arm_at > 0.25 {
                    self.last_arm_at = now;
                    let _ = r.link.client.control(ControlAction::Arm);
                }
            }
        }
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

    fn patient_view(&mut self, ui: &mut egui::Ui) {
        let snapshot = self.snapshot.clone();
        let stopped = self
            .status
            .as_ref()
            .is_some_and(|s| matches!(s.state.as_str(), "stopped" | "stopping" | "fault"));
        let big = |t: &str| RichText::new(t).size(34.0).strong();
        ui.horizontal(|ui| {
            let text = snapshot
                .as_ref()
                .and_then(|s| s.scene.text.first().cloned())
                .unwrap_or_else(|| "Welcome — your therapist will start the exercise".into());
            ui.label(big(&text).color(Color32::from_rgb(20, 30, 50)));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let stop = egui::Button::new(
                    RichText::new("  STOP  ")
                        .size(34.0)
                        .strong()
                        .color(Color32::WHITE),
                )
                .fill(Color32::from_rgb(190, 30, 30))
                .min_size(egui::vec2(180.0, 64.0));
                if ui
                    .add(stop)
                    .on_hover_text("Emergency stop (space bar)")
                    .clicked()
                {
                    self.act(ConsoleAction::EmergencyStop);
                }
            });
        });
        if let Some(e) = &self.error {
            ui.label(big("The robot is not connected").color(Color32::from_rgb(190, 30, 30)));
            ui.label(RichText::new(e).size(18.0));
            if ui.button(RichText::new("Try again").size(24.0)).clicked() {
                let ctx = ui.ctx().clone();
                self.connect(&ctx);
            }
            return;
        }
        if stopped {
            ui.label(
                big("Stopped — rest your arm; your therapist will restart")
                    .color(Color32::from_rgb(190, 30, 30)),
            );
        } else if self.console.device.state_age > 0.5 && self.running.is_some() {
            ui.label(
                big("The robot does not answer — please wait for your therapist")
                    .color(Color32::from_rgb(190, 30, 30)),
            );
        }
        if let Some(s) = &snapshot {
            let (done, total) = s.progress;
            if total > 0 {
                ui.horizontal(|ui| {
                    ui.label(RichText::new(format!("{done} of {total}")).size(26.0));
                    ui.add(
                        egui::ProgressBar::new(done as f32 / total as f32)
                            .desired_height(22.0)
                            .fill(Color32::from_rgb(60, 150, 90)),
                    );
                });
            }
            for line in s.scene.text.iter().skip(1) {
                ui.label(RichText::new(line).size(24.0));
            }
        }
        let now = ui.input(|i| i.time);
        if let Some((line, until)) = &self.assistant_line {
            if now < *until {
                ui.label(
                    RichText::new(line)
                        .size(26.0)
                        .italics()
                        .color(Color32::from_rgb(30, 90, 160)),
                );
            } else {
                self.assistant_line = None;
            }
        }
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let scene = self.decorated_scene(snapshot.as_ref());
        let preset = self.camera.unwrap_or(scene.camera);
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
                (response.interact_pointer_pos(), &snapshot, &self.running)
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
        ui.horizontal(|ui| {
            ui.label("View");
            for (p, name) in [
                (None, "game's"),
                (Some(CameraPreset::Top), "top"),
                (Some(CameraPreset::Perspective), "perspective"),
                (Some(CameraPreset::FirstPerson), "first person"),
            ] {
                ui.selectable_value(&mut self.camera, p, name);
            }
            ui.checkbox(&mut self.left_handed_view, "console on the left");
        });
    }

    /// The game's scene plus the force arrow at the hand.
    fn decorated_scene(&self, snapshot: Option<&Snapshot>) -> Scene {
        let Some(s) = snapshot else {
            return Scene::default();
        };
        let mut scene = (*s.scene).clone();
        let f = s.rendered_force;
        let size = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if size > 0.3 {
            let from = s.hand.position;
            let to = [
                from[0] + f[0] * ARROW_M_PER_N,
                from[1] + f[1] * ARROW_M_PER_N,
                from[2] + f[2] * ARROW_M_PER_N,
            ];
            scene.items.push(SceneItem {
                name: "force".into(),
                shape: Shape::Segment {
                    from,
                    to,
                    width: 0.004,
                },
                position: from,
                colour: Colour([0.9, 0.45, 0.1, 1.0]),
            });
        }
        scene
    }
}

fn describe(e: &GameEvent) -> String {
    let what = match &e.kind {
        EventKind::TargetShown { reach, direction } => format!("target {direction} (#{reach})"),
        EventKind::TargetReached { reach, duration } => {
            format!("reached #{reach} in {duration:.1} s")
        }
        EventKind::ReachTimedOut { reach } => format!("timed out #{reach}"),
        EventKind::AssistanceChanged {
            direction,
            stiffness,
            movement_time,
        } => format!("assistance {direction}: {stiffness:.1} N/m, {movement_time:.1} s"),
        EventKind::Collision { object } => format!("touched {object}"),
        EventKind::Spill {
            fraction,
            remaining,
        } => format!(
            "spilled {:.1} % ({:.0} % left)",
            fraction * 100.0,
            remaining * 100.0
        ),
        EventKind::PhaseChanged {
            phase,
            previous_duration,
        } => format!("phase {phase} (previous {previous_duration:.1} s)"),
        EventKind::Feedback { cue } => format!("cue: {cue}"),
        EventKind::Score { what, score } => format!("score {what}: {:.0} %", score * 100.0),
        EventKind::Completed { reached, total } => format!("completed: {reached} of {total}"),
        EventKind::CycleStarted { cycle, game } => format!("cycle {}: {game}", cycle + 1),
        EventKind::CycleEnded {
            cycle,
            game,
            done,
            total,
            duration,
            ..
        } => format!(
            "cycle {} ({game}) ended: {done} of {total} in {duration:.0} s",
            cycle + 1
        ),
        EventKind::Measurement { what, value, unit } => format!("{what}: {value:.3} {unit}"),
        EventKind::ViaPointMarked { index, position } => format!(
            "via point {index} at ({:.3}, {:.3}, {:.3}) m",
            position[0], position[1], position[2]
        ),
    };
    format!("{:>7.2} s  {what}", e.time)
}

/// Sends the emergency stop of the console's or the patient view's stop button (or the space
/// bar); returns the line for the event log.
pub fn send_emergency_stop(client: &rehab_device::client::DeviceClient) -> String {
    match client.emergency_stop("app", "stop button") {
        Ok(()) => "EMERGENCY STOP sent".into(),
        Err(e) => format!("EMERGENCY STOP could not be sent: {e}"),
    }
}

/// Asks for a screenshot of the window, saved as PNG at `path`; closes the window after if asked.
fn request_screenshot(ctx: &egui::Context, path: std::path::PathBuf, close_after: bool) {
    let close = ctx.clone();
    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
        egui::ScreenshotCallback::new(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let saved = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
                .ok_or_else(|| "bad screenshot".to_string())
                .and_then(|img| img.save(&path).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => tracing::info!(path = %path.display(), "screenshot saved"),
                Err(e) => {
                    tracing::error!(path = %path.display(), error = %e, "screenshot not saved")
                }
            }
            if close_after {
                close.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            close.request_repaint();
        }),
    ));
}

/// The console's line for a closed recording.
fn closed_line(
    path: &std::path::Path,
    result: Result<RecordingSummary, crate::recording::RecordingError>,
) -> String {
    match result {
        Ok(s) if s.lost == 0 => format!(
            "recording saved: {} ({} messages, {} kB)",
            path.display(),
            s.messages,
            s.bytes / 1000
        ),
        Ok(s) => format!(
            "recording saved: {} ({} messages; {} records LOST to a full queue)",
            path.display(),
            s.messages,
            s.lost
        ),
        Err(e) => format!("the recording failed: {e}"),
    }
}

impl Drop for RehabApp {
    fn drop(&mut self) {
        // Stop the haptic thread (it lets go of the recorder), then close the file here: the
        // process is ending and must not lose the session's end.
        self.running = None;
        if let Some(active) = self.recording.take() {
            drop(active.handle);
            let path = active.recorder.path().to_owned();
            tracing::info!("{}", closed_line(&path, active.recorder.finish()));
        }
        for t in self.closing.drain(..) {
            let _ = t.join();
        }
        while let Ok(line) = self.recordings_closed.1.try_recv() {
            tracing::info!("{line}");
        }
        let mut t = std::mem::take(&mut self.frame_times);
        if t.len() > 10 {
            t.sort_by(f64::total_cmp);
            let pick = |q: f64| t[((t.len() - 1) as f64 * q) as usize] * 1e3;
            let h = self.haptic_stats;
            tracing::info!(
                frames = t.len(),
                frame_p50_ms = pick(0.5),
                frame_p99_ms = pick(0.99),
                haptic_ticks = h.ticks,
                haptic_overruns = h.overruns,
                haptic_max_late_us = h.lateness_max * 1e6,
                haptic_work_us = h.work_mean * 1e6,
                "session summary"
            );
        }
    }
}

impl eframe::App for RehabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = ctx.input(|i| i.time);
        if self.started_at == 0.0 {
            self.started_at = now;
        }
        if let Some(last) = self.last_frame_at {
            self.frame_times.push(now - last);
        }
        self.last_frame_at = Some(now);
        if self.restart_pending {
            self.restart_pending = false;
            self.connect(&ctx);
        }
        self.drain(now);
        let mut said = Vec::new();
        for m in std::mem::take(&mut self.assistant_pending) {
            self.assistant_says(m, now, &mut said);
        }
        for l in said {
            self.console.log(l);
        }
        let (space, f2, f11, mark) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::F2),
                i.key_pressed(egui::Key::F11),
                i.key_pressed(egui::Key::M),
            )
        });
        // M marks a via point while teaching (unless typing into a field).
        if mark
            && !ctx.egui_wants_keyboard_input()
            && self
                .snapshot
                .as_ref()
                .is_some_and(|s| s.game == Some(GameKind::Teach))
        {
            self.act(ConsoleAction::MarkViaPoint);
        }
        if space {
            self.act(ConsoleAction::EmergencyStop);
        }
        if f2 {
            self.show_console = !self.show_console;
        }
        if f11 {
            self.options.fullscreen = !self.options.fullscreen;
            ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(self.options.fullscreen));
        }
        if self.show_console {
            let side = if self.left_handed_view {
                egui::Panel::left("console")
            } else {
                egui::Panel::right("console")
            };
            let actions = side
                .resizable(true)
                .default_size(460.0)
                .show(ui, |ui| {
                    if let Some(alert) = self.assistant_alert.clone() {
                        egui::Frame::default()
                            .fill(Color32::from_rgb(250, 225, 200))
                            .inner_margin(6.0)
                            .show(ui, |ui| {
                                ui.label(
                                    RichText::new(format!("Assistant: {alert}"))
                                        .strong()
                                        .color(Color32::from_rgb(150, 40, 0)),
                                );
                                if ui.button("Acknowledge").clicked() {
                                    self.assistant_alert = None;
                                }
                            });
                    }
                    egui::ScrollArea::vertical()
                        .id_salt("console scroll")
                        .show(ui, |ui| self.console.ui(ui))
                        .inner
                })
                .inner;
            for a in actions {
                self.act(a);
            }
        }
        egui::CentralPanel::default()
            .frame(
                egui::Frame::default()
                    .fill(Color32::from_rgb(225, 232, 240))
                    .inner_margin(12.0),
            )
            .show(ui, |ui| self.patient_view(ui));
        // Window tests: a screenshot while playing, one once the game is over, then quit.
        if let Some(dir) = self.options.screenshot_dir.clone() {
            let playing_for = self.snapshot.as_ref().map_or(0.0, |s| s.time);
            if self.screenshot_dir_shots == 0 && self.console_running() && playing_for > 4.0 {
                self.screenshot_dir_shots = 1;
                request_screenshot(&ctx, dir.join("playing.png"), false);
            }
            if let Some(done_at) = self.done_seen_at
                && now - done_at > 1.0
                && self.screenshot_dir_shots < 2
            {
                self.screenshot_dir_shots = 2;
                request_screenshot(&ctx, dir.join("done.png"), true);
            }
        }
        if let Some(q) = self.options.quit_after
            && now - self.started_at > q
        {
            tracing::warn!(seconds = q, "quitting after --quit-after");
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ctx.request_repaint();
    }
}
