//! The console's device section: which device, its safety state in words, the emergency stop
//! and reset, the link's statistics, and (the embedded simulator) its profile, virtual patient and
//! whether the virtual patient plays.

use super::*;

impl ConsolePanel {
    pub(super) fn device_section(&mut self, ui: &mut Ui, actions: &mut Vec<ConsoleAction>) {
        let d = &self.device;
        let language = self.language;
        let say = |p: Phrase| phrase(language, &p);
        let gone = d.state_age > 0.5;
        let (colour, what) = match (gone, d.state) {
            (true, _) => (
                Color32::from_rgb(200, 40, 40),
                tr(language, "device-no-data"),
            ),
            (false, Some(SafetyState::Armed)) => (
                Color32::from_rgb(40, 140, 60),
                tr(language, "device-running"),
            ),
            (false, Some(SafetyState::Idle)) => (Color32::GRAY, tr(language, "device-idle")),
            (false, Some(_stopped)) => (
                Color32::from_rgb(200, 40, 40),
                say(Phrase::new("device-stopped").words("cause", d.cause.clone())),
            ),
            (false, None) => (Color32::GRAY, tr(language, "device-waiting")),
        };
        let line = Phrase::new(if d.embedded {
            "device-line-simulated"
        } else {
            "device-line"
        });
        ui.label(say(line
            .words("id", d.id.clone())
            .words("profile", d.profile.clone())));
        // The safety state's name is the protocol's (armed, idle, e_stop, …): one word the
        // device's logs and the docs use too.
        let state = d
            .state
            .map_or_else(|| tr(language, "safety-unknown"), |s| s.name().to_owned());
        ui.label(
            RichText::new(say(Phrase::new("device-safety")
                .words("state", state)
                .words("what", what)))
            .color(colour)
            .strong(),
        );
        if let Some(endpoint) = &d.insecure_listen {
            ui.label(
                RichText::new(say(
                    Phrase::new("device-not-secured").words("endpoint", endpoint.clone())
                ))
                .color(Color32::from_rgb(200, 40, 40))
                .strong(),
            );
        }
        ui.small(&d.stats);
        ui.small(&d.haptic);
        if !d.arm.is_empty() {
            ui.small(&d.arm);
        }
        ui.horizontal(|ui| {
            let stop = egui::Button::new(
                RichText::new(tr(language, "device-emergency-stop"))
                    .color(Color32::WHITE)
                    .strong(),
            )
            .fill(Color32::from_rgb(190, 30, 30));
            if ui.add(stop).clicked() {
                actions.push(ConsoleAction::EmergencyStop);
            }
            if ui.button(tr(language, "device-reset")).clicked() {
                actions.push(ConsoleAction::Reset);
            }
        });
        if self.device.embedded {
            self.simulator_section(ui, actions);
        }
    }

    /// The embedded simulator's profile and virtual patient, and whether the patient plays.
    fn simulator_section(&mut self, ui: &mut Ui, actions: &mut Vec<ConsoleAction>) {
        let language = self.language;
        ui.horizontal(|ui| {
            let label = ui.label(tr(language, "simulator-profile")).id;
            egui::ComboBox::from_id_salt("profile")
                .selected_text(&self.profile)
                .show_ui(ui, |ui| {
                    for p in DeviceProfile::available(&default_profile_dir()) {
                        ui.selectable_value(&mut self.profile, p.clone(), p);
                    }
                })
                .response
                .labelled_by(label);
            let label = ui.label(tr(language, "simulator-virtual-patient")).id;
            egui::ComboBox::from_id_salt("patient")
                .selected_text(&self.patient)
                .show_ui(ui, |ui| {
                    for p in PatientPreset::ALL.map(PatientPreset::name) {
                        ui.selectable_value(&mut self.patient, p.to_owned(), p);
                    }
                })
                .response
                .labelled_by(label);
            if ui.button(tr(language, "simulator-apply")).clicked() {
                actions.push(ConsoleAction::RestartDevice {
                    profile: self.profile.clone(),
                    patient: self.patient.clone(),
                });
            }
        });
        let mut auto = self.auto_play;
        if ui
            .checkbox(&mut auto, tr(language, "simulator-plays"))
            .changed()
        {
            self.auto_play = auto;
            actions.push(ConsoleAction::AutoPlay(auto));
        }
    }
}
