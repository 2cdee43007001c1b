//! `rehab`: the rehabilitation app.

use clap::{Parser, Subcommand};
use rehab_app::analysis::{AnalysisInput, analyze, parse_point, rows};
use rehab_app::console::default_data_dir;
use rehab_games::metrics::hand::HandOptions;
use rehab_games::metrics::segmentation::SegmentationRule;
use rehab_physics::AdmittanceParams;
use std::path::{Path, PathBuf};

/// Open-source rehabilitation frontend. Without a subcommand: the bedside patient view and the
/// therapist console, on an embedded simulated device (or a running one with --device-id).
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Profile of the embedded simulated device (planar, endpoint3d, bedside, elise3r, wrist).
    #[arg(long, default_value = "planar")]
    profile: String,
    /// Virtual patient on the embedded device (healthy, mild, moderate, severe, passive).
    #[arg(long, default_value = "healthy")]
    patient: String,
    /// Connect to a running device with this id instead of starting one (with --connect or a
    /// router given by the zenoh options).
    #[arg(long = "device-id")]
    device_id: Option<String>,
    #[command(flatten)]
    zenoh: rehab_device::zenoh_config::ZenohArgs,
    /// Exercise preset to select (a file stem in assets/exercises, e.g. clock_planar).
    #[arg(long)]
    exercise: Option<String>,
    /// Start the exercise at once with the virtual patient playing.
    #[arg(long)]
    autostart: bool,
    /// Start full screen (F11 toggles).
    #[arg(long)]
    fullscreen: bool,
    /// Hide the therapist console at start (F2 toggles).
    #[arg(long = "no-console")]
    no_console: bool,
    /// Window tests and docs: save `playing.png` (4 s in) and `done.png` (at the end) of the
    /// window into this folder, then quit.
    #[arg(long = "screenshot-dir")]
    screenshot_dir: Option<PathBuf>,
    /// Quit after this many seconds.
    #[arg(long = "quit-after")]
    quit_after: Option<f64>,
    /// Do not draw the 3D scene (text and console only).
    #[arg(long = "no-scene")]
    no_scene: bool,
    /// Pseudonymous id of the patient playing (written in the recordings).
    #[arg(long = "patient-id", default_value = "anonymous")]
    patient_id: String,
    /// The data directory: recordings, presets (default: $REHAB_DATA_DIR, else
    /// $XDG_DATA_HOME/rehab, else ~/.local/share/rehab).
    #[arg(long = "data-dir", global = true)]
    data_dir: Option<PathBuf>,
    /// Do not record the sessions played in the window.
    #[arg(long = "no-record")]
    no_record: bool,
    /// The virtual assistant alerts the therapist after this many seconds without movement or
    /// effort (5–600).
    #[arg(long = "assistant-idle", default_value_t = 20.0)]
    assistant_idle: f64,
    /// No virtual assistant.
    #[arg(long = "no-assistant")]
    no_assistant: bool,
    /// The assistant shows its words but does not speak them (it speaks with espeak-ng where
    /// installed).
    #[arg(long = "no-speech")]
    no_speech: bool,
}

