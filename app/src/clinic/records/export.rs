//! The records as CSV files for a study: patients, assessments, diagnostics and sessions, with
//! pseudonymous ids only (and without the study group when blinded).

use super::*;

impl Records {
    /// Every patient's pseudonym, sorted.
    pub fn all_patients(&self) -> Result<Vec<Patient>, RecordError> {
        self.search_patients("")?
            .iter()
            .map(|p| self.patient(p))
            .collect()
    }

    /// Writes `patients.csv`, `assessments.csv`, `diagnostics.csv`, `sessions.csv` and
    /// `session_indicators.csv` (long form: patient, session, direction, indicator, value) into
    /// `dir` (SI units, one row per record, pseudonymous ids only). `blinded` leaves the study group out (for the
    /// assessors of a study). Returns the files written.
    pub fn export_csv(&self, dir: &Path, blinded: bool) -> Result<Vec<PathBuf>, RecordError> {
        let io = |path: &Path, e: String| invalid("export", format!("{}: {e}", path.display()));
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e.to_string()))?;
        let patients = self.all_patients()?;
        let mut written = Vec::new();

        let path = dir.join("patients.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, e.to_string()))?;
        let mut header = vec![
            "patient",
            "affected_side",
            "upper_arm_m",
            "forearm_m",
            "hand_m",
            "stroke_date",
            "admission_date",
            "neglect_side",
        ];
        if !blinded {
            header.push("study_group");
        }
        w.write_record(&header)
            .map_err(|e| io(&path, e.to_string()))?;
        for p in &patients {
            let mut row = vec![
                p.pseudonym.clone(),
                p.affected_side.clone(),
                p.upper_arm_m.to_string(),
                p.forearm_m.to_string(),
                p.hand_m.to_string(),
                p.stroke_date.clone().unwrap_or_default(),
                p.admission_date.clone().unwrap_or_default(),
                p.neglect_side.clone().unwrap_or_default(),
            ];
            if !blinded {
                row.push(p.study_group.clone().unwrap_or_default());
            }
            w.write_record(&row).map_err(|e| io(&path, e.to_string()))?;
        }
        w.flush().map_err(|e| io(&path, e.to_string()))?;
        written.push(path);

        let path = dir.join("assessments.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, e.to_string()))?;
        w.write_record([
            "patient",
            "date",
            "fugl_meyer_total",
            "fugl_meyer_shoulder_elbow_coordination",
            "fugl_meyer_wrist_hand",
            "motor_power",
            "mss_shoulder_elbow",
            "mss_wrist_hand",
            "fim_total",
            "fim_motor",
            "vas_pain_mm",
            "vas_acceptance_mm",
            "nine_hole_peg_s",
            "mmse",
        ])
        .map_err(|e| io(&path, e.to_string()))?;
        let opt = |v: Option<String>| v.unwrap_or_default();
        for p in &patients {
            for a in self.assessments(&p.pseudonym)? {
                let s = &a.scales;
                w.write_record([
                    p.pseudonym.clone(),
                    a.date.clone(),
                    opt(s.fugl_meyer.map(|f| f.total.to_string())),
                    opt(s
                        .fugl_meyer
                        .map(|f| f.shoulder_elbow_coordination.to_string())),
                    opt(s.fugl_meyer.map(|f| f.wrist_hand.to_string())),
                    opt(s.motor_power.map(|v| v.to_string())),
                    opt(s.mss.map(|m| m.shoulder_elbow.to_string())),
                    opt(s.mss.map(|m| m.wrist_hand.to_string())),
                    opt(s.fim.map(|f| f.total.to_string())),
                    opt(s.fim.map(|f| f.motor.to_string())),
                    opt(s.vas_pain.map(|v| v.to_string())),
                    opt(s.vas_acceptance.map(|v| v.to_string())),
                    opt(s.nine_hole_peg_s.map(|v| v.to_string())),
                    opt(s.mmse.map(|v| v.to_string())),
                ])
                .map_err(|e| io(&path, e.to_string()))?;
            }
        }
        w.flush().map_err(|e| io(&path, e.to_string()))?;
        written.push(path);

        let path = dir.join("diagnostics.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, e.to_string()))?;
        w.write_record([
            "patient",
            "date",
            "axis",
            "range_of_motion",
            "max_force_positive_n",
            "max_force_negative_n",
        ])
        .map_err(|e| io(&path, e.to_string()))?;
        for p in &patients {
            for d in self.diagnostics(&p.pseudonym)? {
                w.write_record([
                    p.pseudonym.clone(),
                    d.date.clone(),
                    d.axis.clone(),
                    d.range_of_motion.to_string(),
                    d.max_force_positive.to_string(),
                    d.max_force_negative.to_string(),
                ])
                .map_err(|e| io(&path, e.to_string()))?;
            }
        }
        w.flush().map_err(|e| io(&path, e.to_string()))?;
        written.push(path);

        // Sessions, and their indicators in long form (one row per direction and indicator).
        let path = dir.join("sessions.csv");
        let mut w = csv::Writer::from_path(&path).map_err(|e| io(&path, e.to_string()))?;
        let ind_path = dir.join("session_indicators.csv");
        let mut wi = csv::Writer::from_path(&ind_path).map_err(|e| io(&ind_path, e.to_string()))?;
        w.write_record([
            "patient",
            "started",
            "ended",
            "game",
            "status",
            "active_seconds",
            "cycles_done",
            "cycles_planned",
            "prescription",
        ])
        .map_err(|e| io(&path, e.to_string()))?;
        wi.write_record(["patient", "started", "direction", "indicator", "value"])
            .map_err(|e| io(&ind_path, e.to_string()))?;
        for p in &patients {
            for s in self.sessions(&p.pseudonym, None, None)? {
                w.write_record([
                    p.pseudonym.clone(),
                    s.started.clone(),
                    s.ended.clone().unwrap_or_default(),
                    s.game.clone(),
                    format!("{:?}", s.status).to_lowercase(),
                    s.active_seconds.to_string(),
                    s.cycles_done.to_string(),
                    s.cycles_planned.to_string(),
                    s.prescription_id.map(|i| i.to_string()).unwrap_or_default(),
                ])
                .map_err(|e| io(&path, e.to_string()))?;
                let Some(serde_json::Value::Object(directions)) = &s.indicators else {
                    continue;
                };
                for (direction, values) in directions {
                    let serde_json::Value::Object(values) = values else {
                        continue;
                    };
                    for (indicator, v) in values {
                        if let Some(v) = v.as_f64() {
                            wi.write_record([
                                p.pseudonym.as_str(),
                                s.started.as_str(),
                                direction.as_str(),
                                indicator.as_str(),
                                &v.to_string(),
                            ])
                            .map_err(|e| io(&ind_path, e.to_string()))?;
                        }
                    }
                }
            }
        }
        w.flush().map_err(|e| io(&path, e.to_string()))?;
        wi.flush().map_err(|e| io(&ind_path, e.to_string()))?;
        written.push(path);
        written.push(ind_path);
        Ok(written)
    }
}
