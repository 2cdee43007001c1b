-- Records, version 2: diagnostics (ELISE mode 1): per axis the active range of motion and the
-- maximum voluntary force in each direction, measured with the device transparent.

CREATE TABLE diagnostic (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    date TEXT NOT NULL,
    -- One row per axis: range of motion (m or rad) and the largest force toward + and −
    -- (N or N·m, both ≥ 0).
    axis TEXT NOT NULL,
    range_of_motion REAL NOT NULL CHECK (range_of_motion >= 0),
    max_force_positive REAL NOT NULL CHECK (max_force_positive >= 0),
    max_force_negative REAL NOT NULL CHECK (max_force_negative >= 0),
    -- The recording it was measured from, if any.
    recording TEXT,
    created TEXT NOT NULL
);

CREATE INDEX diagnostic_by_patient ON diagnostic(patient_id, axis, date);