// Parsed once at start; the size of the largest variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum Command {
    /// The control core's headline check: the simulated bedside robot released from a spring
    /// offset against the analytic response.
    Check {
        /// Spring offset the simulated robot is released from, m (−0.4 to 0.4).
        #[arg(long, default_value_t = 0.2)]
        offset: f64,
        /// Simulated seconds.
        #[arg(long, default_value_t = 3.0)]
        duration: f64,
    },
    /// A complete closed-loop session with no window, recorded to MCAP; prints a summary.
    Session {
        /// No window (the only mode of this command; kept for the documented command line).
        #[arg(long)]
        headless: bool,
        /// The device: `sim:<profile>` (an embedded simulated device) or `id:<device id>` (a
        /// running one, reached with the zenoh options of the window's command line).
        #[arg(long, default_value = "sim:planar")]
        device: String,
        /// Virtual patient of a simulated device.
        #[arg(long, default_value = "healthy")]
        patient: String,
        /// Exercise: a preset name in assets/exercises or a .toml file.
        #[arg(long)]
        exercise: String,
        /// Stop after this many seconds.
        #[arg(long, conflicts_with = "until_done")]
        duration: Option<f64>,
        /// Stop when the game is over (at most 30 minutes).
        #[arg(long = "until-done")]
        until_done: bool,
        /// The recording (default: named by date, patient and game under the data directory's
        /// `recordings/`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Pseudonymous patient id written in the recording.
        #[arg(long = "patient-id", default_value = "anonymous")]
        patient_id: String,
    },
    /// Render a recorded session to PNG frames and a contact sheet, or verify it.
    Replay {
        /// The recording (.mcap).
        file: PathBuf,
        /// Folder for the frames.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Frames per second.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Frame size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Start, s.
        #[arg(long, default_value_t = 0.0)]
        from: f64,
        /// End, s.
        #[arg(long)]
        to: Option<f64>,
        /// Camera: game, top, perspective, first_person.
        #[arg(long, default_value = "game")]
        view: String,
        /// Re-run the game from the recorded device state and check it reproduces the recorded
        /// scenes and proxy commands bit for bit.
        #[arg(long)]
        verify: bool,
        /// Benchmark: time the rendering as a multiple of real time, against a baseline that
        /// only clears and reads back the same frames.
        #[arg(long)]
        bench: bool,
    },
    /// Store the diagnostics (active range of motion and maximum voluntary force per axis and
    /// direction) of a recorded transparent session in the patient's records.
    Diagnose {
        /// The recording (.mcap).
        recording: PathBuf,
        /// The patient's pseudonymous id (registered in the records).
        #[arg(long)]
        patient: String,
    },
    /// Export the records as CSV (patients, assessments, diagnostics; pseudonymous ids only).
    Export {
        /// Folder for the CSV files.
        #[arg(long)]
        csv: PathBuf,
        /// Blinded: leave the study group out (for a study's assessors).
        #[arg(long)]
        blinded: bool,
    },
    /// Write a report: of one recorded session (`rehab report FILE.mcap --out DIR`) or of a
    /// patient over a period from the records (`rehab report --patient ID --from DATE --to DATE
    /// --out DIR`). Writes report.pdf (A4), report.html (one file) and CSV.
    Report {
        /// A recorded session (.mcap).
        recording: Option<PathBuf>,
        /// The patient (pseudonymous id) for a period report.
        #[arg(long, conflicts_with = "recording")]
        patient: Option<String>,
        /// First day of the period (YYYY-MM-DD); default 28 days before --to.
        #[arg(long, requires = "patient")]
        from: Option<String>,
        /// Last day of the period (YYYY-MM-DD); default today.
        #[arg(long, requires = "patient")]
        to: Option<String>,
        /// Folder for the files.
        #[arg(long)]
        out: PathBuf,
        /// Blinded: leave the study group out.
        #[arg(long)]
        blinded: bool,
        /// Also write each printed page as PNG (page_1.png, …).
        #[arg(long)]
        png: bool,
    },
    /// Run a device process (what `rehab-device` runs; the app starts its embedded simulated
    /// device this way).
    #[command(after_help = rehab_device::cli::AFTER_HELP)]
    Device(rehab_device::cli::DeviceArgs),
    /// Movement indicators: of every reach of a recorded session (`rehab analyze FILE.mcap`),
    /// with their means per direction, or of one reach in a CSV file (`--csv … --start …
    /// --target …`).
    Analyze {
        /// A session recording (.mcap).
        #[arg(conflicts_with_all = ["csv", "start", "target"], required_unless_present = "csv")]
        recording: Option<PathBuf>,
        /// CSV with a header t,x,y[,z][,fx,fy[,fz]] (SI units, t in s).
        #[arg(long, requires_all = ["start", "target"])]
        csv: Option<PathBuf>,
        /// Start point X,Y[,Z], m.
        #[arg(long)]
        start: Option<String>,
        /// Target point X,Y[,Z], m.
        #[arg(long)]
        target: Option<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Segmentation: `peak10` (10 % of peak speed) or `inmotion` (5 cm onset, 5 % × 15 samples offset).
        #[arg(long, default_value = "peak10")]
        segmentation: String,
        /// Distance to the target that counts as reached, m.
        #[arg(long, default_value_t = 0.01)]
        success_tolerance: f64,
    },
}

