//! What the patient and the therapist see: the window ([`window`]: patient view and console in
//! one eframe app), the therapist console ([`console`]) with its patient page
//! ([`patients_panel`]) and therapy program ([`program_panel`]), and the virtual assistant
//! ([`assistant`]) that talks to the patient.
//!
//! May use every other folder of the app except `cli`; nothing but `cli` uses it.

pub mod assistant;
pub mod console;
pub mod frame_profile;
mod json_editor;
pub mod patients_panel;
pub mod program_panel;
pub mod ward_console;
pub mod ward_view;
pub mod window;
