//! The IO map: how a robot is wired to its data-acquisition unit. Which analog input carries each
//! axis's load cell (and its gain, offset, range, filter), which DIO pair reads its quadrature
//! encoder, which DAC drives its amplifier (volts per newton, the output range and its centre),
//! which digital lines are the limit switches, the presence sensor, the stop button, the
//! therapist's button (`user_button`, optional) and the amplifier's enable. TOML; every value is checked and an error names the field.
//!
//! Units: an axis's force is N (linear) or N·m (rotary) and its position m or rad, as in the
//! device profile; "units" below means whichever the axis uses.

use super::t7;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Errors of an IO map.
#[derive(Debug, thiserror::Error)]
pub enum IoMapError {
    /// The file cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Malformed TOML.
    #[error("{path}: {message}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Cause with line and column.
        message: String,
    },
    /// A value in a map file makes no sense.
    #[error("IO map {path}: {field}: {message}")]
    InvalidInFile {
        /// File.
        path: PathBuf,
        /// The field, as a TOML path.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A value makes no sense.
    #[error("IO map: {field}: {message}")]
    Invalid {
        /// The field, as a TOML path (`axis[0].load_cell.newtons_per_volt`).
        field: String,
        /// What is wrong.
        message: String,
    },
}

pub(super) fn invalid(field: impl Into<String>, message: impl Into<String>) -> IoMapError {
    IoMapError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// A whole IO map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IoMap {
    /// What the map is for (shown in logs).
    #[serde(default)]
    pub description: String,
    /// The DAQ.
    pub daq: DaqSettings,
    /// One entry per axis of the device profile, in its order.
    pub axis: Vec<AxisWiring>,
    /// The amplifier's enable output.
    pub enable: DigitalLine,
    /// The presence sensor, if wired (a digital line, true when the limb is there).
    #[serde(default)]
    pub presence: Option<DigitalLine>,
    /// The device-side stop button, if wired (true when pressed).
    #[serde(default)]
    pub stop_button: Option<DigitalLine>,
    /// The therapist's button (marks via points while teaching), if wired (true when pressed).
    #[serde(default)]
    pub user_button: Option<DigitalLine>,
    /// When and how the map was calibrated (`rehab-device calibrate` writes it).
    #[serde(default)]
    pub calibration: Option<CalibrationRecord>,
    /// Surface EMG on the T7's analog inputs, acquired in stream mode on the stream port (every
    /// channel names its `ain`), if fitted.
    #[serde(default)]
    pub emg: Option<crate::emg::EmgMontage>,
    /// An accelerometer on the patient's upper arm (004 §4.3.2), if fitted.
    #[serde(default)]
    pub accelerometer: Option<ArmAccelerometer>,
}

/// The DAQ itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaqSettings {
    /// The DAQ's model; only `labjack-t7` (its register map) is supported.
    pub model: String,
    /// Timeout of one Modbus request, s (a request that takes longer is a fault).
    pub request_timeout: f64,
    /// Modbus unit id (the T7 answers on 1; 0xff addresses a TCP device directly).
    #[serde(default = "default_unit")]
    pub unit_id: u8,
    /// The T7's own hardware watchdog, s (whole seconds: the T7's `WATCHDOG_TIMEOUT_S_DEFAULT`
    /// takes no fraction): when no command-response request reaches the T7 for this long (the
    /// host died, the process was killed, the cable was pulled), the T7 itself sets every DAC in
    /// use to its centre voltage and the enable line off. The driver configures it at start.
    /// 1 to 60; default 1 (the shortest the T7 can do).
    #[serde(default = "default_watchdog_timeout")]
    pub watchdog_timeout: u32,
    /// How a tick talks to the DAQ. Default `feedback`.
    #[serde(default)]
    pub requests: DaqRequests,
    /// The T7's stream port (EMG), TCP; default the Modbus port + 200 (702 beside 502, as on a
    /// T7).
    #[serde(default)]
    pub stream_port: Option<u16>,
    /// With `requests = "feedback"`: the write of tick n and the reads for tick n+1 in one
    /// request, so a tick is one round trip; the readings the loop then works from were taken
    /// one period before (a one-tick sensing delay). Off: a tick is two round trips (its reads,
    /// then its write) with fresh readings. Default off.
    #[serde(default)]
    pub pipelined: bool,
}

