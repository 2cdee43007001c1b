//! `rehab session --headless`: a complete closed-loop session with no window, recorded to MCAP and
//! written to the records of a registered patient.

use super::load_exercise;
use std::path::PathBuf;

/// A complete closed-loop session with no window, recorded to MCAP; prints a summary.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("length").required(true).args(["duration", "until_done"])))]
pub struct SessionArgs {
    /// No window: required, so a script says what it runs (the window is `rehab` without a
    /// subcommand).
    #[arg(long, required = true)]
    pub headless: bool,
    /// The device: `sim:<profile>` (an embedded simulated device) or `id:<device id>` (a
    /// running one, reached with the zenoh options of the window's command line).
    #[arg(long, default_value = "sim:planar")]
    pub device: String,
    /// Virtual patient of a simulated device.
    #[arg(long, default_value = "healthy")]
    pub patient: String,
    /// Exercise: a preset name in assets/exercises or a .toml file.
    #[arg(long)]
    pub exercise: String,
    /// Stop after this many seconds (or `--until-done`; one of the two is required).
    #[arg(long, conflicts_with = "until_done")]
    pub duration: Option<f64>,
    /// Stop when the game is over (at most 30 minutes; or `--duration`).
    #[arg(long = "until-done")]
    pub until_done: bool,
    /// The recording (default: named by date, patient and game under the data directory's
    /// `recordings/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Pseudonymous patient id written in the recording.
    #[arg(long = "patient-id", default_value = "anonymous")]
    pub patient_id: String,
    /// Surface EMG electrodes on the simulated patient (`sim:` devices): a montage file
    /// (assets/emg/*.toml); the session records the EMG.
    #[arg(long)]
    pub emg: Option<PathBuf>,
    /// The ward's recordings directory (a network share): the finished recording is copied
    /// there (under this machine's name and the date) with its SHA-256 in the records.
    #[arg(long = "ward-recordings")]
    pub ward_recordings: Option<PathBuf>,
    /// The patient's neglected side (003 §1.3), `left` or `right`: a target on that side is
    /// cued from that side (recorded on `/audio/cues`).
    #[arg(long, value_parser = parse_side)]
    pub neglect: Option<rehab_games::body::Side>,
    /// Serve the session live over Foxglove's WebSocket protocol while it runs (the channels of
    /// docs/recording.md's Foxglove section) on ADDR (`HOST:PORT` or a port; default
    /// 127.0.0.1:8765; port 0: any free port, printed). Loopback unless an address is given; a
    /// ward's station (`--zenoh-config`) keeps it on loopback.
    #[arg(long = "foxglove-live", value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::recording::live::DEFAULT_LIVE_ADDR)]
    pub foxglove_live: Option<String>,
    #[command(flatten)]
    pub(crate) haptic: super::HapticArgs,
}

/// Starts the Foxglove live server `--foxglove-live` asks for (and says where it listens).
pub fn start_live(
    addr: Option<&str>,
    in_ward: bool,
) -> anyhow::Result<Option<crate::recording::live::LiveServer>> {
    use crate::recording::live::{self, live_address};
    let Some(addr) = addr else { return Ok(None) };
    let addr = live_address(addr, in_ward)?;
    let server = live::start(addr)?;
    println!("foxglove live: ws://{}", server.addr());
    Ok(Some(server))
}

/// `left` or `right`.
pub fn parse_side(s: &str) -> Result<rehab_games::body::Side, String> {
    rehab_games::body::Side::from_name(s).ok_or_else(|| format!("{s:?}: expected left or right"))
}

