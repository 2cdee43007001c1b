//! The native window: the bedside patient view (the game's 3D scene, one instruction at a time in
//! large type, progress, and the stop button — also the space bar — always visible) and the
//! therapist console beside it (F2 shows or hides it; F11 toggles full screen).

// The window's jobs, one file each (methods of `RehabApp`).
mod actions;
mod console_window;
pub use console_window::{CONSOLE_WINDOW_TITLE, WindowLayout};
mod drain;
mod frame;
mod pacing;
mod patient_view;
mod session_records;

use crate::clinic::records::Patient;
use crate::live::device_link::DeviceChoice;
use crate::live::haptic::{HapticCommand, HapticStats, Snapshot};
use crate::live::station::Station;
use crate::recording::{Recorder, RecorderHandle, RecordingSummary, SessionInfo, recording_path};
use crate::render::{Camera, SceneCallback, WindowScene};
use crate::ui::console::{ConsoleAction, ConsolePanel, DeviceView, save_preset};
use egui::{Color32, RichText};
use rehab_device::protocol::{
    ControlAction, SessionAction, SessionRequestMsg, StatsMsg, StatusMsg,
};
use rehab_games::activity::Activity;
use rehab_games::event::{EventKind, GameEvent};
use rehab_games::exercise::Exercise;
use rehab_games::game::GameKind;
use rehab_games::scene::{CameraPreset, Scene};
use std::sync::Arc;
use std::sync::mpsc;

/// Frames a second while a game runs.
const GAME_FRAME_RATE_HZ: f64 = 30.0;
/// Frames a second otherwise (the room at rest, the console).
const IDLE_FRAME_RATE_HZ: f64 = 10.0;

/// Options of the window.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    /// Which device.
    pub device: DeviceChoice,
    /// Start full screen.
    pub fullscreen: bool,
    /// Show the console at start.
    pub console: bool,
    /// The console in a window of its own at start (a second screen).
    pub console_window: bool,
    /// Exercise preset to select at start (by name).
    pub exercise: Option<String>,
    /// Start it at once with the virtual patient playing (demos and window tests).
    pub autostart: bool,
    /// Window tests: save `playing.png` here 0.5 s into the exercise and `done.png` once it is
    /// over, then quit.
    pub screenshot_dir: Option<std::path::PathBuf>,
    /// Quit after this many seconds whatever happens (window tests).
    pub quit_after: Option<f64>,
    /// Benchmarks: the frame profile to report when the window closes (`--frame-profile`).
    pub frame_profile: Option<crate::ui::frame_profile::FrameProfile>,
    /// The priority given to a CPU rasteriser's threads (none: left as they are).
    pub rasteriser: Option<rehab_device::thread_priority::LowerPriority>,
    /// The haptic thread's scheduling class.
    pub haptic_priority: rehab_device::thread_priority::RealtimePolicy,
    /// Do not draw the 3D scene (text and console only): low-power PCs and benchmarks.
    pub no_scene: bool,
    /// The scene's rendering quality (`Auto`: by the window's adapter).
    pub quality: crate::render::RenderQuality,
    /// The patient's neglected side at start (the console changes it).
    pub neglect: Option<rehab_games::body::Side>,
    /// The console's language at start (the console changes it).
    pub language: rehab_games::language::Language,
    /// The patient's screen's and voice's language at start (`None`: the patient's record, else
    /// the console's).
    pub patient_language: Option<rehab_games::language::Language>,
    /// Pseudonymous id of the patient playing (written in the recordings).
    pub patient_id: String,
    /// The data directory: every session is recorded to its `recordings/`.
    pub data_dir: std::path::PathBuf,
    /// The records (the data directory's file, or a ward's server: `--records`).
    pub records: crate::clinic::records::RecordsLocation,
    /// Record the sessions (on unless asked otherwise).
    pub record: bool,
    /// The virtual assistant's settings (`None`: no assistant).
    pub assistant: Option<crate::ui::assistant::AssistantConfig>,
    /// The ward's recordings directory: each finished recording is copied there with its
    /// SHA-256 into the records.
    pub archive: Option<crate::clinic::archive::RecordingArchive>,
    /// A Foxglove live server's channels: each session recorded is also served there.
    pub live: Option<crate::recording::live::LiveChannels>,
}

/// A recording closed in the background: the console's line, and its archived copy (the local
/// file's path, the copy) when the ward keeps one.
struct ClosedRecording {
    line: String,
    archived: Option<(String, crate::clinic::archive::Archived)>,
}

