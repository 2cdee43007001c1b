//! The `rehab` command line: [`main`] parses the arguments and runs one subcommand, each in its own
//! file (the window when none is given).
//!
//! May use every folder of the app.

pub mod access_log;
pub mod analyze;
pub mod check;
pub mod diagnose;
pub mod export;
pub mod records_sync;
pub mod replay;
pub mod report;
pub mod session;
pub mod ward;
pub mod window;

use crate::clinic::default_data_dir;
use clap::{Parser, Subcommand};
use rehab_device::thread_priority::RealtimePolicy;
use std::path::PathBuf;

/// The haptic thread's options: the window's and the headless session's alike.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct HapticArgs {
    /// The haptic thread's scheduling class: `fifo` asks for SCHED_FIFO at a low real-time
    /// priority (granted to root, CAP_SYS_NICE or an RLIMIT_RTPRIO; refused otherwise, with a
    /// warning, and the thread runs at its normal priority), `normal` leaves it as it started.
    #[arg(long = "haptic-priority", value_enum, default_value_t = RealtimePolicy::Fifo)]
    pub haptic_priority: RealtimePolicy,
}

/// Open-source rehabilitation frontend. Without a subcommand: the bedside patient view and the
/// therapist console, on an embedded simulated device (or a running one with --device-id).
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Args {
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
    /// Profile of the embedded simulated device (planar, endpoint3d, bedside, elise3r, wrist).
    #[arg(long, default_value = "planar")]
    pub profile: String,
    /// Virtual patient on the embedded device (healthy, mild, moderate, severe, passive).
    #[arg(long, default_value = "healthy")]
    pub patient: String,
    /// Connect to a running device with this id instead of starting one (with --connect or a
    /// router given by the zenoh options).
    #[arg(long = "device-id")]
    pub device_id: Option<String>,
    /// Join the embedded simulated device to a ward: the station's configuration from `rehab
    /// ward config` (`station-ID.json5`); the device takes the station's name as its id
    /// (docs/ward.md).
    #[arg(long, conflicts_with = "device_id")]
    pub ward: Option<PathBuf>,
    /// Surface EMG electrodes on the embedded simulated device's patient: a montage file
    /// (assets/emg/*.toml). The patient's muscles make the signal; sessions record it and
    /// `rehab analyze` and the reports give its indicators.
    #[arg(long, conflicts_with = "device_id")]
    pub emg: Option<PathBuf>,
    /// The ward's recordings directory (a network share): each finished recording is copied
    /// there (under this machine's name and the date) with its SHA-256 in the records; reports
    /// read the copy and name a session whose copy is missing or changed.
    #[arg(long = "ward-recordings")]
    pub ward_recordings: Option<PathBuf>,
    /// The ward in this window's console: a console's configuration from `rehab ward config`
    /// (`console-NAME.json5`). The console shows the ward at a glance; F3 opens the ward view
    /// (every station's card, its e-stop, its session, its live view) over the patient view.
    #[arg(long = "ward-console")]
    pub ward_console: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) zenoh: rehab_device::zenoh_config::ZenohArgs,
    /// Exercise preset to select (a file stem in assets/exercises, e.g. clock_planar).
    #[arg(long)]
    pub exercise: Option<String>,
    /// Start the exercise at once with the virtual patient playing.
    #[arg(long)]
    pub autostart: bool,
    /// Start full screen (F11 toggles).
    #[arg(long)]
    pub fullscreen: bool,
    /// The patient's window's size at start, WIDTHxHEIGHT in screen points (a bedside screen's:
    /// 800x600 up; the patient view and the console fit from there).
    #[arg(long = "window-size", default_value = "1280x720")]
    pub window_size: String,
    /// Hide the therapist console at start (F2 toggles).
    #[arg(long = "no-console")]
    pub no_console: bool,
    /// The therapist console in a window of its own (a second screen: the patient's shows only
    /// the game; F4 toggles). The app remembers where each window went.
    #[arg(long = "console-window")]
    pub console_window: bool,
    /// Window tests and docs: save `playing.png` (0.5 s in) and `done.png` (at the end) of the
    /// window into this folder, then quit.
    #[arg(long = "screenshot-dir")]
    pub screenshot_dir: Option<PathBuf>,
    /// Quit after this many seconds.
    #[arg(long = "quit-after")]
    pub quit_after: Option<f64>,
    /// The priority of a CPU rasteriser's threads (Mesa's llvmpipe, where the window has no GPU),
    /// so the frames never take the CPU from the haptic thread and the device's loop: idle
    /// (`SCHED_IDLE`: they draw with what the ticks leave), low (nice 10) or normal (as they are).
    #[arg(long = "rasteriser-priority", value_enum, default_value_t = RasteriserPriority::Idle)]
    pub rasteriser_priority: RasteriserPriority,
    #[command(flatten)]
    pub(crate) haptic: HapticArgs,
    /// Benchmarks: time the window thread's work by phase and log the tree of mean milliseconds
    /// per frame when the window closes (egui's and wgpu's own phases too in a build with the
    /// `frame-profile` feature).
    #[arg(long = "frame-profile")]
    pub frame_profile: bool,
    /// Do not draw the 3D scene (text and console only).
    #[arg(long = "no-scene")]
    pub no_scene: bool,
    /// The 3D scene's rendering quality (auto: full on a GPU, fast on a CPU rasteriser such as
    /// lavapipe; each value is described below).
    #[arg(long, value_enum, default_value_t = crate::render::RenderQuality::Auto)]
    pub quality: crate::render::RenderQuality,
    /// The patient's neglected side (003 §1.3), `left` or `right`: an arrow at that edge of the
    /// screen towards a target there, and its cue from that side (the console changes it).
    #[arg(long, value_parser = session::parse_side)]
    pub neglect: Option<rehab_games::body::Side>,
    /// The console's language (`en`, `it`); the console changes it.
    #[arg(long, default_value_t = rehab_games::language::Language::English)]
    pub language: rehab_games::language::Language,
    /// The patient's screen and the assistant's voice in this language (`en`, `it`; default: the
    /// patient's record, else `--language`); the console changes it.
    #[arg(long = "patient-language")]
    pub patient_language: Option<rehab_games::language::Language>,
    /// Pseudonymous id of the patient playing (written in the recordings).
    #[arg(long = "patient-id", default_value = "anonymous")]
    pub patient_id: String,
    /// The data directory: recordings, presets (default: $REHAB_DATA_DIR, else
    /// $XDG_DATA_HOME/rehab, else ~/.local/share/rehab).
    #[arg(long = "data-dir", global = true)]
    pub data_dir: Option<PathBuf>,
    /// The records: an SQLite file, or a ward's PostgreSQL server (`postgres://USER@HOST/DB`,
    /// libpq's URL form) shared by its stations and consoles (default: records.sqlite in the
    /// data directory). A station that loses the server goes on and queues its session rows in
    /// the data directory until it is back (docs/ward.md).
    #[arg(long, global = true, env = "REHAB_RECORDS")]
    pub records: Option<String>,
    /// Serve each session live over Foxglove's WebSocket protocol while it runs, on ADDR
    /// (`HOST:PORT` or a port; default 127.0.0.1:8765). Loopback unless an address is given; a
    /// station or console in a ward keeps it on loopback.
    #[arg(long = "foxglove-live", value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::recording::live::DEFAULT_LIVE_ADDR)]
    pub foxglove_live: Option<String>,
    /// Do not record the sessions played in the window.
    #[arg(long = "no-record")]
    pub no_record: bool,
    /// The virtual assistant alerts the therapist after this many seconds without movement or
    /// effort (5–600).
    #[arg(long = "assistant-idle", default_value_t = 20.0)]
    pub assistant_idle: f64,
    /// No virtual assistant.
    #[arg(long = "no-assistant")]
    pub no_assistant: bool,
    /// The assistant shows its words but does not speak them (it speaks with espeak-ng where
    /// installed).
    #[arg(long = "no-speech")]
    pub no_speech: bool,
}