fn release_check(offset: f64, duration: f64) -> anyhow::Result<()> {
    if !(offset.is_finite() && offset.abs() <= 0.4) {
        anyhow::bail!(
            "--offset {offset} m is out of range: expected −0.4 to 0.4 m (the bedside robot's travel)"
        );
    }
    if !(duration.is_finite() && (0.0..=60.0).contains(&duration)) {
        anyhow::bail!("--duration {duration} s is out of range: expected 0 to 60 s");
    }
    let admittance = AdmittanceParams::default();
    println!(
        "rehab {}: simulated bedside robot (1 DOF) under admittance + PD at 1 kHz",
        env!("CARGO_PKG_VERSION")
    );
    println!(
        "admittance M = {} kg, B = {} N·s/m, K = {} N/m; released from a {offset} m spring offset",
        admittance.mass, admittance.damping, admittance.stiffness
    );
    let rows = rehab_app::bedside_release(admittance, offset, 1000.0, duration, 250)?;
    println!(
        "{:>7} {:>12} {:>12} {:>10}",
        "t [s]", "analytic [m]", "device [m]", "err [mm]"
    );
    let mut worst: f64 = 0.0;
    for r in &rows {
        let err_mm = (r.device - r.analytic) * 1000.0;
        worst = worst.max(err_mm.abs());
        println!(
            "{:>7.3} {:>12.5} {:>12.5} {:>10.3}",
            r.time, r.analytic, r.device, err_mm
        );
    }
    println!("largest deviation from the analytic response at these samples: {worst:.3} mm");
    Ok(())
}

fn run_window(args: Args) -> anyhow::Result<()> {
    use rehab_app::device_link::DeviceChoice;
    use rehab_app::window::{RehabApp, WindowOptions};
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        anyhow::bail!(
            "no display (neither DISPLAY nor WAYLAND_DISPLAY is set). Without a screen use the \
             headless commands: `rehab check`, `rehab analyze --csv …`, `rehab device --sim …`; \
             or give the window a virtual display: `xvfb-run -a rehab`"
        );
    }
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
        },
    };
    let options = WindowOptions {
        device,
        fullscreen: args.fullscreen,
        console: !args.no_console,
        exercise: args.exercise.clone(),
        autostart: args.autostart,
        screenshot_dir: args.screenshot_dir.clone(),
        quit_after: args.quit_after,
        no_scene: args.no_scene,
        patient_id: args.patient_id.clone(),
        data_dir: args.data_dir.clone().unwrap_or_else(default_data_dir),
        record: !args.no_record,
        assistant: if args.no_assistant {
            None
        } else {
            let a = rehab_app::assistant::AssistantConfig {
                idle_alert_time: args.assistant_idle,
                speak: !args.no_speech,
                ..rehab_app::assistant::AssistantConfig::default()
            };
            a.validate().map_err(anyhow::Error::msg)?;
            Some(a)
        },
    };
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("rehab")
            .with_inner_size([1280.0, 720.0])
            .with_fullscreen(args.fullscreen),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "rehab",
        native,
        Box::new(move |cc| Ok(Box::new(RehabApp::new(cc, options)))),
    )
    .map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}

fn load_exercise(name: &str) -> anyhow::Result<rehab_games::exercise::Exercise> {
    let path = if name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        rehab_device::profile::default_profile_dir()
            .join("../exercises")
            .join(format!("{name}.toml"))
    };
    Ok(rehab_games::exercise::Exercise::from_file(&path)?)
}

