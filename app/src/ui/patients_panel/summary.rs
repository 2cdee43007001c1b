//! The patient's page's summary of the record, in the console's language.

use super::*;

/// The patient's record: side, limb lengths, dates, the diagnostics' progress, the assessments.
pub(super) fn summary_ui(
    ui: &mut Ui,
    p: &Patient,
    assessments: &[StoredAssessment],
    progress: &[AxisProgress],
    language: Language,
) {
    let say = |p: Phrase| phrase(language, &p);
    let side = |name: &str| tr(language, &format!("side-{name}"));
    let heading = Phrase::new("patients-heading").words("patient", &p.pseudonym);
    ui.label(RichText::new(say(heading)).strong());
    ui.label(say(Phrase::new("patients-body")
        .words("side", side(&p.affected_side))
        .number("upper", p.upper_arm_m, 2)
        .number("forearm", p.forearm_m, 2)
        .number("hand", p.hand_m, 2)));
    ui.label(match p.neglect() {
        Some(s) => say(Phrase::new("patients-neglected").words("side", side(s.name()))),
        None => tr(language, "patients-no-neglect"),
    });
    let date = |d: &Option<String>| d.as_deref().map_or("–".to_owned(), |d| language.date(d));
    let dates = match &p.study_group {
        Some(g) => Phrase::new("patients-dates-group").words("group", g),
        None => Phrase::new("patients-dates"),
    };
    ui.label(say(dates
        .words("stroke", date(&p.stroke_date))
        .words("admitted", date(&p.admission_date))));
    if !progress.is_empty() {
        ui.label(tr(language, "patients-progress"));
        for (axis, range, push, pull) in progress {
            ui.label(say(Phrase::new("patients-progress-line")
                .words("axis", axis)
                .number("range", range.latest, 3)
                .words("range_change", range.change_text())
                .number("push", push.latest, 1)
                .words("push_change", push.change_text())
                .number("pull", pull.latest, 1)
                .words("pull_change", pull.change_text())));
        }
    }
    if assessments.is_empty() {
        ui.weak(tr(language, "patients-no-assessments"));
    }
    for a in assessments {
        let s = &a.scales;
        let mut parts = Vec::new();
        if let Some(f) = s.fugl_meyer {
            parts.push(format!(
                "Fugl-Meyer {} ({} + {})",
                f.total, f.shoulder_elbow_coordination, f.wrist_hand
            ));
        }
        if let Some(m) = s.motor_power {
            parts.push(format!("Motor Power {m}"));
        }
        if let Some(f) = s.fim {
            parts.push(say(Phrase::new("patients-fim")
                .count("total", f.total)
                .count("motor", f.motor)));
        }
        if let Some(m) = s.mmse {
            parts.push(format!("MMSE {m}"));
        }
        ui.label(format!("{}: {}", language.date(&a.date), parts.join(", ")));
    }
}