/// The session being recorded.
struct ActiveRecording {
    recorder: Recorder,
    /// The UI's end: safety status and loop statistics.
    handle: RecorderHandle,
}

/// The app.
pub struct RehabApp {
    options: WindowOptions,
    running: Option<Station>,
    error: Option<String>,
    console: ConsolePanel,
    show_console: bool,
    /// Where the windows are (the console's own window or not), kept in the data directory.
    layout: WindowLayout,
    snapshot: Option<Snapshot>,
    status: Option<StatusMsg>,
    last_state_at: f64,
    haptic_stats: HapticStats,
    /// The device's control loop's statistics as it last published them (since it started).
    device_loop_stats: StatsMsg,
    camera: Option<CameraPreset>,
    left_handed_view: bool,
    /// Whether the scene renderer is registered with egui-wgpu, so the console's panel can be
    /// filled by its opaque fill ([`crate::render::FillCallback`]).
    opaque_fills: bool,
    /// The view choice's row as tall as it was drawn last frame (it wraps in a narrow view), so
    /// the scene leaves it room.
    view_row_height: f32,
    started_at: f64,
    done_seen_at: Option<f64>,
    /// Haptic time the running game started at, s (for the records' active time).
    game_started_at: Option<f64>,
    /// The preset being played (for the ward's summary).
    playing_exercise: String,
    assistant: Option<crate::ui::assistant::VirtualAssistant>,
    speaker: Option<crate::ui::assistant::Speaker>,
    /// The assistant's latest words for the patient, until (UI time, s).
    assistant_line: Option<(String, f64)>,
    /// The assistant's alert for the therapist, until acknowledged.
    assistant_alert: Option<rehab_games::language::Phrase>,
    /// Assistant messages waiting for the next frame's clock.
    assistant_pending: Vec<crate::ui::assistant::AssistantMessage>,
    restart_pending: bool,
    /// Where the mouse drags the hand to, m (while dragging).
    mouse_target: Option<[f64; 3]>,
    /// Arm once the device reports idle (it needs our heartbeats first).
    /// Frame intervals, s (for the summary at exit).
    frame_times: Vec<f64>,
    pacer: pacing::FramePacer,
    screenshot_dir_shots: u8,
    recording: Option<ActiveRecording>,
    /// When the recording of a finished game ends (a second after the end, on record).
    recording_ends_at: Option<f64>,
    /// Lines from recorders closing in the background.
    recordings_closed: (
        mpsc::Sender<ClosedRecording>,
        mpsc::Receiver<ClosedRecording>,
    ),
    /// The running session's recording failed (a full disk): reported once, written to the
    /// session's records.
    recording_failure: Option<String>,
    /// The threads closing them (joined at exit, so no file is left half-written).
    closing: Vec<std::thread::JoinHandle<()>>,
    /// The ward at a glance in the console, and its window (`--ward-console`).
    ward: Option<crate::ui::ward_console::WardConsole>,
    /// The patient's sound cues.
    sound: crate::audio::SoundBoard,
    /// What the patient view draws over the game for the connected device (its wires), built
    /// once at connect.
    decoration: crate::patient::decoration::SceneDecoration,
}

impl RehabApp {
    /// The console shows the ward (`rehab --ward-console`).
    pub fn with_ward(mut self, ward: crate::ui::ward_console::WardConsole) -> Self {
        self.ward = Some(ward);
        self
    }