/// How a tick's reads and writes travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DaqRequests {
    /// LabJack's Modbus Feedback (function 76): every register a tick reads in one request and
    /// every register it writes in another (one request for both when `pipelined`).
    #[default]
    Feedback,
    /// The standard Modbus functions (read and write holding registers): three reads and one or
    /// two writes a tick, for DAQs without Modbus Feedback.
    Registers,
}

fn default_watchdog_timeout() -> u32 {
    1
}

/// The T7's stream limit, samples per second over every channel (T-series datasheet 3.2).
const T7_MAX_STREAM_SAMPLES: f64 = 100_000.0;
/// The T7's last analog input on its screw terminals (AIN0–AIN13; more through a multiplexer).
const T7_WIRED_AIN: u16 = 13;

/// Longest hardware watchdog timeout an IO map may set, s.
pub const MAX_WATCHDOG_TIMEOUT_S: u32 = 60;

fn default_unit() -> u8 {
    1
}

/// One axis's sensors and actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisWiring {
    /// The axis's name (must match the profile's).
    pub name: String,
    /// The load cell.
    pub load_cell: LoadCell,
    /// The quadrature encoder.
    pub encoder: Encoder,
    /// The motor amplifier's analog command.
    pub amplifier: Amplifier,
    /// Limit switches at the ends of travel.
    pub limits: LimitSwitches,
}

/// A load cell (through its amplifier) on an analog input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCell {
    /// Analog input (`AIN#`).
    pub ain: u16,
    /// Gain: force per volt, N/V (or N·m/V). Nonzero; its sign sets the direction.
    pub newtons_per_volt: f64,
    /// The voltage at zero force, V.
    pub offset_volts: f64,
    /// The sensor's valid output range, V: a reading outside it is a fault (a broken wire, a
    /// saturated amplifier).
    pub min_volts: f64,
    /// Upper end of the valid range, V.
    pub max_volts: f64,
    /// First-order low-pass cutoff applied to the force, Hz (0: none).
    #[serde(default)]
    pub filter_hz: f64,
}

/// A quadrature encoder on a DIO pair (A on `dio`, B on `dio + 1`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encoder {
    /// The A line (0, 2, 6 or 18 on a T7).
    pub dio: u8,
    /// Travel per count, m or rad (its sign sets the direction).
    pub units_per_count: f64,
    /// Position at count 0, m or rad (calibration sets it from the lower limit switch).
    pub zero_position: f64,
}

/// A motor amplifier commanded by an analog output: `volts = centre + force · volts_per_newton`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Amplifier {
    /// Analog output (`DAC#`, 0 or 1).
    pub dac: u16,
    /// Command per unit of force, V/N (or V/(N·m)). Nonzero; its sign sets the direction.
    pub volts_per_newton: f64,
    /// The command for zero force, V (the constant the amplifier's input is referenced to).
    pub centre_volts: f64,
    /// Lowest command, V.
    pub min_volts: f64,
    /// Highest command, V.
    pub max_volts: f64,
}

/// The two limit switches of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSwitches {
    /// At the lower end of travel.
    pub min: DigitalLine,
    /// At the upper end of travel.
    pub max: DigitalLine,
}

/// A digital line and the level that means "on".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitalLine {
    /// The line (`DIO#`, 0–22 on a T7).
    pub dio: u8,
    /// Whether high means on (false: active low, e.g. a normally closed switch to ground).
    pub active_high: bool,
}

impl DigitalLine {
    /// Whether the line is on in a `DIO_STATE` value.
    pub fn is_on(&self, state: u32) -> bool {
        let high = state >> self.dio & 1 == 1;
        high == self.active_high
    }

