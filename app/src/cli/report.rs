//! `rehab report`: a session report from a recording, or a period report from the records.

use std::path::PathBuf;

/// Write a report: of one recorded session (`rehab report FILE.mcap --out DIR`) or of a
/// patient over a period from the records (`rehab report --patient ID --from DATE --to DATE
/// --out DIR`). Writes report.pdf (A4), report.html (one file) and CSV.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// A recorded session (.mcap).
    pub recording: Option<PathBuf>,
    /// The patient (pseudonymous id) for a period report.
    #[arg(long, conflicts_with = "recording")]
    pub patient: Option<String>,
    /// First day of the period (YYYY-MM-DD); default 28 days before --to.
    #[arg(long, requires = "patient")]
    pub from: Option<String>,
    /// Last day of the period (YYYY-MM-DD); default today.
    #[arg(long, requires = "patient")]
    pub to: Option<String>,
    /// Folder for the files.
    #[arg(long)]
    pub out: PathBuf,
    /// Blinded: leave the study group out.
    #[arg(long)]
    pub blinded: bool,
    /// Also write each printed page as PNG (page_1.png, …).
    #[arg(long)]
    pub png: bool,
    /// The language of the PDF and the HTML (`en`, `it`): their words, decimal marks and dates.
    /// The CSV files are in English whatever it is.
    #[arg(long, default_value_t = rehab_games::language::Language::English)]
    pub language: rehab_games::language::Language,
}

/// Writes the report and prints the files.
pub fn run(args: &ReportArgs, choice: &super::RecordsChoice) -> anyhow::Result<()> {
    let (recording, patient, from, to, out, blinded, png) = (
        args.recording.as_deref(),
        args.patient.as_deref(),
        args.from.as_deref(),
        args.to.as_deref(),
        args.out.as_path(),
        args.blinded,
        args.png,
    );
    let report = match (recording, patient) {
        (Some(file), _) => {
            let recording = crate::recording::reader::Recording::read(file)?;
            crate::clinic::report::session_report(&recording, file, args.language)?
        }
        (None, Some(pseudonym)) => {
            let mut records = choice.open()?;
            let to = to.map_or_else(
                || rehab_device::timekeeping::rfc3339_now()[..10].to_owned(),
                str::to_owned,
            );
            let from = match from {
                Some(f) => f.to_owned(),
                None => records.days_before(&to, 27)?,
            };
            crate::clinic::report::period_report(
                &mut records,
                pseudonym,
                (&from, &to),
                blinded,
                args.language,
            )?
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
