//! `rehab` without a subcommand: the bedside patient view and the therapist console in one window.

use super::Args;

/// Opens the window.
pub fn run(
    args: Args,
    frame_profile: Option<crate::ui::frame_profile::FrameProfile>,
) -> anyhow::Result<()> {
    use crate::live::device_link::DeviceChoice;
    use crate::ui::window::{RehabApp, WindowOptions};
    // The flags first: a wrong one is named whether or not there is a screen.
    let window_size = super::parse_size("--window-size", &args.window_size)?.map(|n| n as f32);
    super::require_display(
        "Without a screen use the headless commands: `rehab check`, `rehab analyze --csv …`, \
         `rehab device --sim …`; or give the window a virtual display: `xvfb-run -a rehab`",
    )?;
    if let Some(q) = args.quit_after
        && !(q.is_finite() && q > 0.0)
    {
        anyhow::bail!("--quit-after {q} s must be a positive number of seconds");
    }
    let device = match &args.device_id {
        Some(id) => DeviceChoice::Remote {
            id: id.clone(),
            zenoh: args.zenoh.clone(),
        },
        None => DeviceChoice::Embedded {
            profile: args.profile.clone(),
            patient: Some(args.patient.clone()),
            ward: args.ward.clone(),
            emg: args.emg.clone(),
        },
    };
    let in_ward =
        args.ward.is_some() || args.ward_console.is_some() || args.zenoh.config_file.is_some();
    let live = super::session::start_live(args.foxglove_live.as_deref(), in_ward)?;
    let options = WindowOptions {
        live: live
            .as_ref()
            .map(crate::recording::live::LiveServer::channels),
        device,
        fullscreen: args.fullscreen,
        console: !args.no_console,
        console_window: args.console_window,
        exercise: args.exercise.clone(),
        autostart: args.autostart,
        screenshot_dir: args.screenshot_dir.clone(),
        quit_after: args.quit_after,
        rasteriser: args.rasteriser_priority.lower(),
        haptic_priority: args.haptic.haptic_priority,
        frame_profile,
        no_scene: args.no_scene,
        quality: args.quality,
        neglect: args.neglect,
        language: args.language,
        patient_language: args.patient_language,
        patient_id: args.patient_id.clone(),
        records: crate::clinic::records::RecordsLocation::or_default(
            args.records.as_deref(),
            &args
                .data_dir
                .clone()
                .unwrap_or_else(crate::clinic::default_data_dir),
        ),
        data_dir: args
            .data_dir
            .clone()
            .unwrap_or_else(crate::clinic::default_data_dir),
        record: !args.no_record,
        archive: args
            .ward_recordings
            .as_deref()
            .map(crate::clinic::archive::RecordingArchive::open)
            .transpose()
            .map_err(|e| anyhow::anyhow!("--ward-recordings: {e}"))?,
        assistant: if args.no_assistant {
            None
        } else {
            let a = crate::ui::assistant::AssistantConfig {
                idle_alert_time: args.assistant_idle,
                speak: !args.no_speech,
                ..crate::ui::assistant::AssistantConfig::default()
            };
            a.validate().map_err(anyhow::Error::msg)?;
            Some(a)
        },
    };
    // The ward in the console: checked (a console's certificate, valid) before the window opens.
    let ward = match &args.ward_console {
        Some(path) => Some(crate::ui::ward_console::WardConsole::new(
            super::ward::ward_view_of(path, !args.no_speech, false)?,
        )),
        None => None,
    };
    // The patient's window where it was last time (its screen), unless full screen.
    let mut viewport = egui::ViewportBuilder::default()
        .with_title("rehab")
        .with_inner_size(window_size)
        .with_fullscreen(args.fullscreen);
    if let Some(p) = crate::ui::window::WindowLayout::load(&options.data_dir).patient_position
        && !args.fullscreen
    {
        viewport = viewport.with_position(p);
    }
    let native = eframe::NativeOptions {
        viewport,
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "rehab",
        native,
        Box::new(move |cc| {
            let app = RehabApp::new(cc, options);
            Ok(Box::new(match ward {
                Some(ward) => app.with_ward(ward),
                None => app,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}