#[allow(clippy::too_many_arguments)]
fn run_session(
    zenoh: &rehab_device::zenoh_config::ZenohArgs,
    device: &str,
    patient: &str,
    exercise: &str,
    duration: Option<f64>,
    out: Option<PathBuf>,
    patient_id: String,
    data_dir: PathBuf,
) -> anyhow::Result<()> {
    use rehab_app::device_link::DeviceChoice;
    use rehab_app::session::{SessionOptions, run_session};
    let device = match device.split_once(':') {
        Some(("sim", profile)) => DeviceChoice::Embedded {
            profile: profile.to_owned(),
            patient: Some(patient.to_owned()),
        },
        Some(("id", id)) => DeviceChoice::Remote {
            id: id.to_owned(),
            zenoh: zenoh.clone(),
        },
        _ => anyhow::bail!("--device {device:?}: expected sim:<profile> or id:<device id>"),
    };
    if let Some(d) = duration
        && !(d.is_finite() && d > 0.0 && d <= 7200.0)
    {
        anyhow::bail!("--duration {d} s is out of range: expected 0 to 7200 s");
    }
    let exercise = load_exercise(exercise)?;
    // A registered patient's session goes into the records too (as the window does).
    let mut records = None;
    let records_path = rehab_app::records::Records::default_path(&data_dir);
    if records_path.exists() {
        match rehab_app::records::Records::open(&records_path) {
            Ok(mut r) if r.patient_id(&patient_id)?.is_some() => {
                let id = r.start_session(&patient_id, None, &exercise, None)?;
                records = Some((r, id));
            }
            Ok(_) => {}
            Err(e) => eprintln!("warning: the records are not written: {e}"),
        }
    }
    let summary = run_session(&SessionOptions {
        device,
        exercise: exercise.clone(),
        duration,
        max_duration: 1800.0,
        out,
        data_dir,
        patient_id: patient_id.clone(),
    })?;
    println!("{summary}");
    if summary.recording_failure.is_none() {
        println!("written to {}", summary.file.display());
    }
    if let Some((mut r, id)) = records {
        use rehab_app::records::therapy::{SessionOutcome, SessionStatus};
        let cycles = match &exercise {
            rehab_games::exercise::Exercise::Plan(p) => p.cycles,
            _ => 1,
        };
        let done = match (&exercise, summary.completed) {
            (rehab_games::exercise::Exercise::Plan(_), Some((reached, _))) => reached as u32,
            (_, Some(_)) => 1,
            (_, None) => 0,
        };
        let indicators = rehab_app::replay::Recording::read(&summary.file)
            .ok()
            .and_then(|rec| rehab_app::report::session_indicators(&rec));
        r.set_session_recording(id, &summary.file.display().to_string())?;
        r.finish_session(
            id,
            &SessionOutcome {
                status: if summary.recording_failure.is_some() {
                    SessionStatus::Failed
                } else if summary.finished {
                    SessionStatus::Completed
                } else {
                    SessionStatus::Stopped
                },
                active_seconds: summary.seconds,
                cycles_done: done,
                cycles_planned: cycles,
                indicators,
                failure: summary.recording_failure.clone(),
            },
        )?;
        println!("written to the records of patient {patient_id}");
    }
    if let Some(failure) = &summary.recording_failure {
        anyhow::bail!("the recording {} failed: {failure}", summary.file.display());
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn run_replay(
    file: &Path,
    out: Option<PathBuf>,
    fps: f64,
    size: &str,
    from: f64,
    to: Option<f64>,
    view: &str,
    verify: bool,
    bench: bool,
) -> anyhow::Result<()> {
    use rehab_app::replay::{Recording, RenderOptions, render_frames, verify as verify_run};
    use rehab_games::scene::CameraPreset;
    let recording = Recording::read(file)?;
    if let Some(cut) = recording.incomplete() {
        eprintln!(
            "warning: {}: {cut}; using everything before the cut",
            file.display()
        );
    }
    if verify {
        let v = verify_run(&recording).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
        println!(
            "verified {} ticks, {} proxy commands, {} assistance commands, {} scenes",
            v.ticks, v.proxies, v.assistances, v.scenes
        );
        if let Some(d) = v.divergence {
            anyhow::bail!("{}: the re-run diverges: {d}", file.display());
        }
        println!("the game and its haptic world reproduce the recording bit for bit");
        return Ok(());
    }
    let Some(out) = out else {
        anyhow::bail!("give --out DIR for the frames (or --verify)");
    };
    if !(fps.is_finite() && (1.0..=240.0).contains(&fps)) {
        anyhow::bail!("--fps {fps} is out of range: expected 1 to 240");
    }
    let (w, h) = size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .ok_or_else(|| anyhow::anyhow!("--size {size:?}: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let view = match view {
        "game" => None,
        "top" => Some(CameraPreset::Top),
        "perspective" => Some(CameraPreset::Perspective),
        "first_person" | "patient" => Some(CameraPreset::FirstPerson),
        other => anyhow::bail!("--view {other:?}: expected game, top, perspective, first_person"),
    };
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let clock = rehab_device::clock::MonotonicClock::new();
    let n = render_frames(
        &recording,
        &out,
        &RenderOptions {
            fps,
            size: [w, h],
            from,
            to,
            view,
        },
        |done, total| {
            if tty {
                eprint!("\rrendering {done}/{total} frames");
            }
        },
    )?;
    let rendering = clock.now();
    if tty {
        eprintln!();
    }
    println!("{n} frames and contact_sheet.png in {}", out.display());
    if bench {
        let baseline = rehab_app::replay::clear_and_read_back(n, [w, h])?;
        let session = n as f64 / fps;
        println!(
            "replay: {n} frames ({w}x{h}, {fps} fps, PNG) of {session:.1} s in {rendering:.2} s: \
             {:.2}x real time ({:.1} ms per frame)",
            session / rendering,
            rendering / n.max(1) as f64 * 1e3
        );
        println!(
            "baseline (clear + read back, no PNG): {baseline:.2} s: {:.2}x real time \
             ({:.1} ms per frame)",
            session / baseline,
            baseline / n.max(1) as f64 * 1e3
        );
    }
    Ok(())
}

fn analyze_session(file: &Path, options: &HandOptions, json: bool) -> anyhow::Result<()> {
    let recording = rehab_app::replay::Recording::read(file)?;
    if let Some(cut) = recording.incomplete() {
        eprintln!(
            "warning: {}: {cut}; analysing everything before the cut",
            file.display()
        );
    }
    let analysis = rehab_app::session_analysis::analyze_recording(&recording, options)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{analysis}");
    }
    Ok(())
}

fn diagnose(file: &Path, patient: &str, data_dir: &Path) -> anyhow::Result<()> {
    use rehab_app::records::{Diagnostic, Records};
    let recording = rehab_app::replay::Recording::read(file)?;
    let header = recording
        .header
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("{}: no session header", file.display()))?;
    let profile = rehab_device::profile::DeviceProfile::find(
        &header.profile,
        &rehab_device::profile::default_profile_dir(),
    )?;
    let axes: Vec<String> = profile.axes.iter().map(|a| a.name.clone()).collect();
    let states: Vec<_> = recording.states.iter().map(|(_, s)| *s).collect();
    let date: String = header.start_time.chars().take(10).collect();
    let diagnostics =
        Diagnostic::from_states(&date, &axes, &states, Some(file.display().to_string()))?;
    let mut records = Records::open(&Records::default_path(data_dir))?;
    records
        .add_diagnostics(patient, &diagnostics)
        .map_err(|e| {
            anyhow::anyhow!(
                "{e} in {} (register the patient in the console's Patients section)",
                Records::default_path(data_dir).display()
            )
        })?;
    for (axis, rom, push, pull) in records.diagnostic_progress(patient)? {
        let pct = |c: Option<f64>| c.map_or("–".to_owned(), |c| format!("{c:+.1} %"));
        println!(
            "{axis}: range of motion {:.4} ({}), max force + {:.2} N ({}), − {:.2} N ({})",
            rom.latest,
            pct(rom.change_percent),
            push.latest,
            pct(push.change_percent),
            pull.latest,
            pct(pull.change_percent)
        );
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,zenoh=warn,wgpu=warn,naga=warn,eframe=warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = Args::parse();
    match args.command {
        None => run_window(args),
        Some(Command::Check { offset, duration }) => release_check(offset, duration),
        Some(Command::Device(device)) => rehab_device::cli::run(&device),
        Some(Command::Export { csv, blinded }) => {
            let data_dir = args.data_dir.clone().unwrap_or_else(default_data_dir);
            let records = rehab_app::records::Records::open(
                &rehab_app::records::Records::default_path(&data_dir),
            )?;
            for f in records.export_csv(&csv, blinded)? {
                println!("{}", f.display());
            }
            Ok(())
        }
        Some(Command::Report {
            recording,
            patient,
            from,
            to,
            out,
            blinded,
            png,
        }) => report(
            recording.as_deref(),
            patient.as_deref(),
            from.as_deref(),
            to.as_deref(),
            &out,
            blinded,
            png,
            &args.data_dir.clone().unwrap_or_else(default_data_dir),
        ),
        Some(Command::Diagnose { recording, patient }) => diagnose(
            &recording,
            &patient,
            &args.data_dir.clone().unwrap_or_else(default_data_dir),
        ),
        Some(Command::Session {
            headless: _,
            device,
            patient,
            exercise,
            duration,
            until_done: _,
            out,
            patient_id,
        }) => run_session(
            &args.zenoh,
            &device,
            &patient,
            &exercise,
            duration,
            out,
            patient_id,
            args.data_dir.clone().unwrap_or_else(default_data_dir),
        ),
        Some(Command::Replay {
            file,
            out,
            fps,
            size,
            from,
            to,
            view,
            verify,
            bench,
        }) => run_replay(&file, out, fps, &size, from, to, &view, verify, bench),
        Some(Command::Analyze {
            recording,
            csv,
            start,
            target,
            json,
            segmentation,
            success_tolerance,
        }) => {
            let rule = match segmentation.as_str() {
                "peak10" => SegmentationRule::default(),
                "inmotion" => SegmentationRule::inmotion(),
                other => anyhow::bail!("--segmentation {other:?}: expected peak10 or inmotion"),
            };
            if !(success_tolerance.is_finite() && success_tolerance > 0.0) {
                anyhow::bail!("--success-tolerance {success_tolerance} m must be positive");
            }
            let options = HandOptions {
                rule,
                success_tolerance,
                ..HandOptions::default()
            };
            if let Some(file) = recording {
                return analyze_session(&file, &options, json);
            }
            let (Some(csv), Some(start), Some(target)) = (csv, start, target) else {
                anyhow::bail!("give a recording (.mcap), or --csv with --start and --target");
            };
            let indicators = analyze(
                &AnalysisInput::Csv(csv),
                parse_point(&start, "start")?,
                parse_point(&target, "target")?,
                &options,
            )?;
            if json {
                println!("{}", serde_json::to_string_pretty(&indicators)?);
            } else {
                for (name, value) in rows(&indicators) {
                    println!("{name:<32} {value}");
                }
            }
            Ok(())
        }
    }
}

/// `rehab report`.
#[allow(clippy::too_many_arguments)] // The subcommand's flags, passed through.
fn report(
    recording: Option<&Path>,
    patient: Option<&str>,
    from: Option<&str>,
    to: Option<&str>,
    out: &Path,
    blinded: bool,
    png: bool,
    data_dir: &Path,
) -> anyhow::Result<()> {
    let report = match (recording, patient) {
        (Some(file), _) => {
            let recording = rehab_app::replay::Recording::read(file)?;
            rehab_app::report::session_report(&recording, file)?
        }
        (None, Some(pseudonym)) => {
            let mut records = rehab_app::records::Records::open(
                &rehab_app::records::Records::default_path(data_dir),
            )?;
            let to = to.map_or_else(
                || rehab_device::clock::rfc3339_now()[..10].to_owned(),
                str::to_owned,
            );
            let from = match from {
                Some(f) => f.to_owned(),
                None => records.days_before(&to, 27)?,
            };
            rehab_app::report::period_report(&mut records, pseudonym, &from, &to, blinded)?
        }
        (None, None) => anyhow::bail!("give a recording (FILE.mcap) or --patient ID"),
    };
    for f in report.write(out)? {
        println!("{}", f.display());
    }
    if png {
        for (i, page) in report.pages()?.iter().enumerate() {
            let path = out.join(format!("page_{}.png", i + 1));
            page.save(&path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
