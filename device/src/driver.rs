//! The one interface every robot implements, simulated or real: the control loop reads sensors
//! and writes actuators through it and knows nothing else about the hardware.

use crate::emg::{EmgMontage, EmgSource};
use crate::profile::{DeviceProfile, MAX_DOF};

/// What the sensors read at one tick, in the profile's units per axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorReading {
    /// Encoder positions, m or rad (quantised).
    pub position: [f64; MAX_DOF],
    /// Force sensor: the person's force on the handle, N or N·m.
    pub force: [f64; MAX_DOF],
    /// Presence/attachment sensor (true when the device has none).
    pub limb_present: bool,
    /// The device-side emergency-stop input (a hand-held button, a frame switch).
    pub stop_button: bool,
    /// A limit switch at an end of travel is on (real devices; the simulator's hard stops are
    /// guarded by the soft boundary instead).
    pub limit_switch: bool,
    /// The therapist's button on the device (not a safety input): marks a via point while
    /// teaching. Published on the `input` key when it changes.
    pub user_button: bool,
    /// The upper arm's radial acceleration from an accelerometer strapped to it (along the arm
    /// towards the shoulder; +g with the arm hanging still), m/s², where one is fitted.
    pub upper_arm_acceleration: Option<f64>,
}

/// A simulated patient's true arm at one tick (a real device has none to give).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmTruth {
    /// The joint angles, rad (`rehab_physics::human_arm::JOINT_NAMES`).
    pub joints: [f64; 7],
    /// The swivel angle, rad (004 eq. 4.7).
    pub swivel: f64,
}

/// What the loop commands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorCommand {
    /// Motor force or torque per axis, N or N·m (the driver saturates at its actuator limit).
    pub force: [f64; MAX_DOF],
    /// Whether the power stage is enabled. When false the driver applies no active force.
    pub enabled: bool,
}

/// Errors a driver reports.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriverError {
    /// No answer from the hardware within the tick (a dropout).
    #[error("no sensor data this tick (dropout)")]
    Dropout,
    /// The hardware reported an error.
    #[error("driver error: {0}")]
    Hardware(String),
    /// A request to the hardware timed out (a fault: the link is no longer trusted).
    #[error("request timed out: {0}")]
    Timeout(String),
    /// The connection to the hardware is gone; the driver reconnects only when re-armed.
    #[error("connection lost: {0}")]
    ConnectionLost(String),
    /// A sensor read a value outside its valid range (a broken wire, a saturated amplifier).
    #[error("sensor out of range: {0}")]
    OutOfRange(String),
}

/// A rehabilitation robot as the control loop sees it.
pub trait Device: Send {
    /// The robot's profile.
    fn profile(&self) -> &DeviceProfile;
    /// Reads the sensors for this tick.
    fn read(&mut self) -> Result<SensorReading, DriverError>;
    /// Writes the actuators; the command holds until the next write (one control period).
    fn write(&mut self, command: &ActuatorCommand) -> Result<(), DriverError>;
    /// How old a reading is when [`Device::read`] returns it, s: 0 for a device read at the tick;
    /// one period for a DAQ whose reads travel with the previous tick's write (pipelined). The
    /// control loop compensates it (`ControlLoop::set_sensing_delay`).
    fn sensing_delay(&self) -> f64 {
        0.0
    }
    /// The EMG montage the device acquires, if any (published by the device's node before the
    /// loop starts, so a client knows it from the start).
    fn emg_montage(&self) -> Option<&EmgMontage> {
        None
    }
    /// Starts the EMG acquisition, with its scan 0 at the loop's time now (called once, just
    /// before the loop's first tick); the blocks' source, if the device has EMG. An error (a DAQ
    /// whose stream does not start) is the caller's to refuse the start with.
    fn start_emg(&mut self) -> Result<Option<EmgSource>, DriverError> {
        Ok(None)
    }
    /// Gives a simulated device's virtual patient a target; real devices return false.
    fn set_patient_target(
        &mut self,
        _target: &[f64; MAX_DOF],
        _movement_time: Option<f64>,
    ) -> bool {
        false
    }
    /// A simulated device's patient's true arm after the last read; real devices have none.
    fn arm_truth(&self) -> Option<ArmTruth> {
        None
    }
    /// Injects a fault into a simulated device; real devices return false.
    fn inject_fault(&mut self, _fault: SimFault) -> bool {
        false
    }
    /// Re-establishes the link to the hardware after a fault; called only when a fault whose cause
    /// is the link ([`Device::link_fault`]) is reset by an explicit command (never on its own).
    /// Simulated devices have nothing to do.
    fn reconnect(&mut self) -> Result<(), DriverError> {
        Ok(())
    }
    /// Whether the link to the hardware is down (a reset then reconnects). Simulated devices: never.
    fn link_fault(&self) -> bool {
        false
    }
    /// Switches the actuators off for good: zero command (the amplifier's centre) and the power
    /// stage disabled, on a fresh connection if the old one is gone. Called on every way out of
    /// the control loop (its end, an error, a signal, a panic); Ok only when the hardware
    /// confirmed it.
    fn safe_off(&mut self) -> Result<(), DriverError> {
        self.write(&ActuatorCommand::default())
    }
}

/// A sensor fault to inject (for tests and demonstrations of the safety layer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimFault {
    /// The encoder of an axis reads NaN.
    NanPosition {
        /// Axis index.
        axis: usize,
    },
    /// The encoder of an axis stops counting.
    StuckEncoder {
        /// Axis index.
        axis: usize,
    },
    /// Reads fail (the hardware stops answering).
    Dropout,
    /// One reading of an axis jumps by `jump` (m or rad).
    Spike {
        /// Axis index.
        axis: usize,
        /// Size of the jump.
        jump: f64,
    },
    /// The handle breaks away from the limb.
    Detach,
    /// The device-side stop button is pressed.
    StopButton,
    /// The therapist's button is pressed (`true`) or released.
    UserButton(bool),
}
