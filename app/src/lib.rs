//! The application patients and therapists use.
//!
//! # What belongs here
//! The eframe/egui/wgpu app: the bedside patient view, the therapist console, the haptic thread
//! that steps games against the device over zenoh, the 3D scene renderer, recording to MCAP,
//! headless replay rendering, the therapist's records and reports, and the `rehab` command line.
//!
//! # What does not
//! Control laws (`rehab-physics`), hardware and the control loop (`rehab-device`), game rules and
//! metrics (`rehab-games`).
//!
//! # Rooms
//! Each folder says in its module comment what lives there and what it may use;
//! `scripts/check_structure.py` holds the same map and fails CI on an import against it.
//!
//! | folder | job | may use |
//! |---|---|---|
//! | [`patient`] | the patient's arm reconstructed from the device, what is drawn over a game | — |
//! | [`recording`] | MCAP writer and reader, the Foxglove channels and their live server | `patient` |
//! | [`render`] | the wgpu scene renderer | — |
//! | [`audio`] | the patient's sound cues, synthesised and played (or silent) | — |
//! | [`live`] | device link, game, haptic thread, headless session | `recording`, `patient` |
//! | [`analysis`] | movement indicators of a CSV or a recording | `recording` |
//! | [`replay`] | frames and bit-for-bit verification of a recording | `live`, `recording`, `render`, `patient` |
//! | [`clinic`] | records (SQLite) and reports | `analysis`, `recording` |
//! | [`ward`] | the therapist's ward: every station's card, fed through the ward's router | — |
//! | [`ui`] | window, console, panels, assistant, ward view | all but `cli` |
//! | [`cli`] | one file per `rehab` subcommand | all |

pub mod analysis;
pub mod audio;
pub mod cli;
pub mod clinic;
pub mod live;
pub mod patient;
pub mod recording;
pub mod render;
pub mod replay;
pub mod ui;
pub mod ward;
