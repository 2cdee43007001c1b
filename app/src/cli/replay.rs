//! `rehab replay`: a recorded session rendered to PNG frames and a contact sheet, or verified bit
//! for bit against a re-run of its game.

use std::path::{Path, PathBuf};

/// Render a recorded session to PNG frames and a contact sheet, or verify it.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording (.mcap).
    pub file: PathBuf,
    /// Folder for the frames.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Start, s.
    #[arg(long, default_value_t = 0.0)]
    pub from: f64,
    /// End, s.
    #[arg(long)]
    pub to: Option<f64>,
    /// Camera: game, top, perspective, first_person, third_person.
    #[arg(long, default_value = "game")]
    pub view: String,
    /// Re-run the game from the recorded device state and check it reproduces the recorded
    /// scenes and proxy commands bit for bit.
    #[arg(long)]
    pub verify: bool,
    /// Benchmark: time the rendering as a multiple of real time, against a baseline that
    /// only clears and reads back the same frames.
    #[arg(long)]
    pub bench: bool,
    /// Rendering quality (auto: full on a GPU, fast on a CPU rasteriser such as lavapipe; each
    /// value is described below).
    #[arg(long, value_enum, default_value_t = crate::render::RenderQuality::Auto)]
    pub quality: crate::render::RenderQuality,
    /// How many renderers draw frames at once, each with its own device (1 to 8; default: two
    /// on a CPU rasteriser, which leaves a core idle with one, and one on a GPU).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=8))]
    pub renderers: Option<u8>,
    /// Also write the session's sound cues (from `/audio/cues`, at their gain and side) over the
    /// same span as a WAV file (with or without `--out`).
    #[arg(long)]
    pub audio: Option<PathBuf>,
}

/// The recording's cues from `from` (s) to `to` (s; the last state's time without it) as a WAV
/// file; returns how many cues it holds.
fn write_audio(
    recording: &crate::recording::reader::Recording,
    path: &Path,
    from: f64,
    to: Option<f64>,
) -> anyhow::Result<usize> {
    use crate::audio::track::{TrackCue, mix, write_wav};
    let seconds = |t: u64| t as f64 * 1e-9;
    let end = to.unwrap_or_else(|| {
        recording
            .states
            .last()
            .map_or(0.0, |(t, _)| seconds(*t) + 1.5)
    });
    let cues: Vec<TrackCue> = recording
        .cues
        .iter()
        .filter(|(t, _)| (from..end).contains(&seconds(*t)))
        .map(|(t, c)| TrackCue {
            time: seconds(*t) - from,
            cue: c.cue,
            gain: c.gain,
            pan: c.pan,
        })
        .collect();
    write_wav(path, mix(&cues, end - from)).map_err(|e| anyhow::anyhow!(e))?;
    Ok(cues.len())
}

/// Renders or verifies.
pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    let ReplayArgs {
        file,
        out,
        fps,
        size,
        from,
        to,
        view,
        verify,
        bench,
        audio,
        quality,
        renderers,
    } = args;
    let (file, size, view): (&Path, &str, &str) = (&file, &size, &view);
    use crate::recording::reader::Recording;
    use crate::replay::{RenderOptions, render_frames, verify as verify_run};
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
        if let Some(why) = &v.scenes_not_compared {
            println!("scenes not compared: {why}");
            println!("the game's haptics reproduce the recording bit for bit");
        } else {
            println!("the game and its haptic world reproduce the recording bit for bit");
        }
        return Ok(());
    }
    if let Some(path) = &audio {
        let n = write_audio(&recording, path, from, to)?;
        println!("{n} sound cues in {}", path.display());
    }
    let Some(out) = out else {
        if audio.is_some() {
            return Ok(());
        }
        anyhow::bail!("give --out DIR for the frames (or --verify, or --audio FILE.wav)");
    };
    if !(fps.is_finite() && (1.0..=240.0).contains(&fps)) {
        anyhow::bail!("--fps {fps} is out of range: expected 1 to 240");
    }
    let [w, h] = super::parse_size("--size", size)?;
    let view = match view {
        "game" => None,
        "top" => Some(CameraPreset::Top),
        "perspective" => Some(CameraPreset::Perspective),
        "first_person" | "patient" => Some(CameraPreset::FirstPerson),
        "third_person" => Some(CameraPreset::ThirdPerson),
        other => anyhow::bail!(
            "--view {other:?}: expected game, top, perspective, first_person, third_person"
        ),
    };
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let clock = rehab_device::timekeeping::MonotonicClock::new();
    let n = render_frames(
        &recording,
        &out,
        &RenderOptions {
            fps,
            size: [w, h],
            from,
            to,
            view,
            quality,
            renderers: renderers.map(usize::from),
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
        let (baseline, quality) = crate::replay::clear_and_read_back(n, [w, h], quality)?;
        let session = n as f64 / fps;
        println!(
            "replay: {n} frames ({w}x{h}, {fps} fps, PNG, {} quality) of {session:.1} s in \
             {rendering:.2} s: {:.2}x real time ({:.1} ms per frame)",
            quality.name(),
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