/// `--rasteriser-priority`: how far a CPU rasteriser's threads yield to the real-time ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RasteriserPriority {
    /// `SCHED_IDLE`: they run only when no other thread wants the core.
    Idle,
    /// Nice 10.
    Low,
    /// Left as they are.
    Normal,
}

impl RasteriserPriority {
    /// The lower priority to give them (none: leave them).
    pub fn lower(self) -> Option<rehab_device::thread_priority::LowerPriority> {
        use rehab_device::thread_priority::{LowerPriority, RASTERISER_NICE};
        match self {
            Self::Idle => Some(LowerPriority::Idle),
            Self::Low => Some(LowerPriority::Nice(RASTERISER_NICE)),
            Self::Normal => None,
        }
    }
}

/// The subcommands.
// Parsed once at start; the size of the largest variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The control core's headline check: the simulated bedside robot released from a spring
    /// offset against the analytic response.
    Check(check::CheckArgs),
    /// A complete closed-loop session with no window, recorded to MCAP; prints a summary.
    Session(session::SessionArgs),
    /// Render a recorded session to PNG frames and a contact sheet, or verify it.
    Replay(replay::ReplayArgs),
    /// Store the diagnostics (active range of motion and maximum voluntary force per axis and
    /// direction) of a recorded transparent session in the patient's records.
    Diagnose(diagnose::DiagnoseArgs),
    /// Export the records as CSV (patients, assessments, diagnostics; pseudonymous ids only).
    Export(export::ExportArgs),
    /// Write a report: of one recorded session (`rehab report FILE.mcap --out DIR`) or of a
    /// patient over a period from the records (`rehab report --patient ID --from DATE --to DATE
    /// --out DIR`). Writes report.pdf (A4), report.html (one file) and CSV.
    Report(report::ReportArgs),
    /// Run a device process (what `rehab-device` runs; the app starts its embedded simulated
    /// device this way).
    #[command(after_help = rehab_device::cli::AFTER_HELP)]
    Device(rehab_device::cli::DeviceArgs),
    /// Movement indicators: of every reach of a recorded session (`rehab analyze FILE.mcap`),
    /// with their means per direction, or of one reach in a CSV file (`--csv … --start …
    /// --target …`).
    Analyze(analyze::AnalyzeArgs),
    /// The ward's certificates: `rehab pki init` (its certificate authority), `rehab pki issue`
    /// (a participant's certificate, its role in the common name), `rehab pki check`.
    Pki(ward::PkiArgs),
    /// A ward of bedside stations behind one router: `rehab ward config` writes every
    /// participant's zenoh configuration and the router's access control (docs/ward.md).
    Ward(ward::WardArgs),
    /// The records' upkeep: `rehab records sync` writes the session rows this station queued
    /// while the ward's records server could not be reached.
    Records(records_sync::RecordsArgs),
    /// The ward's zenoh router (TLS with mutual authentication, access control by certificate);
    /// refuses a bad set-up at start and logs every access it denies.
    Router(ward::RouterArgs),
}

