//! The ward's command lines (docs/ward.md): `rehab pki` (the ward's certificates), `rehab ward
//! config` (every participant's zenoh configuration and the router's access control, from the
//! ward file) and `rehab router` (the ward's zenoh router, refusing a bad set-up at start and
//! logging every access it denies).

use anyhow::Context as _;
use rehab_device::ward::{Role, WardPlan, configs, pki};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use zenoh::Wait as _;

/// `rehab pki`: the ward's certificate authority and certificates.
#[derive(Debug, clap::Args)]
pub struct PkiArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PkiAction,
}

/// The PKI actions.
#[derive(Debug, clap::Subcommand)]
pub enum PkiAction {
    /// Create the ward's certificate authority (ca.pem, ca.key) in --dir.
    Init {
        /// The PKI directory (keep ca.key off the stations: it signs every certificate).
        #[arg(long)]
        dir: PathBuf,
        /// The ward's name (written in the CA's certificate).
        #[arg(long)]
        ward: String,
        /// Days the CA is valid; participants' certificates default to a tenth of it.
        #[arg(long, default_value_t = 10 * pki::DEFAULT_VALID_DAYS)]
        days: u32,
    },
    /// Issue a participant's certificate (ROLE-NAME.pem and .key in --dir), or with --ward every
    /// participant's of a ward file that has none yet.
    Issue {
        /// The PKI directory (with the CA).
        #[arg(long)]
        dir: PathBuf,
        /// router, station, console or display.
        #[arg(long, required_unless_present = "ward")]
        role: Option<String>,
        /// The participant's name (a station's is its device id).
        #[arg(required_unless_present = "ward")]
        name: Option<String>,
        /// A router's host names and addresses (repeatable).
        #[arg(long = "host")]
        hosts: Vec<String>,
        /// Issue for every participant of this ward file (the router's hosts from the file).
        #[arg(long, conflicts_with_all = ["role", "name"])]
        ward: Option<PathBuf>,
        /// Days the certificate is valid.
        #[arg(long, default_value_t = pki::DEFAULT_VALID_DAYS)]
        days: u32,
    },
    /// Check a participant's certificate against the ward's CA and its key; prints who it names.
    Check {
        /// The PKI directory (with ca.pem).
        #[arg(long)]
        dir: PathBuf,
        /// The role.
        #[arg(long)]
        role: String,
        /// The name.
        name: String,
    },
}

/// `rehab ward`: a ward of stations behind one router.
#[derive(Debug, clap::Args)]
pub struct WardArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: WardAction,
}