    /// Builds the app: connects the device (starting the embedded one), starts the haptic thread,
    /// and registers the scene renderer with egui-wgpu.
    pub fn new(cc: &eframe::CreationContext<'_>, options: WindowOptions) -> Self {
        let assistant_config = options.assistant;
        let opaque_fills = register_scene(cc, options.quality, options.rasteriser);
        cc.egui_ctx.set_zoom_factor(1.0);
        let (profile, patient) = match &options.device {
            DeviceChoice::Embedded {
                profile, patient, ..
            } => (
                profile.clone(),
                patient.clone().unwrap_or_else(|| "healthy".into()),
            ),
            DeviceChoice::Remote { .. } => (String::new(), "healthy".into()),
        };
        let dir = rehab_device::profile::default_profile_dir().join("../exercises");
        let mut console = ConsolePanel::new(&dir, &profile, &patient);
        console.use_data_dir(&options.data_dir);
        console
            .patients
            .open_records(&options.records, &options.data_dir);
        if let Some(e) = &options.exercise
            && !console.select(e)
        {
            let line =
                crate::ui::tr_with(console.language, "log-no-preset", &[("name", e.clone())]);
            console.log(line);
        }
        let mut layout = WindowLayout::load(&options.data_dir);
        layout.console_window |= options.console_window;
        let mut app = Self {
            show_console: options.console,
            layout,
            options,
            running: None,
            error: None,
            console,
            snapshot: None,
            status: None,
            last_state_at: 0.0,
            haptic_stats: HapticStats::default(),
            device_loop_stats: StatsMsg::default(),
            camera: None,
            left_handed_view: false,
            opaque_fills,
            view_row_height: 0.0,
            started_at: 0.0,
            done_seen_at: None,
            game_started_at: None,
            playing_exercise: String::new(),
            assistant: assistant_config.map(crate::ui::assistant::VirtualAssistant::new),
            speaker: assistant_config
                .filter(|a| a.speak)
                .and_then(|_| crate::ui::assistant::Speaker::find()),
            assistant_line: None,
            assistant_alert: None,
            assistant_pending: Vec::new(),
            restart_pending: false,
            mouse_target: None,
            frame_times: Vec::new(),
            pacer: pacing::FramePacer::default(),
            screenshot_dir_shots: 0,
            recording: None,
            recording_ends_at: None,
            recordings_closed: mpsc::channel(),
            recording_failure: None,
            closing: Vec::new(),
            ward: None,
            sound: crate::audio::SoundBoard::new(crate::audio::SoundOutput::open()),
            decoration: Default::default(),
        };
        app.console.sound.output = app.sound.describe();
        app.adopt_registered_patient();
        app.connect(&cc.egui_ctx);
        if app.options.autostart {
            app.act(ConsoleAction::AutoPlay(true));
            if let Ok(e) = app.console.exercise() {
                app.act(ConsoleAction::Start(Box::new(e)));
            }
        }
        app
    }

    /// A registered patient (`--patient-id`) brings their record: their limb lengths for the arm,
    /// their neglected side unless `--neglect` says otherwise, their language unless
    /// `--patient-language` does.
    fn adopt_registered_patient(&mut self) {
        let registered = self.console.patients.registered(&self.options.patient_id);
        self.console.patient_limbs = registered.as_ref().map(Patient::limbs);
        self.console
            .set_session_patient(registered.as_ref().map(|p| p.pseudonym.clone()));
        self.console.sound.neglect = self
            .options
            .neglect
            .or_else(|| registered.as_ref().and_then(Patient::neglect));
        self.console.language = self.options.language;
        self.console.view_style.language = self
            .options
            .patient_language
            .or_else(|| registered.as_ref().and_then(Patient::language))
            .unwrap_or(self.options.language);
    }

    fn connect(&mut self, ctx: &egui::Context) {
        self.end_recording();
        self.running = None;
        self.decoration = Default::default();
        match Station::start(&self.options.device, self.options.haptic_priority)
            .map_err(|e| e.to_string())
        {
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
                self.console.set_device_profile(r.link.profile.clone());
                // NeReBot's rhythm (001 §V) is on by default on a wire-driven robot.
                self.console.sound.rhythm = r.link.profile.is_wire_driven();
                self.decoration =
                    crate::patient::decoration::SceneDecoration::for_profile(Some(&r.link.profile));
                self.running = Some(r);
                self.error = None;
                self.last_state_at = ctx.input(|i| i.time);
            }
            Err(e) => self.error = Some(e),
        }
    }

    fn console_running(&self) -> bool {
        self.snapshot
            .as_ref()
            .is_some_and(|s| s.game.is_some() && !s.done)
    }
}

/// Registers the scene renderer with egui-wgpu at `quality` (resolved for the window's adapter);
/// false where the window has no wgpu renderer.
fn register_scene(
    cc: &eframe::CreationContext<'_>,
    quality: crate::render::RenderQuality,
    rasteriser: Option<rehab_device::thread_priority::LowerPriority>,
) -> bool {
    if let Some(rs) = cc.wgpu_render_state.as_ref() {
        let info = rs.adapter.get_info();
        let quality = quality.resolve(info.device_type);
        tracing::info!(adapter = %info.name, quality = quality.name(), "the patient view's scene");
        let scene = WindowScene::new(&rs.adapter, &rs.device, rs.target_format, quality);
        rs.renderer.write().callback_resources.insert(scene);
        if info.device_type == wgpu::DeviceType::Cpu
            && let Some(lower) = rasteriser
        {
            yield_rasteriser(lower);
        }
        return true;
    }
    false
}

