//! The therapist's records: patients, clinical assessments, diagnostics (range of motion and
//! maximum voluntary force), taught paths, prescriptions and sessions. In one SQLite file (the
//! app's data directory by default, a station alone) or on a PostgreSQL server (a ward's
//! stations and consoles sharing one: `--records postgres://…`), through the same API and the
//! same migrations ([`database`]). Schema migrations are versioned in the repository
//! (`app/migrations/NNNN_*.sql`, applied in order in one transaction each). On SQLite every write
//! is a transaction with `synchronous = FULL` in WAL mode, so a crash or a full disk loses
//! nothing already confirmed; on a server, a station that loses it queues its session rows on
//! disk ([`pending`]) and writes them when it is back. Values are validated before they are
//! written; a refusal names the field.

pub mod assessment;
pub mod database;
pub mod pending;
pub mod therapy;

mod calendar;
mod diagnostics;
mod export;
mod patient;
mod session_rows;

pub use diagnostics::{AxisProgress, Progress};
pub use patient::Patient;
pub use session_rows::SessionKey;

use assessment::ClinicalScales;
use calendar::check_date;
pub use database::RecordsLocation;
use database::{Database, values};
use pending::PendingRows;
use rehab_physics::OutOfRange;
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// The migrations, in order.
const MIGRATIONS: [(&str, &str); 8] = [
    (
        "0001_patients_and_assessments",
        include_str!("../../../migrations/0001_patients_and_assessments.sql"),
    ),
    (
        "0002_diagnostics",
        include_str!("../../../migrations/0002_diagnostics.sql"),
    ),
    (
        "0003_prescriptions_and_sessions",
        include_str!("../../../migrations/0003_prescriptions_and_sessions.sql"),
    ),
    (
        "0004_failed_sessions",
        include_str!("../../../migrations/0004_failed_sessions.sql"),
    ),
    (
        "0005_recording_archive",
        include_str!("../../../migrations/0005_recording_archive.sql"),
    ),
    (
        "0006_session_keys",
        include_str!("../../../migrations/0006_session_keys.sql"),
    ),
    (
        "0007_neglect_side",
        include_str!("../../../migrations/0007_neglect_side.sql"),
    ),
    (
        "0008_patient_language",
        include_str!("../../../migrations/0008_patient_language.sql"),
    ),
];

/// The schema version this program makes (the number of migrations).
pub const SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

/// Errors of the records.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// SQLite failed.
    #[error("{path}: {source}")]
    Sqlite {
        /// The database file.
        path: PathBuf,
        /// Cause.
        source: rusqlite::Error,
    },
    /// A value out of its range ([`OutOfRange`]'s check and words), inconsistent with another, or
    /// not one of its choices.
    #[error("{field}: {message}")]
    Invalid {
        /// The field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The PostgreSQL server refused a statement.
    #[error("{at}: {source}")]
    Postgres {
        /// The server (its URL, the password hidden).
        at: String,
        /// Cause.
        source: postgres::Error,
    },
    /// The records' server cannot be reached (down, restarting, the network lost).
    #[error("{at}: the records server cannot be reached: {message}")]
    Unreachable {
        /// The server (its URL, the password hidden).
        at: String,
        /// What the connection said.
        message: String,
    },
    /// The database is newer than this program.
    #[error("{at}: schema version {found} is newer than this program's {known}; update rehab")]
    TooNew {
        /// The database file or server.
        at: String,
        /// Its version.
        found: i64,
        /// The newest this program knows.
        known: i64,
    },
    /// No such record.
    #[error("no {what} {id}")]
    NotFound {
        /// What.
        what: &'static str,
        /// Its id.
        id: String,
    },
}

/// Runs `f` again while SQLite answers `SQLITE_BUSY` (for up to 10 s): a journal-mode change, or
/// a first read of a fresh WAL file that another process is still setting up, can be answered
/// busy at once, without waiting in the busy handler (six `rehab export` started together on an
/// empty data directory showed it on a loaded machine).
fn retry_while_busy<T>(mut f: impl FnMut() -> rusqlite::Result<T>) -> rusqlite::Result<T> {
    let clock = rehab_device::timekeeping::MonotonicClock::new();
    loop {
        match f() {
            Err(rusqlite::Error::SqliteFailure(e, _))
                if e.code == rusqlite::ErrorCode::DatabaseBusy && clock.now() < 10.0 =>
            {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            other => return other,
        }
    }
}

/// Maps SQLite errors on the file at `path` (usable while the connection is borrowed).
fn sqlite_error(path: &Path) -> impl Fn(rusqlite::Error) -> RecordError + '_ {
    move |source| RecordError::Sqlite {
        path: path.to_owned(),
        source,
    }
}