/// The ward actions.
#[derive(Debug, clap::Subcommand)]
pub enum WardAction {
    /// Write the router's and every participant's zenoh configuration (router.json5,
    /// ROLE-NAME.json5), with the access control generated from the ward file.
    Config {
        /// The ward file (docs/ward.md).
        #[arg(long)]
        ward: PathBuf,
        /// Where the certificates are on the machines that will use these files (default: the
        /// PKI directory beside the ward file, `pki/`).
        #[arg(long)]
        pki: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The therapist's ward view: every station as a card, most urgent first, with an e-stop per
    /// station and one for the ward (a console's or a display's configuration).
    View {
        /// The console's zenoh configuration (console-NAME.json5 from `rehab ward config`).
        #[arg(long)]
        config: PathBuf,
        /// Close after this many seconds (tests, screenshots).
        #[arg(long = "quit-after")]
        quit_after: Option<f64>,
        /// Save a PNG of the window here just before closing (with --quit-after).
        #[arg(long, requires = "quit_after")]
        screenshot: Option<PathBuf>,
        /// Do not say the alarms aloud.
        #[arg(long = "no-speech")]
        no_speech: bool,
        /// Open these stations' live views at start (repeatable; a screen watching one bed).
        #[arg(long)]
        follow: Vec<String>,
        /// The view's language, written and spoken (`en`, `it`).
        #[arg(long, default_value_t = rehab_games::language::Language::English)]
        language: rehab_games::language::Language,
    },
}

/// `rehab router`: the ward's zenoh router.
#[derive(Debug, clap::Args)]
pub struct RouterArgs {
    /// The router's zenoh configuration (router.json5 from `rehab ward config`, or zenohd's).
    #[arg(long)]
    pub config: PathBuf,
    /// Stop after this many seconds (tests).
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Runs `rehab pki`.
pub fn run_pki(args: &PkiArgs) -> anyhow::Result<()> {
    match &args.action {
        PkiAction::Init { dir, ward, days } => {
            let ca = pki::init(dir, ward, *days)?;
            println!("ward CA written: {}", ca.display());
        }
        PkiAction::Issue {
            dir,
            role,
            name,
            hosts,
            ward,
            days,
        } => {
            let wanted: Vec<(Role, String, Vec<String>)> = match (ward, role, name) {
                (Some(file), _, _) => {
                    let plan = WardPlan::from_file(file)?;
                    plan.participants()
                        .into_iter()
                        .filter(|(r, n)| !pki::IdentityFiles::in_dir(dir, *r, n).cert.exists())
                        .map(|(r, n)| (r, n, plan.router.hosts.clone()))
                        .collect()
                }
                (None, Some(role), Some(name)) => {
                    vec![(Role::from_name(role)?, name.clone(), hosts.clone())]
                }
                _ => anyhow::bail!("give --role and NAME, or --ward FILE"),
            };
            for (role, name, hosts) in wanted {
                let files = pki::issue(dir, role, &name, &hosts, *days)?;
                println!(
                    "{}: {} (key {})",
                    role.common_name(&name),
                    files.cert.display(),
                    files.key.display()
                );
            }
        }
        PkiAction::Check { dir, role, name } => {
            let files = pki::IdentityFiles::in_dir(dir, Role::from_name(role)?, name);
            let id = pki::check_identity(&files)?;
            println!(
                "{}: valid, signed by {}, expires at {} (Unix time)",
                id.role.common_name(&id.name),
                files.ca.display(),
                id.not_after_unix
            );
        }
    }
    Ok(())
}

/// Runs `rehab ward`.
pub fn run_ward(args: &WardArgs) -> anyhow::Result<()> {
    match &args.action {
        WardAction::Config { ward, pki, out } => {
            let plan = WardPlan::from_file(ward)?;
            let pki = match pki {
                Some(p) => p.clone(),
                None => ward
                    .parent()
                    .map_or_else(|| PathBuf::from("pki"), |d| d.join("pki")),
            };
            for file in configs::write_all(&plan, &pki, out)? {
                println!("{}", file.display());
            }
        }
        WardAction::View {
            config,
            quit_after,
            screenshot,
            no_speech,
            follow,
            language,
        } => {
            let speech = (!*no_speech, *language);
            run_view(config, *quit_after, screenshot.clone(), speech, follow)?;
        }
    }
    Ok(())
}

/// The ward view of the participant whose configuration is at `path`: a console's (or, with
/// `displays`, a display's, which may only watch), its certificate checked first.
pub(crate) fn ward_view_of(
    path: &std::path::Path,
    speak: bool,
    displays: bool,
) -> anyhow::Result<crate::ui::ward_view::WardView> {
    let what = format!("{}", path.display());
    let config = configs::read_config(path)?;
    let name = match configs::check_member(&config, &what, (Role::Console, None)) {
        Ok(n) => Role::Console.common_name(&n),
        Err(e) if !displays => return Err(e.into()),
        Err(_) => configs::check_member(&config, &what, (Role::Display, None))
            .map(|n| Role::Display.common_name(&n))?,
    };
    let watch = crate::ward::WardWatch::start(config, &name)
        .map_err(|e| anyhow::anyhow!("starting the ward's session: {e}"))?;
    Ok(crate::ui::ward_view::WardView::new(
        Some(watch),
        &name,
        speak,
    ))
}

/// Opens the ward view with a console's (or a display's) configuration.
fn run_view(
    path: &std::path::Path,
    quit_after: Option<f64>,
    screenshot: Option<PathBuf>,
    (speak, language): (bool, rehab_games::language::Language),
    follow: &[String],
) -> anyhow::Result<()> {
    use crate::ui::ward_console::WardApp;
    for id in follow {
        rehab_device::protocol::DeviceKeys::new(id)
            .map_err(|e| anyhow::anyhow!("--follow {id:?}: {e}"))?;
    }
    super::require_display("give the window a virtual display: `xvfb-run -a rehab ward view …`")?;
    let mut view = ward_view_of(path, speak, true)?;
    view.language = language;
    for id in follow {
        view.follow(id);
    }
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("rehab — ward")
            .with_inner_size([1280.0, 720.0]),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "rehab-ward",
        native,
        Box::new(move |_cc| Ok(Box::new(WardApp::new(view, quit_after, screenshot)))),
    )
    .map_err(|e| anyhow::anyhow!("the ward view's window failed: {e}"))
}

/// Runs the ward's router until SIGINT/SIGTERM (or `--duration`).
pub fn run_router(args: &RouterArgs) -> anyhow::Result<()> {
    let what = format!("--config {}", args.config.display());
    let config = configs::read_config(&args.config)?;
    let name = configs::check_router(&config, &what)?;
    let listen = config.get_json("listen/endpoints").unwrap_or_default();
    let session = zenoh::open(config)
        .wait()
        .map_err(|e| anyhow::anyhow!("{what}: starting the router: {e}"))?;
    tracing::info!(router = %name, listen = %listen, "ward router running (TLS, mutual authentication, access control)");
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone()).context("installing signal handlers")?;
    }
    let clock = rehab_device::timekeeping::MonotonicClock::new();
    while !stop.load(Ordering::Relaxed) && args.duration.is_none_or(|d| clock.now() < d) {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    session
        .close()
        .wait()
        .map_err(|e| anyhow::anyhow!("closing the router: {e}"))?;
    tracing::info!("ward router stopped");
    Ok(())
}