/// On a CPU rasteriser (llvmpipe) the frames are drawn by its worker threads, which would take
/// both cores of a small PC from the haptic thread and the device's loop: they get a lower
/// priority (`--rasteriser-priority`), so they draw with what the ticks leave.
fn yield_rasteriser(lower: rehab_device::thread_priority::LowerPriority) {
    use rehab_device::thread_priority::{LLVMPIPE_THREADS, lower_threads};
    match lower_threads(LLVMPIPE_THREADS, lower) {
        Ok(n) => tracing::info!(
            threads = n,
            priority = %lower,
            "the CPU rasteriser's threads yield to the haptics"
        ),
        Err(e) => tracing::warn!("the CPU rasteriser's threads keep their priority: {e}"),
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
pub(crate) fn request_screenshot(ctx: &egui::Context, path: std::path::PathBuf, close_after: bool) {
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
        self.save_layout();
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
        while let Ok(closed) = self.recordings_closed.1.try_recv() {
            tracing::info!("{}", closed.line);
            if let Some((local, a)) = &closed.archived
                && let Some(e) = self.console.patients.recording_archived(
                    local,
                    &a.path.display().to_string(),
                    &a.sha256,
                )
            {
                tracing::error!("{e}");
            }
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
                haptic_sched_fifo = h.realtime,
                device_ticks = self.device_loop_stats.ticks,
                device_overruns = self.device_loop_stats.overruns,
                device_max_late_us = self.device_loop_stats.lateness_max * 1e6,
                "session summary"
            );
            if let Some(profile) = &self.options.frame_profile {
                let interval_ms = t.iter().sum::<f64>() * 1e3 / t.len() as f64;
                tracing::info!("{}", profile.report(t.len(), interval_ms, 0.2));
            }
        }
    }
}

impl RehabApp {
    /// The interval between frames the content needs, s (start to start; `pacing`).
    fn frame_period(&self) -> f64 {
        let rate = if self.console_running() {
            GAME_FRAME_RATE_HZ
        } else {
            IDLE_FRAME_RATE_HZ
        };
        1.0 / rate
    }
}

impl eframe::App for RehabApp {
    /// The patient view's background, as the clear colour of the window's pass (in gamma space, as
    /// egui's non-sRGB targets take it): one full-window layer fewer than a filled central panel,
    /// about 28 ms a frame on one llvmpipe thread at 1280×720 (BENCHMARKS.md, issue 22).
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        self.console
            .view_style
            .background()
            .to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = ctx.input(|i| i.time);
        if self.started_at == 0.0 {
            self.started_at = now;
        }
        if let Some(interval) = self.pacer.frame_starts(self.frame_period()) {
            self.frame_times.push(interval);
        }
        if self.restart_pending {
            self.restart_pending = false;
            self.connect(&ctx);
        }
        {
            let _span = tracing::trace_span!(target: "rehab_app::frame", "frame.drain").entered();
            self.drain(now);
        }
        let mut said = Vec::new();
        for m in std::mem::take(&mut self.assistant_pending) {
            self.assistant_says(m, now, &mut said);
        }
        for l in said {
            self.console.log(l);
        }
        self.keys(&ctx);
        if let Some(ward) = self.ward.as_mut() {
            ward.poll(now);
        }
        self.note_patient_window(&ctx);
        {
            let _span = tracing::trace_span!(target: "rehab_app::frame", "frame.console").entered();
            self.console_panel(ui);
        }
        let _span =
            tracing::trace_span!(target: "rehab_app::frame", "frame.patient_view").entered();
        // No fill: the window's clear colour is the view's background (see `clear_color`), so a
        // CPU rasteriser does not shade the whole window a second time under the scene.
        egui::CentralPanel::default()
            .frame(egui::Frame::default().inner_margin(12.0))
            .show(ui, |ui| self.patient_view(ui));
        drop(_span);
        if let Some(ward) = self.ward.as_mut() {
            ward.window(&ctx, now);
        }
        self.test_hooks(&ctx, now);
        // Frames at the rate the content needs (input repaints at once as well): a game moves at
        // 30 Hz, the room at rest, the plots and the console's numbers at 10 Hz. The frames are
        // the UI thread's; the haptic thread never waits for them.
        ctx.request_repaint_after(self.pacer.delay(self.frame_period()));
    }
}