/// Runs the session and prints its summary.
pub fn run(
    args: SessionArgs,
    zenoh: &rehab_device::zenoh_config::ZenohArgs,
    data_dir: PathBuf,
    choice: &super::RecordsChoice,
) -> anyhow::Result<()> {
    let SessionArgs {
        device,
        patient,
        exercise,
        duration,
        out,
        patient_id,
        emg,
        ward_recordings,
        neglect,
        foxglove_live,
        haptic,
        ..
    } = args;
    let live = start_live(foxglove_live.as_deref(), zenoh.config_file.is_some())?;
    // A share that is not there is said before the session, not after it.
    let archive = ward_recordings
        .as_deref()
        .map(crate::clinic::archive::RecordingArchive::open)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--ward-recordings: {e}"))?;
    use crate::live::device_link::DeviceChoice;
    use crate::live::headless::{SessionOptions, run_session};
    let device = match device.split_once(':') {
        Some(("sim", profile)) => DeviceChoice::Embedded {
            profile: profile.to_owned(),
            patient: Some(patient.to_owned()),
            ward: None,
            emg: emg.clone(),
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
    let exercise = load_exercise(&exercise)?;
    // A registered patient's session goes into the records too (as the window does).
    // On a ward's server that cannot be reached (now or later in the session), the session
    // plays and records all the same and its rows wait on disk until the server is back.
    let mut records = None;
    // A registered patient's own limb lengths and neglected side (`--neglect` overrides it).
    let mut registered: Option<crate::clinic::records::Patient> = None;
    if choice.exist() {
        use crate::clinic::records::RecordError;
        match choice.open() {
            Ok(mut r) => match r.patient_id(&patient_id) {
                Ok(None) => {}
                Ok(Some(_)) | Err(RecordError::Unreachable { .. }) => {
                    registered = r.patient(&patient_id).ok();
                    let key = r.start_session(&patient_id, None, &exercise, None)?;
                    records = Some((r, key));
                }
                Err(e) => return Err(e.into()),
            },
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
        neglect: neglect.or_else(|| registered.as_ref().and_then(|p| p.neglect())),
        limbs: registered
            .as_ref()
            .map(crate::clinic::records::Patient::limbs),
        live: live
            .as_ref()
            .map(crate::recording::live::LiveServer::channels),
        priority: haptic.haptic_priority,
    })?;
    println!("{summary}");
    if summary.recording_failure.is_none() {
        println!("written to {}", summary.file.display());
    }
    if let Some((mut r, id)) = records {
        // The same session log as the window's, from the session's events.
        let mut log = crate::clinic::session_log::SessionLog::new(&exercise);
        for e in &summary.events {
            log.on_event(e);
        }
        let indicators = crate::recording::reader::Recording::read(&summary.file)
            .ok()
            .and_then(|rec| crate::clinic::report::session_indicators(&rec));
        r.set_session_recording(&id, &summary.file.display().to_string())?;
        let outcome = crate::clinic::records::therapy::SessionOutcome {
            indicators,
            ..log.outcome(
                summary.game_seconds,
                false,
                summary.recording_failure.clone(),
            )
        };
        r.finish_session(&id, &outcome)?;
        if r.pending().is_none_or(|q| q.is_empty()) {
            println!("written to the records of patient {patient_id}");
        }
        records = Some((r, id));
    }
    if let (Some(archive), None) = (&archive, &summary.recording_failure) {
        // The local recording stays as it is whatever happens here.
        let archived = archive
            .archive(&summary.file, &crate::clinic::archive::station_name())
            .map_err(|e| {
                anyhow::anyhow!(
                    "archiving the recording (kept at {}): {e}",
                    summary.file.display()
                )
            })?;
        println!(
            "archived to {} (SHA-256 {})",
            archived.path.display(),
            archived.sha256
        );
        if let Some((r, _)) = records.as_mut() {
            r.set_session_archive(
                &summary.file.display().to_string(),
                &archived.path.display().to_string(),
                &archived.sha256,
            )?;
        }
    }
    if let Some((r, _)) = &records
        && let Some(queue) = r.pending().filter(|q| !q.is_empty())
    {
        let waiting = queue.len();
        println!(
            "the records at {} cannot be reached: {waiting} session rows wait in {} (written at \
             the next session, or by `rehab records sync`)",
            r.location(),
            queue.path().display()
        );
    }
    if let Some(failure) = &summary.recording_failure {
        anyhow::bail!("the recording {} failed: {failure}", summary.file.display());
    }
    Ok(())
}