    /// `state` with the line set on or off.
    pub fn set(&self, state: u32, on: bool) -> u32 {
        let high = on == self.active_high;
        if high {
            state | 1 << self.dio
        } else {
            state & !(1 << self.dio)
        }
    }
}

pub use super::arm_sensors::{ArmAccelerometer, CalibrationRecord};

impl IoMap {
    /// Reads and validates a map.
    pub fn from_file(path: &Path) -> Result<Self, IoMapError> {
        let text = std::fs::read_to_string(path).map_err(|source| IoMapError::Io {
            path: path.to_owned(),
            source,
        })?;
        let map: IoMap = toml::from_str(&text).map_err(|e| IoMapError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        map.validate().map_err(|e| match e {
            IoMapError::Invalid { field, message } => IoMapError::InvalidInFile {
                path: path.to_owned(),
                field,
                message,
            },
            other => other,
        })?;
        Ok(map)
    }

    /// Writes the map (after validating it: a map whose values make no sense is refused).
    pub fn write(&self, path: &Path) -> Result<(), IoMapError> {
        self.validate()?;
        let text = toml::to_string_pretty(self).map_err(|e| IoMapError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        let header =
            "# IO map of a robot wired to a LabJack T7 (docs: README, \"Running a real robot\").\n";
        std::fs::write(path, format!("{header}{text}")).map_err(|source| IoMapError::Io {
            path: path.to_owned(),
            source,
        })
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<(), IoMapError> {
        if self.daq.model != "labjack-t7" {
            return Err(invalid(
                "daq.model",
                format!(
                    "{:?} is not supported (expected \"labjack-t7\")",
                    self.daq.model
                ),
            ));
        }
        let t = self.daq.request_timeout;
        if !(t.is_finite() && t > 0.0 && t <= 1.0) {
            return Err(invalid(
                "daq.request_timeout",
                format!("{t} s: expected more than 0 and at most 1 s"),
            ));
        }
        if !(1..=MAX_WATCHDOG_TIMEOUT_S).contains(&self.daq.watchdog_timeout) {
            return Err(invalid(
                "daq.watchdog_timeout",
                format!(
                    "{} s: expected whole seconds from 1 to {MAX_WATCHDOG_TIMEOUT_S} (the T7's watchdog \
                     switches the amplifier off when the host stops talking; it cannot be off)",
                    self.daq.watchdog_timeout
                ),
            ));
        }
        if self.axis.is_empty() {
            return Err(invalid("axis", "no axes"));
        }
        let mut lines: Vec<(u8, String)> = Vec::new();
        let mut claim = |dio: u8, field: String| -> Result<(), IoMapError> {
            if dio >= t7::DIO_COUNT {
                return Err(invalid(
                    &field,
                    format!("DIO{dio} does not exist (a T7 has DIO0–DIO22)"),
                ));
            }
            if let Some((_, other)) = lines.iter().find(|(d, _)| *d == dio) {
                return Err(invalid(
                    &field,
                    format!("DIO{dio} is already used by {other}"),
                ));
            }
            lines.push((dio, field));
            Ok(())
        };
        let mut dacs = Vec::new();
        let mut ains = Vec::new();
        for (i, a) in self.axis.iter().enumerate() {
            let f = |s: &str| format!("axis[{i}].{s}");
            let lc = &a.load_cell;
            if lc.ain > t7::AIN_MAX_INDEX {
                return Err(invalid(
                    f("load_cell.ain"),
                    format!("AIN{} does not exist", lc.ain),
                ));
            }
            if ains.contains(&lc.ain) {
                return Err(invalid(
                    f("load_cell.ain"),
                    format!("AIN{} is used twice", lc.ain),
                ));
            }
            ains.push(lc.ain);
            if !(lc.newtons_per_volt.is_finite() && lc.newtons_per_volt != 0.0) {
                return Err(invalid(
                    f("load_cell.newtons_per_volt"),
                    format!(
                        "{}: the scale must be a nonzero number",
                        lc.newtons_per_volt
                    ),
                ));
            }
            if !(lc.min_volts.is_finite()
                && lc.max_volts.is_finite()
                && lc.min_volts < lc.max_volts)
            {
                // Name the bound that is wrong: a non-finite one, else the maximum (an inverted
                // range is read as a maximum below the minimum).
                let field = if lc.min_volts.is_finite() {
                    "load_cell.max_volts"
                } else {
                    "load_cell.min_volts"
                };
                return Err(invalid(
                    f(field),
                    format!(
                        "the range {} to {} V is empty or inverted",
                        lc.min_volts, lc.max_volts
                    ),
                ));
            }
            if !(lc.offset_volts > lc.min_volts && lc.offset_volts < lc.max_volts) {
                return Err(invalid(
                    f("load_cell.offset_volts"),
                    format!(
                        "{} V is outside the range {} to {} V",
                        lc.offset_volts, lc.min_volts, lc.max_volts
                    ),
                ));
            }
            if !(lc.filter_hz.is_finite() && lc.filter_hz >= 0.0) {
                return Err(invalid(f("load_cell.filter_hz"), "must be ≥ 0 Hz"));
            }
            let e = &a.encoder;
            if !t7::QUADRATURE_A_LINES.contains(&e.dio) {
                return Err(invalid(
                    f("encoder.dio"),
                    format!(
                        "DIO{} cannot take a quadrature pair on a T7 (A on DIO0, 2, 6 or 18)",
                        e.dio
                    ),
                ));
            }
            claim(e.dio, f("encoder.dio"))?;
            claim(e.dio + 1, f("encoder.dio (its B line)"))?;
            if !(e.units_per_count.is_finite() && e.units_per_count != 0.0) {
                return Err(invalid(
                    f("encoder.units_per_count"),
                    format!("{}: must be a nonzero number", e.units_per_count),
                ));
            }
            if !e.zero_position.is_finite() {
                return Err(invalid(f("encoder.zero_position"), "must be finite"));
            }
            let amp = &a.amplifier;
            if amp.dac >= t7::DAC_COUNT {
                return Err(invalid(
                    f("amplifier.dac"),
                    format!("DAC{} does not exist (a T7 has DAC0 and DAC1)", amp.dac),
                ));
            }
            if dacs.contains(&amp.dac) {
                return Err(invalid(
                    f("amplifier.dac"),
                    format!("DAC{} is used twice", amp.dac),
                ));
            }
            dacs.push(amp.dac);
            if !(amp.volts_per_newton.is_finite() && amp.volts_per_newton != 0.0) {
                return Err(invalid(
                    f("amplifier.volts_per_newton"),
                    format!("{}: must be a nonzero number", amp.volts_per_newton),
                ));
            }
            // The T7's DACs span 0 to 5 V.
            if !(amp.min_volts >= 0.0 && amp.max_volts <= 5.0 && amp.min_volts < amp.max_volts) {
                let field = if amp.min_volts >= 0.0 && amp.min_volts < 5.0 {
                    "amplifier.max_volts"
                } else {
                    "amplifier.min_volts"
                };
                return Err(invalid(
                    f(field),
                    format!(
                        "the range {} to {} V must be increasing and within the T7 DAC's 0–5 V",
                        amp.min_volts, amp.max_volts
                    ),
                ));
            }
            if !(amp.centre_volts > amp.min_volts && amp.centre_volts < amp.max_volts) {
                return Err(invalid(
                    f("amplifier.centre_volts"),
                    format!(
                        "{} V is outside the range {} to {} V",
                        amp.centre_volts, amp.min_volts, amp.max_volts
                    ),
                ));
            }
            claim(a.limits.min.dio, f("limits.min.dio"))?;
            claim(a.limits.max.dio, f("limits.max.dio"))?;
        }
        claim(self.enable.dio, "enable.dio".into())?;
        if let Some(p) = &self.presence {
            claim(p.dio, "presence.dio".into())?;
        }
        if let Some(b) = &self.stop_button {
            claim(b.dio, "stop_button.dio".into())?;
        }
        if let Some(b) = &self.user_button {
            claim(b.dio, "user_button.dio".into())?;
        }
        if let Some(c) = &self.calibration {
            if !(c.known_force.is_finite() && c.known_force > 0.0) {
                return Err(invalid(
                    "calibration.known_force",
                    format!("{} N must be positive", c.known_force),
                ));
            }
            if let Some((i, t)) = c
                .travel
                .iter()
                .enumerate()
                .find(|(_, t)| !(t.is_finite() && **t > 0.0))
            {
                return Err(invalid(
                    format!("calibration.travel[{i}]"),
                    format!("{t}: the limit switches are inverted or coincide"),
                ));
            }
        }
        self.validate_emg()?;
        Ok(())
    }

    /// The EMG channels: a valid montage whose every channel has an analog input of its own,
    /// one a T7 has, and not a load cell's; at most the T7's 100 kS/s in all.
    fn validate_emg(&self) -> Result<(), IoMapError> {
        if let Some(a) = &self.accelerometer {
            let mut taken: Vec<u16> = self.axis.iter().map(|x| x.load_cell.ain).collect();
            taken.extend(
                self.emg
                    .iter()
                    .flat_map(|m| m.channel.iter().filter_map(|c| c.ain.map(u16::from))),
            );
            a.validate(&taken)?;
        }
        let Some(m) = &self.emg else {
            return Ok(());
        };
        m.validate("emg").map_err(|e| match e {
            crate::emg::EmgError::Invalid { field, message } => invalid(field, message),
            other => invalid("emg", other.to_string()),
        })?;
        if m.rate_hz * m.channel.len() as f64 > T7_MAX_STREAM_SAMPLES {
            return Err(invalid(
                "emg.rate_hz",
                format!(
                    "{} Hz × {} channels is over the T7's {T7_MAX_STREAM_SAMPLES} samples/s",
                    m.rate_hz,
                    m.channel.len()
                ),
            ));
        }
        for (i, c) in m.channel.iter().enumerate() {
            let field = format!("emg.channel[{i}].ain");
            let Some(ain) = c.ain else {
                return Err(invalid(field, "a T7's EMG channel needs its analog input"));
            };
            if u16::from(ain) > T7_WIRED_AIN {
                return Err(invalid(
                    field,
                    format!("AIN{ain}: a T7 has AIN0–AIN{T7_WIRED_AIN} on its terminals"),
                ));
            }
            if let Some(k) = self
                .axis
                .iter()
                .position(|a| a.load_cell.ain == u16::from(ain))
            {
                return Err(invalid(field, format!("AIN{ain} is axis[{k}]'s load cell")));
            }
        }
        Ok(())
    }

    /// The T7's stream port for a DAQ whose Modbus port is `modbus_port`.
    pub fn stream_port(&self, modbus_port: u16) -> u16 {
        self.daq
            .stream_port
            .unwrap_or_else(|| modbus_port.wrapping_add(t7::STREAM_PORT_OFFSET))
    }

    /// Checks the map against a device profile: one wiring per axis, same names.
    pub fn check_profile(&self, profile: &crate::profile::DeviceProfile) -> Result<(), IoMapError> {
        if let Some(m) = &self.emg {
            m.check_axes(profile.dof(), "emg").map_err(|e| match e {
                crate::emg::EmgError::Invalid { field, message } => invalid(field, message),
                other => invalid("emg", other.to_string()),
            })?;
        }
        if self.axis.len() != profile.dof() {
            return Err(invalid(
                "axis",
                format!(
                    "{} axes wired, but the profile {:?} has {}",
                    self.axis.len(),
                    profile.name,
                    profile.dof()
                ),
            ));
        }
        for (i, (w, a)) in self.axis.iter().zip(&profile.axes).enumerate() {
            if w.name != a.name {
                return Err(invalid(
                    format!("axis[{i}].name"),
                    format!("{:?}, but the profile's axis {i} is {:?}", w.name, a.name),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
#[path = "io_map_tests.rs"]
mod tests;
