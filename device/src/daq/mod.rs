//! Real hardware: a robot wired to a data-acquisition unit (a LabJack T7) read over Modbus TCP.
//!
//! - [`t7`]: the T7 registers used, as LabJack's register map names them;
//! - [`io_map`]: the wiring (which input is which sensor, gains, ranges), TOML;
//! - [`modbus`]: the driver, a [`crate::driver::Device`] like the simulator;
//! - [`emulator`]: a Modbus TCP server that behaves like a T7 wired to a simulated robot, for
//!   hardware-in-the-loop tests, with fault injection;
//! - [`calibration`]: the guided calibration that writes the IO map.

mod arm_sensors;
pub mod calibration;
pub mod emulator;
pub mod io_map;
pub mod modbus;
pub mod stream;
pub mod t7;