/// The `rehab` command line: parses the arguments and runs the subcommand (the window without one).
pub fn main() -> anyhow::Result<()> {
    use tracing_subscriber::Layer as _;
    use tracing_subscriber::layer::SubscriberExt as _;
    use tracing_subscriber::util::SubscriberInitExt as _;
    let args = Args::parse();
    let log = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| {
                "info,zenoh=warn,wgpu=warn,naga=warn,eframe=warn,egui=warn,epaint=warn".into()
            }),
        );
    // The router also logs what its access control denies (zenoh says it at TRACE only).
    let denials = matches!(args.command, Some(Command::Router(_))).then(|| {
        access_log::AccessDenials::default().with_filter(tracing_subscriber::filter::filter_fn(
            |m| access_log::is_access_control(m.target()),
        ))
    });
    let frame_profile = (args.command.is_none() && args.frame_profile)
        .then(crate::ui::frame_profile::FrameProfile::default);
    let profile_layer = frame_profile.clone().map(|p| {
        crate::ui::frame_profile::FrameProfileLayer::new(p).with_filter(
            tracing_subscriber::filter::filter_fn(crate::ui::frame_profile::is_timed),
        )
    });
    tracing_subscriber::registry()
        .with(log)
        .with(denials)
        .with(profile_layer)
        .init();
    let data_dir = args.data_dir.clone().unwrap_or_else(default_data_dir);
    let records = RecordsChoice::new(args.records.as_deref(), &data_dir);
    match args.command {
        None => window::run(args, frame_profile),
        Some(Command::Check(a)) => check::run(&a),
        Some(Command::Device(device)) => rehab_device::cli::run(&device),
        Some(Command::Export(a)) => export::run(&a, &records),
        Some(Command::Report(a)) => report::run(&a, &records),
        Some(Command::Diagnose(a)) => diagnose::run(&a, &records),
        Some(Command::Records(a)) => records_sync::run(&a, &records),
        Some(Command::Session(a)) => session::run(a, &args.zenoh, data_dir, &records),
        Some(Command::Replay(a)) => replay::run(a),
        Some(Command::Analyze(a)) => analyze::run(a),
        Some(Command::Pki(a)) => ward::run_pki(&a),
        Some(Command::Ward(a)) => ward::run_ward(&a),
        Some(Command::Router(a)) => ward::run_router(&a),
    }
}

