-- Records, version 3: taught paths (learning mode), prescriptions (a session plan with how often
-- and from when) and the sessions run (adherence, the recording, the session's indicators).

CREATE TABLE taught_path (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    name TEXT NOT NULL,
    -- Via points, m, as JSON [[x, y, z], …]; the first is the rest position.
    points TEXT NOT NULL,
    created TEXT NOT NULL,
    UNIQUE (patient_id, name)
);

CREATE TABLE prescription (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    name TEXT NOT NULL,
    -- The session plan as JSON (rehab_games::plan::SessionPlan), validated before it is written.
    plan TEXT NOT NULL,
    sessions_per_week INTEGER NOT NULL CHECK (sessions_per_week BETWEEN 1 AND 14),
    start_date TEXT NOT NULL,
    end_date TEXT,
    active INTEGER NOT NULL DEFAULT 1,
    created TEXT NOT NULL
);

CREATE TABLE session (
    id INTEGER PRIMARY KEY,
    patient_id INTEGER NOT NULL REFERENCES patient(id),
    prescription_id INTEGER REFERENCES prescription(id),
    game TEXT NOT NULL,
    started TEXT NOT NULL,
    ended TEXT,
    -- running, completed (the plan or game finished), stopped (ended early)
    status TEXT NOT NULL CHECK (status IN ('running', 'completed', 'stopped')),
    -- Seconds in exercise (not resting).
    active_seconds REAL NOT NULL DEFAULT 0,
    cycles_done INTEGER NOT NULL DEFAULT 0,
    cycles_planned INTEGER NOT NULL DEFAULT 0,
    recording TEXT,
    -- The session's indicators per direction as JSON, when analysed.
    indicators TEXT
);

CREATE INDEX taught_path_by_patient ON taught_path(patient_id, name);
CREATE INDEX prescription_by_patient ON prescription(patient_id, start_date);
CREATE INDEX session_by_patient ON session(patient_id, started);
