//! The device side of the system: everything that owns a rehabilitation robot, real or simulated.
//!
//! # What belongs here
//! - Simulated robots ([`sim`]): the plants that stand in for hardware, integrated on a fixed step,
//!   and the virtual patient that moves them.
//! - The driver interface every robot implements (the simulator and the DAQ driver), the
//!   fixed-rate control loop with its statistics, the safety layer, the zenoh protocol and node,
//!   and the device process's command line.
//! - The Foxglove live view ([`foxglove_live`]): Foxglove's WebSocket server, fed by the device's
//!   publisher (`rehab-device --foxglove-live`) or the app's recorder.
//!
//! # What does not
//! Control laws (they are pure functions in `rehab-physics`), games and rendering.

pub mod cli;
pub mod client;
pub mod control_loop;
pub mod daq;
pub mod driver;
pub mod emg;
pub mod foxglove_live;
pub mod network;
pub mod patient;
pub mod profile;
pub mod protocol;
pub mod runner;
pub mod sim;
pub mod stats;
pub mod thread_priority;
pub mod timekeeping;
pub mod ward;
pub mod zenoh_config;