impl From<OutOfRange> for RecordError {
    fn from(e: OutOfRange) -> Self {
        Self::Invalid {
            message: e.value_and_reason(),
            field: e.field.into_owned(),
        }
    }
}

fn invalid(field: &str, message: String) -> RecordError {
    RecordError::Invalid {
        field: field.to_owned(),
        message,
    }
}

/// A stored assessment.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredAssessment {
    /// Row id.
    pub id: i64,
    /// Date, YYYY-MM-DD.
    pub date: String,
    /// The scales.
    pub scales: ClinicalScales,
    /// Free-text notes.
    pub notes: String,
}

/// A diagnostic measurement of one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Date, YYYY-MM-DD.
    pub date: String,
    /// The axis's name (the device profile's).
    pub axis: String,
    /// Active range of motion, m or rad.
    pub range_of_motion: f64,
    /// Largest voluntary force toward +, N or N·m.
    pub max_force_positive: f64,
    /// Largest voluntary force toward −, N or N·m (a magnitude).
    pub max_force_negative: f64,
    /// The recording it was measured from.
    pub recording: Option<String>,
}

impl Diagnostic {
    /// The diagnostics of every axis of a transparent session's device states: range of motion
    /// (max − min position) and the largest measured force each way. `axes` names the axes.
    pub fn from_states(
        date: &str,
        axes: &[String],
        states: &[rehab_device::protocol::DeviceStateMsg],
        recording: Option<String>,
    ) -> Result<Vec<Self>, RecordError> {
        if states.len() < 2 {
            return Err(invalid(
                "recording",
                format!("{} state samples: nothing to measure", states.len()),
            ));
        }
        Ok(axes
            .iter()
            .enumerate()
            .take(rehab_device::profile::MAX_DOF)
            .map(|(i, name)| {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                let (mut fp, mut fn_) = (0.0_f64, 0.0_f64);
                for s in states {
                    lo = lo.min(s.position[i]);
                    hi = hi.max(s.position[i]);
                    fp = fp.max(s.measured_force[i]);
                    fn_ = fn_.max(-s.measured_force[i]);
                }
                Self {
                    date: date.to_owned(),
                    axis: name.clone(),
                    range_of_motion: hi - lo,
                    max_force_positive: fp,
                    max_force_negative: fn_,
                    recording: recording.clone(),
                }
            })
            .collect())
    }

    fn validate(&self) -> Result<(), RecordError> {
        check_date("date", &self.date)?;
        for (field, v) in [
            ("range_of_motion", self.range_of_motion),
            ("max_force_positive", self.max_force_positive),
            ("max_force_negative", self.max_force_negative),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, format!("{v}: must be a finite number ≥ 0")));
            }
        }
        Ok(())
    }
}

/// The records database.
#[derive(Debug)]
pub struct Records {
    db: Database,
    /// Whether the schema is known to be up to date (a server opened while unreachable is
    /// migrated on its first answer).
    migrated: Cell<bool>,
    /// A server's session rows waiting on disk while it cannot be reached.
    pending: Option<PendingRows>,
    /// What the flush at opening wrote.
    flushed_at_open: pending::Flushed,
}

impl Records {
    /// The default file: `records.sqlite` in the data directory.
    pub fn default_path(data_dir: &Path) -> PathBuf {
        data_dir.join("records.sqlite")
    }

    /// Opens (creating) the SQLite file and brings its schema up to date.
    pub fn open(path: &Path) -> Result<Self, RecordError> {
        Self::open_at(&RecordsLocation::Sqlite(path.to_owned()), None)
    }

    /// Opens the records at `location` and brings the schema up to date. For a server, with a
    /// queue file (`pending`, see [`PendingRows::default_path`]) the station works while the
    /// server cannot be reached: it opens anyway (reads answer [`RecordError::Unreachable`]),
    /// session rows wait in the queue, and what waits from an earlier run is written now if the
    /// server answers. Without a queue, an unreachable server is an error.
    pub fn open_at(
        location: &RecordsLocation,
        pending: Option<&Path>,
    ) -> Result<Self, RecordError> {
        let db = Database::open(location)?;
        let pending = match (&db, pending) {
            (Database::Postgres(_), Some(path)) => Some(PendingRows::open(path)?),
            _ => None,
        };
        let mut records = Self {
            db,
            migrated: Cell::new(false),
            pending,
            flushed_at_open: pending::Flushed::default(),
        };
        match records.db() {
            Ok(_) => {
                records.flushed_at_open = records.flush_pending()?;
            }
            Err(RecordError::Unreachable { at, message }) if records.pending.is_some() => {
                tracing::warn!(
                    "the records at {at} cannot be reached ({message}): session rows wait on disk"
                );
            }
            Err(e) => return Err(e),
        }
        Ok(records)
    }

