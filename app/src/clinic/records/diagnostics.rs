//! Diagnostics in the records: range of motion and maximum force per axis and direction, stored
//! per measurement, and their change since the first.

use super::*;

/// Progress of one diagnostic quantity: the first and the latest measurement and the change in
/// % of the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// First measured value.
    pub first: f64,
    /// Latest measured value.
    pub latest: f64,
    /// (latest − first) / first × 100 (`None` when the first is 0).
    pub change_percent: Option<f64>,
}

impl Progress {
    fn of(first: f64, latest: f64) -> Self {
        Self {
            first,
            latest,
            change_percent: (first != 0.0).then(|| (latest - first) / first * 100.0),
        }
    }

    /// The change as a reader sees it: `+12 %`, or `–` when the first was 0.
    pub fn change_text(&self) -> String {
        self.change_percent
            .map_or("–".to_owned(), |c| format!("{c:+.0} %"))
    }
}

/// One axis's diagnostics, latest against the first: (axis, range of motion, maximum force in the
/// positive direction, in the negative).
pub type AxisProgress = (String, Progress, Progress, Progress);

impl Records {
    /// Stores diagnostics of a patient (all in one transaction).
    pub fn add_diagnostics(
        &mut self,
        pseudonym: &str,
        diagnostics: &[Diagnostic],
    ) -> Result<(), RecordError> {
        for d in diagnostics {
            d.validate()?;
        }
        let patient = self.require_patient(pseudonym)?;
        let created = rehab_device::timekeeping::rfc3339_now();
        self.db()?.transaction(|db| {
            for d in diagnostics {
                db.execute(
                    "INSERT INTO diagnostic (patient_id, date, axis, range_of_motion, \
                     max_force_positive, max_force_negative, recording, created) \
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
                    values![
                        patient,
                        &d.date,
                        &d.axis,
                        d.range_of_motion,
                        d.max_force_positive,
                        d.max_force_negative,
                        &d.recording,
                        &created
                    ],
                )?;
            }
            Ok(())
        })
    }

    /// A patient's diagnostics, oldest first.
    pub fn diagnostics(&self, pseudonym: &str) -> Result<Vec<Diagnostic>, RecordError> {
        self.db()?
            .query(
                "SELECT d.date, d.axis, d.range_of_motion, d.max_force_positive, \
                 d.max_force_negative, d.recording FROM diagnostic d \
                 JOIN patient p ON p.id = d.patient_id WHERE p.pseudonym = ?1 \
                 ORDER BY d.date, d.id",
                values![pseudonym],
            )?
            .iter()
            .map(|r| {
                Ok(Diagnostic {
                    date: r.text(0)?,
                    axis: r.text(1)?,
                    range_of_motion: r.f64(2)?,
                    max_force_positive: r.f64(3)?,
                    max_force_negative: r.f64(4)?,
                    recording: r.opt_text(5)?,
                })
            })
            .collect()
    }

    /// Progress per axis since the first diagnostic: (axis, range of motion, max force +,
    /// max force −), each as % change from the first measurement.
    pub fn diagnostic_progress(&self, pseudonym: &str) -> Result<Vec<AxisProgress>, RecordError> {
        let all = self.diagnostics(pseudonym)?;
        let mut axes: Vec<String> = Vec::new();
        for d in &all {
            if !axes.contains(&d.axis) {
                axes.push(d.axis.clone());
            }
        }
        Ok(axes
            .into_iter()
            .filter_map(|axis| {
                let mine: Vec<&Diagnostic> = all.iter().filter(|d| d.axis == axis).collect();
                let (first, latest) = (mine.first()?, mine.last()?);
                Some((
                    axis.clone(),
                    Progress::of(first.range_of_motion, latest.range_of_motion),
                    Progress::of(first.max_force_positive, latest.max_force_positive),
                    Progress::of(first.max_force_negative, latest.max_force_negative),
                ))
            })
            .collect())
    }
}