/// Where a command finds the records: `--records` (or `$REHAB_RECORDS`), else the data
/// directory's file; a server's session rows wait in the data directory while it is away.
#[derive(Debug, Clone)]
pub struct RecordsChoice {
    /// The records.
    pub location: crate::clinic::records::RecordsLocation,
    /// The queue of session rows waiting for a server.
    pub pending: PathBuf,
}

impl RecordsChoice {
    /// From the `--records` option and the data directory.
    pub fn new(given: Option<&str>, data_dir: &std::path::Path) -> Self {
        Self {
            location: crate::clinic::records::RecordsLocation::or_default(given, data_dir),
            pending: crate::clinic::records::pending::PendingRows::default_path(data_dir),
        }
    }

    /// Opens them (a server that cannot be reached still opens: session rows queue).
    pub fn open(
        &self,
    ) -> Result<crate::clinic::records::Records, crate::clinic::records::RecordError> {
        crate::clinic::records::Records::open_at(&self.location, Some(&self.pending))
    }

    /// Whether there are records to write a session into: a server, or a file already made.
    pub fn exist(&self) -> bool {
        match &self.location {
            crate::clinic::records::RecordsLocation::Sqlite(path) => path.exists(),
            crate::clinic::records::RecordsLocation::Postgres(_) => true,
        }
    }
}

/// Refuses to open a window where there is no display, saying what to do instead (`hint`).
pub(crate) fn require_display(hint: &str) -> anyhow::Result<()> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        anyhow::bail!("no display (neither DISPLAY nor WAYLAND_DISPLAY is set). {hint}");
    }
    Ok(())
}

/// An exercise preset by name (a file stem in `assets/exercises`) or a `.toml` path.
pub(crate) fn load_exercise(name: &str) -> anyhow::Result<rehab_games::exercise::Exercise> {
    let path = if name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        rehab_device::profile::default_profile_dir()
            .join("../exercises")
            .join(format!("{name}.toml"))
    };
    Ok(rehab_games::exercise::Exercise::from_file(&path)?)
}

/// A size given as `WIDTHxHEIGHT` for `flag`, each side within 16 to 8192.
pub(crate) fn parse_size(flag: &str, size: &str) -> anyhow::Result<[u32; 2]> {
    let parsed = size
        .split_once('x')
        .and_then(|(w, h)| Some([w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?]))
        .ok_or_else(|| anyhow::anyhow!("{flag} {size:?}: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    if parsed.iter().any(|&n| !(16..=8192).contains(&n)) {
        anyhow::bail!("{flag} {size:?}: each side must be 16 to 8192");
    }
    Ok(parsed)
}