    /// The database, its schema brought up to date first if it was not yet.
    fn db(&self) -> Result<&Database, RecordError> {
        if !self.migrated.get() {
            self.db.migrate(&MIGRATIONS)?;
            self.migrated.set(true);
        }
        Ok(&self.db)
    }

    /// Where the records are (a file's path, or a server's URL with its password hidden).
    pub fn location(&self) -> &str {
        self.db.at()
    }

    /// The queue of session rows waiting on disk for a server (none for a file).
    pub fn pending(&self) -> Option<&PendingRows> {
        self.pending.as_ref()
    }

    /// What opening the records wrote of the session rows that waited on disk.
    pub fn flushed_at_open(&self) -> pending::Flushed {
        self.flushed_at_open
    }

    /// Writes the session rows waiting on disk, in order, if the server answers; what it could
    /// not take waits on. Returns what was done.
    pub fn flush_pending(&mut self) -> Result<pending::Flushed, RecordError> {
        let Some(mut queue) = self.pending.take() else {
            return Ok(pending::Flushed::default());
        };
        let done = queue.flush(|row| self.apply_session_row(row));
        self.pending = Some(queue);
        let done = done?;
        if done.written + done.rejected > 0 {
            tracing::info!(
                "records at {}: {} queued session rows written, {} refused, {} waiting",
                self.db.at(),
                done.written,
                done.rejected,
                done.waiting
            );
        }
        Ok(done)
    }

    /// The schema version (migrations applied).
    pub fn schema_version(&self) -> Result<i64, RecordError> {
        self.db()?.schema_version()
    }

    /// Registers a patient; returns its row id. A pseudonym already in use is refused.
    pub fn add_patient(&mut self, patient: &Patient) -> Result<i64, RecordError> {
        patient.validate()?;
        if self.patient_id(&patient.pseudonym)?.is_some() {
            return Err(invalid(
                "pseudonym",
                format!("{:?} is already registered", patient.pseudonym),
            ));
        }
        let created = rehab_device::timekeeping::rfc3339_now();
        self.db()?.insert(
            "INSERT INTO patient (pseudonym, affected_side, upper_arm_m, forearm_m, hand_m, \
             stroke_date, admission_date, study_group, neglect_side, language, created) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
            values![
                &patient.pseudonym,
                &patient.affected_side,
                patient.upper_arm_m,
                patient.forearm_m,
                patient.hand_m,
                &patient.stroke_date,
                &patient.admission_date,
                &patient.study_group,
                &patient.neglect_side,
                &patient.language,
                created
            ],
        )
    }

    /// The row id of a registered pseudonym, or `NotFound`.
    fn require_patient(&self, pseudonym: &str) -> Result<i64, RecordError> {
        self.patient_id(pseudonym)?
            .ok_or_else(|| RecordError::NotFound {
                what: "patient",
                id: pseudonym.to_owned(),
            })
    }

    /// One UPDATE of row `id`; `NotFound` (naming `what`) when no row has that id.
    fn update_row(
        &mut self,
        what: &'static str,
        id: impl std::fmt::Display,
        sql: &str,
        values: &[database::SqlValue],
    ) -> Result<(), RecordError> {
        if self.db()?.execute(sql, values)? == 0 {
            return Err(RecordError::NotFound {
                what,
                id: id.to_string(),
            });
        }
        Ok(())
    }

    /// The row id of a pseudonym.
    pub fn patient_id(&self, pseudonym: &str) -> Result<Option<i64>, RecordError> {
        self.db()?
            .query(
                "SELECT id FROM patient WHERE pseudonym = ?1",
                values![pseudonym],
            )?
            .first()
            .map(|r| r.i64(0))
            .transpose()
    }

