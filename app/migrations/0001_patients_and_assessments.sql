-- Records, version 1: patients and clinical assessments. Applied in one transaction by
-- app/src/records/mod.rs; the database's user_version is the number of migrations applied.

CREATE TABLE patient (
    id INTEGER PRIMARY KEY,
    -- Pseudonymous id used in recordings and exports (never a name).
    pseudonym TEXT NOT NULL UNIQUE,
    affected_side TEXT NOT NULL CHECK (affected_side IN ('left', 'right')),
    upper_arm_m REAL NOT NULL,
    forearm_m REAL NOT NULL,
    hand_m REAL NOT NULL,
    stroke_date TEXT,
    admission_date TEXT,
    study_group TEXT,
    created TEXT NOT NULL
);

CREATE TABLE assessment (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    date TEXT NOT NULL,
    -- The scales as JSON (validated before they are written): see records::assessment.
    scales TEXT NOT NULL,
    notes TEXT NOT NULL DEFAULT '',
    created TEXT NOT NULL
);

CREATE INDEX assessment_by_patient ON assessment(patient_id, date);
