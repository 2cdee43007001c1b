//! The patient's body as the app knows it from the device: their arm reconstructed from each
//! device state ([`arm`], 004 ch. 4) and what is drawn over a game from the device's state (the
//! arm, the force arrow, a wire-driven robot's wires: [`decoration`]). The haptic thread
//! (`live`), the recording's Foxglove channels (`recording`), the window (`ui`) and the replay
//! (`replay`) all draw from here, so each shows the same body.
//!
//! May use nothing else of the app.

pub mod arm;
pub mod decoration;
