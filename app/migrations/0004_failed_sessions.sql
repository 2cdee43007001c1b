-- A session can end failed: its recording could not be written (a full disk, a write error),
-- with the reason. SQLite cannot change a CHECK constraint in place: the table is rebuilt with
-- the same rows (nothing references it).

CREATE TABLE session_new (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    prescription_id INTEGER REFERENCES prescription(id),
    game TEXT NOT NULL,
    started TEXT NOT NULL,
    ended TEXT,
    -- running, completed (the plan or game finished), stopped (ended early), failed (see failure)
    status TEXT NOT NULL CHECK (status IN ('running', 'completed', 'stopped', 'failed')),
    -- Seconds in exercise (not resting).
    active_seconds REAL NOT NULL DEFAULT 0,
    cycles_done INTEGER NOT NULL DEFAULT 0,
    cycles_planned INTEGER NOT NULL DEFAULT 0,
    recording TEXT,
    -- The session's indicators per direction as JSON, when analysed.
    indicators TEXT,
    -- Why a failed session failed.
    failure TEXT
);

INSERT INTO session_new (id, patient_id, prescription_id, game, started, ended, status,
                         active_seconds, cycles_done, cycles_planned, recording, indicators)
SELECT id, patient_id, prescription_id, game, started, ended, status,
       active_seconds, cycles_done, cycles_planned, recording, indicators
FROM session;

DROP TABLE session;
ALTER TABLE session_new RENAME TO session;
CREATE INDEX session_by_patient ON session(patient_id, started);