    /// A patient by pseudonym.
    pub fn patient(&self, pseudonym: &str) -> Result<Patient, RecordError> {
        let rows = self.db()?.query(
            "SELECT pseudonym, affected_side, upper_arm_m, forearm_m, hand_m, stroke_date, \
             admission_date, study_group, neglect_side, language FROM patient WHERE pseudonym = ?1",
            values![pseudonym],
        )?;
        let r = rows.first().ok_or_else(|| RecordError::NotFound {
            what: "patient",
            id: pseudonym.to_owned(),
        })?;
        Ok(Patient {
            pseudonym: r.text(0)?,
            affected_side: r.text(1)?,
            upper_arm_m: r.f64(2)?,
            forearm_m: r.f64(3)?,
            hand_m: r.f64(4)?,
            stroke_date: r.opt_text(5)?,
            admission_date: r.opt_text(6)?,
            study_group: r.opt_text(7)?,
            neglect_side: r.opt_text(8)?,
            language: r.opt_text(9)?,
        })
    }

    /// Sets a registered patient's language (`None`: the console's).
    pub fn set_language(
        &mut self,
        pseudonym: &str,
        language: Option<rehab_games::language::Language>,
    ) -> Result<(), RecordError> {
        let code = language.map(rehab_games::language::Language::code);
        self.update_row(
            "patient",
            pseudonym,
            "UPDATE patient SET language = ?1 WHERE pseudonym = ?2",
            values![code, pseudonym],
        )
    }

    /// Sets a registered patient's neglected side (`None`: none).
    pub fn set_neglect_side(
        &mut self,
        pseudonym: &str,
        side: Option<rehab_games::body::Side>,
    ) -> Result<(), RecordError> {
        let side = side.map(rehab_games::body::Side::name);
        self.update_row(
            "patient",
            pseudonym,
            "UPDATE patient SET neglect_side = ?1 WHERE pseudonym = ?2",
            values![side, pseudonym],
        )
    }

    /// Pseudonyms containing `search` (case-insensitive), sorted (by their bytes, whatever the
    /// server's collation).
    pub fn search_patients(&self, search: &str) -> Result<Vec<String>, RecordError> {
        let search = search.to_lowercase();
        let mut found = self
            .db()?
            .query("SELECT pseudonym FROM patient", &[])?
            .iter()
            .map(|r| r.text(0))
            .filter(|p| {
                p.as_ref()
                    .map_or(true, |p| p.to_lowercase().contains(&search))
            })
            .collect::<Result<Vec<_>, _>>()?;
        found.sort();
        Ok(found)
    }

    /// Stores an assessment of a patient (validated first); returns its row id.
    pub fn add_assessment(
        &mut self,
        pseudonym: &str,
        date: &str,
        scales: &ClinicalScales,
        notes: &str,
    ) -> Result<i64, RecordError> {
        check_date("date", date)?;
        scales.validate()?;
        let patient = self.require_patient(pseudonym)?;
        let json = serde_json::to_string(scales).map_err(|e| invalid("scales", e.to_string()))?;
        let created = rehab_device::timekeeping::rfc3339_now();
        self.db()?.insert(
            "INSERT INTO assessment (patient_id, date, scales, notes, created) \
             VALUES (?1, ?2, ?3, ?4, ?5)",
            values![patient, date, json, notes, created],
        )
    }

    /// A patient's assessments, oldest first.
    pub fn assessments(&self, pseudonym: &str) -> Result<Vec<StoredAssessment>, RecordError> {
        let rows = self.db()?.query(
            "SELECT a.id, a.date, a.scales, a.notes FROM assessment a \
             JOIN patient p ON p.id = a.patient_id WHERE p.pseudonym = ?1 \
             ORDER BY a.date, a.id",
            values![pseudonym],
        )?;
        rows.iter()
            .map(|r| {
                let id = r.i64(0)?;
                let scales = serde_json::from_str(&r.text(2)?).map_err(|e| {
                    invalid(
                        "scales",
                        format!("assessment {id} in {}: {e}", self.db.at()),
                    )
                })?;
                Ok(StoredAssessment {
                    id,
                    date: r.text(1)?,
                    scales,
                    notes: r.text(3)?,
                })
            })
            .collect()
    }

    /// The database's own consistency check ("ok" when sound): SQLite's `integrity_check`; on a
    /// server, every table of the schema read through (the server keeps its own storage sound).
    pub fn integrity_check(&self) -> Result<String, RecordError> {
        let db = self.db()?;
        if db.is_server() {
            for table in [
                "patient",
                "assessment",
                "diagnostic",
                "taught_path",
                "prescription",
                "session",
            ] {
                db.query(&format!("SELECT count(*) FROM {table}"), &[])?;
            }
            return Ok("ok".into());
        }
        db.query("PRAGMA integrity_check", &[])?
            .first()
            .map_or(Ok("no answer".into()), |r| r.text(0))
    }
}
