//! A session while it runs: the link to the device process ([`device_link`]: spawn or find it,
//! read its profile), the game being played ([`game`]), the haptic thread that steps it against
//! the device's state ([`haptic`]), the exercise's check against the device's limits
//! ([`exercise_limits`]), the station that connects, starts the haptic thread, arms and stops,
//! for the window and headless sessions alike ([`station`]), and a whole session without a window
//! ([`headless`]).
//!
//! May use: `recording` (the haptic thread feeds the recorder) and `patient` (the arm it
//! reconstructs). Never `ui`, `clinic`, `replay`
//! or `render`: the haptic thread knows nothing of screens or records.

pub mod device_link;
pub mod exercise_limits;
pub mod game;
pub mod haptic;
pub mod headless;
pub mod station;
