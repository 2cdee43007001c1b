//! Guided calibration of a robot behind its DAQ (`rehab-device calibrate`): per axis,
//!
//! 1. **zero** the load cell with the handle free (the mean voltage over half a second is the
//!    offset);
//! 2. **scale** it with a known weight or force along the axis's positive direction
//!    (`newtons_per_volt = known force / (voltage − offset)`);
//! 3. **move** slowly, with a small force, to the upper and then the lower limit switch: which
//!    switch a positive command reaches gives the **amplifier's sign**; the counts at the two
//!    switches give the **encoder's direction and scale** (the profile's travel between the hard
//!    stops over the counts between the switches) and its zero (the lower switch is at the
//!    profile's lower end); then back to the profile's home position, power off.
//!
//! Safety: the amplifier is powered only inside a move or a hold, each a loop that talks to the
//! DAQ every millisecond; before every question to the operator it is switched off (DACs at
//! centre, enable off), since the T7's watchdog would do it after its timeout anyway. A move or
//! hold stops at once, switched off, when the stop button is pressed, when the presence sensor
//! changes (something was put on or taken off the robot while it moved), or when the operator
//! interrupts (Ctrl-C: [`Operator::interrupted`]).
//!
//! The results are written into the IO map with the date; a map whose values make no sense (a
//! zero scale, no counts between the switches, inverted limits) is refused, naming the value.
//! The amplifier's gain is not measured (it needs a force sensor in series with the motor): only
//! its sign.

use super::io_map::{CalibrationRecord, IoMap};
use super::modbus::{ModbusDaq, RawReading};
use crate::driver::{ActuatorCommand, Device as _, DriverError};
use crate::profile::MAX_DOF;

/// Errors of a calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The DAQ failed.
    #[error("the DAQ: {0}")]
    Daq(#[from] DriverError),
    /// A step found something that makes no sense.
    #[error("{axis} axis, {step}: {message}")]
    Step {
        /// The axis.
        axis: String,
        /// The step.
        step: &'static str,
        /// What went wrong.
        message: String,
    },
    /// The operator stopped.
    #[error("stopped by the operator")]
    Aborted,
    /// A safety input stopped a move (the robot was switched off).
    #[error("{axis} axis: stopped by {input}; the robot was switched off")]
    Stopped {
        /// The axis moving.
        axis: String,
        /// Which input: the stop button, the presence sensor, an interrupt.
        input: &'static str,
    },
    /// The resulting map is refused.
    #[error(transparent)]
    Map(#[from] super::io_map::IoMapError),
}

/// The person at the robot: each step waits for them.
pub trait Operator {
    /// Shows the instruction and waits until the operator confirms (false: abort).
    fn confirm(&mut self, instruction: &str) -> bool;
    /// Whether the operator interrupted (Ctrl-C): a move or hold in progress stops at once.
    fn interrupted(&self) -> bool {
        false
    }
}

/// The safety inputs of one powered move or hold: the stop button, a change of the presence
/// sensor since the move's first read, an interrupt. Each read goes through [`Self::check`].
struct SafetyWatch {
    /// The presence sensor's state at the first read (`Some(None)`: no sensor wired).
    presence_at_start: Option<Option<bool>>,
}

impl SafetyWatch {
    fn new() -> Self {
        Self {
            presence_at_start: None,
        }
    }

    /// Switches the robot off and stops the move when a safety input says so.
    fn check(
        &mut self,
        daq: &mut ModbusDaq,
        map: &IoMap,
        i: usize,
        dio_state: u32,
        operator: &dyn Operator,
    ) -> Result<(), CalibrationError> {
        let at_start = *self
            .presence_at_start
            .get_or_insert(map.presence.map(|p| p.is_on(dio_state)));
        let input = if map.stop_button.is_some_and(|b| b.is_on(dio_state)) {
            Some("the stop button")
        } else if let (Some(p), Some(start)) = (map.presence, at_start)
            && p.is_on(dio_state) != start
        {
            Some("the presence sensor")
        } else if operator.interrupted() {
            Some("an interrupt (Ctrl-C)")
        } else {
            None
        };
        match input {
            Some(input) => {
                daq.switch_off()?;
                Err(CalibrationError::Stopped {
                    axis: map.axis[i].name.clone(),
                    input,
                })
            }
            None => Ok(()),
        }
    }
}

/// Asks the operator with the robot switched off.
fn ask(
    daq: &mut ModbusDaq,
    operator: &mut dyn Operator,
    instruction: &str,
) -> Result<bool, CalibrationError> {
    daq.switch_off()?;
    Ok(operator.confirm(instruction) && !operator.interrupted())
}

/// Options of the calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// The known weight or force used to scale the load cells, N (or N·m for a rotary axis).
    pub known_force: f64,
    /// Speed of the moves to the limit switches, m/s or rad/s.
    pub speed: f64,
    /// Force of the moves, as a fraction of the axis's actuator limit (kept small).
    pub force_fraction: f64,
    /// Longest a move to a switch may take, s.
    pub move_timeout: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            known_force: 20.0,
            speed: 0.05,
            force_fraction: 0.1,
            move_timeout: 30.0,
        }
    }
}

const PERIOD: f64 = 1e-3;

/// Mean of the raw readings over `seconds` at the control period.
fn average(daq: &mut ModbusDaq, seconds: f64) -> Result<RawReading, DriverError> {
    let clock = crate::timekeeping::MonotonicClock::new();
    let n = (seconds / PERIOD).round().max(1.0) as usize;
    let mut sum = [0.0; MAX_DOF];
    let mut last = RawReading::default();
    let mut next = clock.now();
    for _ in 0..n {
        next += PERIOD;
        clock.wait_until(next, 0.0);
        last = daq.read_raw()?;
        for (s, v) in sum.iter_mut().zip(last.volts) {
            *s += v;
        }
    }
    last.volts = sum.map(|s| s / n as f64);
    Ok(last)
}

/// Where a move ended.
struct MoveEnd {
    counts: i32,
    /// Which switch stopped it: true for the upper (`max`) one.
    upper: bool,
}

/// Drives axis `i` with `direction` × a small force, holding the speed near `options.speed`, until
/// a limit switch of the axis closes.
fn move_to_switch(
    daq: &mut ModbusDaq,
    map: &IoMap,
    i: usize,
    direction: f64,
    options: &CalibrationOptions,
    operator: &dyn Operator,
) -> Result<MoveEnd, CalibrationError> {
    let axis = &map.axis[i];
    let limit = daq.profile().axes[i].max_actuator_force;
    let scale = axis.encoder.units_per_count.abs();
    let clock = crate::timekeeping::MonotonicClock::new();
    let mut next = clock.now();
    let mut last_counts: Option<i32> = None;
    let mut speed = 0.0;
    // A switch closed at the start (the one the last move ended on) counts once it has opened.
    let mut armed: Option<(bool, bool)> = None;
    let step_err = |message: String| CalibrationError::Step {
        axis: axis.name.clone(),
        step: "the move to the limit switches",
        message,
    };
    let mut watch = SafetyWatch::new();
    loop {
        next += PERIOD;
        clock.wait_until(next, 0.0);
        let raw = daq.read_raw()?;
        watch.check(daq, map, i, raw.dio_state, operator)?;
        let (lower, upper) = (
            axis.limits.min.is_on(raw.dio_state),
            axis.limits.max.is_on(raw.dio_state),
        );
        let (armed_lower, armed_upper) = armed.get_or_insert((!lower, !upper));
        *armed_lower |= !lower;
        *armed_upper |= !upper;
        let (lower, upper) = (lower && *armed_lower, upper && *armed_upper);
        if lower || upper {
            daq.write(&ActuatorCommand::default())?;
            return Ok(MoveEnd {
                counts: raw.counts[i],
                upper,
            });
        }
        let counts = raw.counts[i];
        if let Some(c) = last_counts {
            // The speed from the nominal counts per unit (only its size is trusted yet).
            let v = f64::from(counts - c).abs() * scale / PERIOD;
            speed = 0.9 * speed + 0.1 * v;
        }
        last_counts = Some(counts);
        if clock.now() > options.move_timeout {
            daq.write(&ActuatorCommand::default())?;
            return Err(step_err(format!(
                "no limit switch closed within {} s (is the axis blocked, or the amplifier off?)",
                options.move_timeout
            )));
        }
        if speed > 3.0 * options.speed {
            daq.write(&ActuatorCommand::default())?;
            return Err(step_err(format!(
                "moving at {speed:.2} units/s, three times the {} asked: stopped",
                options.speed
            )));
        }
        // Push while slower than asked, coast while faster: slow and force-limited.
        let mut force = [0.0; MAX_DOF];
        if speed < options.speed {
            force[i] = direction * options.force_fraction * limit;
        }
        daq.write(&ActuatorCommand {
            force,
            enabled: true,
        })?;
    }
}

/// Holds axis `i` at `target` (m or rad) with a soft PD for `seconds` using the calibrated
/// encoder of `map` (`sign`: the amplifier's sign in the driver's command space); returns the mean
/// load-cell voltage over the last `average` seconds (0 if none).
#[allow(clippy::too_many_arguments)]
fn hold(
    daq: &mut ModbusDaq,
    map: &IoMap,
    i: usize,
    sign: f64,
    target: f64,
    seconds: f64,
    average: Option<f64>,
    operator: &dyn Operator,
) -> Result<f64, CalibrationError> {
    // Soft enough for the quantised velocity at 1 kHz; stiff enough to hold a known weight
    // within a few millimetres.
    const STIFFNESS: f64 = 2000.0;
    const DAMPING: f64 = 60.0;
    let limit = daq.profile().axes[i].max_actuator_force;
    let e = map.axis[i].encoder;
    let clock = crate::timekeeping::MonotonicClock::new();
    let mut next = clock.now();
    let mut last: Option<f64> = None;
    let mut velocity = 0.0;
    let (mut sum, mut n) = (0.0, 0_u32);
    let mut watch = SafetyWatch::new();
    while clock.now() < seconds {
        next += PERIOD;
        clock.wait_until(next, 0.0);
        let raw = daq.read_raw()?;
        watch.check(daq, map, i, raw.dio_state, operator)?;
        let x = e.zero_position + f64::from(raw.counts[i]) * e.units_per_count;
        if let Some(p) = last {
            velocity = 0.8 * velocity + 0.2 * (x - p) / PERIOD;
        }
        last = Some(x);
        let mut force = [0.0; MAX_DOF];
        force[i] = sign * (STIFFNESS * (target - x) - DAMPING * velocity).clamp(-limit, limit);
        daq.write(&ActuatorCommand {
            force,
            enabled: true,
        })?;
        if average.is_some_and(|a| clock.now() > seconds - a) {
            sum += raw.volts[i];
            n += 1;
        }
    }
    Ok(if n > 0 { sum / f64::from(n) } else { 0.0 })
}

/// Runs the calibration on `daq` (connected with the map to calibrate) and returns the calibrated
/// map (validated; not yet written). `date` is written into it (RFC 3339).
pub fn calibrate(
    daq: &mut ModbusDaq,
    operator: &mut dyn Operator,
    options: &CalibrationOptions,
    date: &str,
) -> Result<IoMap, CalibrationError> {
    if !(options.known_force.is_finite() && options.known_force > 0.0) {
        return Err(CalibrationError::Step {
            axis: "every".into(),
            step: "options",
            message: format!("--known-force {} N must be positive", options.known_force),
        });
    }
    let mut map = daq.map().clone();
    let profile = daq.profile().clone();
    let mut notes = Vec::new();
    let mut travel = Vec::new();
    daq.write(&ActuatorCommand::default())?;
    for i in 0..map.axis.len() {
        let name = map.axis[i].name.clone();
        let step = |step: &'static str, message: String| CalibrationError::Step {
            axis: name.clone(),
            step,
            message,
        };
        if !ask(
            daq,
            operator,
            &format!("{name} axis: let go of the handle; nothing may touch it. Ready?"),
        )? {
            return Err(CalibrationError::Aborted);
        }
        let offset = average(daq, 0.5)?.volts[i];
        if !ask(
            daq,
            operator,
            &format!(
                "{name} axis: clear the robot's travel; it will move slowly to both ends. Ready?"
            ),
        )? {
            return Err(CalibrationError::Aborted);
        }
        let first = move_to_switch(daq, &map, i, 1.0, options, operator)?;
        let second = move_to_switch(daq, &map, i, -1.0, options, operator)?;
        if first.upper == second.upper {
            return Err(step(
                "the move to the limit switches",
                "the same switch closed at both ends: are the limit switches wired to the right lines?".into(),
            ));
        }
        // A positive command should reach the upper switch.
        if !first.upper {
            map.axis[i].amplifier.volts_per_newton = -map.axis[i].amplifier.volts_per_newton;
            notes.push(format!(
                "{name}: the amplifier's sign was inverted (volts_per_newton negated)"
            ));
        }
        let (upper, lower) = if first.upper {
            (first.counts, second.counts)
        } else {
            (second.counts, first.counts)
        };
        if upper == lower {
            return Err(step(
                "the encoder",
                "no counts between the limit switches: is the encoder wired to its DIO pair?"
                    .into(),
            ));
        }
        let a = &profile.axes[i];
        let span = a.max_position - a.min_position;
        let upc = span / f64::from(upper - lower);
        map.axis[i].encoder.units_per_count = upc;
        map.axis[i].encoder.zero_position = a.min_position - f64::from(lower) * upc;
        travel.push(span);
        notes.push(format!(
            "{name}: {} counts between the limit switches",
            (upper - lower).abs()
        ));
        // The load cell's scale: back to the home position and held there (the encoder and the
        // amplifier's sign are known now), while the operator applies the known force. The
        // robot is off while the operator reads the instruction; after Enter it brings the
        // handle home and holds it there for 4 s, averaging the last second.
        let sign = if first.upper { 1.0 } else { -1.0 };
        hold(daq, &map, i, sign, a.home, 3.0, None, operator)?;
        if !ask(
            daq,
            operator,
            &format!(
                "{name} axis: after Enter the robot holds its home position for 4 s. Apply {} N along +{name} to the handle (hang the weight, or push with a force gauge) and keep it there until it lets go. Ready?",
                options.known_force
            ),
        )? {
            return Err(CalibrationError::Aborted);
        }
        let loaded = hold(daq, &map, i, sign, a.home, 4.0, Some(1.0), operator)?;
        daq.switch_off()?;
        if !ask(
            daq,
            operator,
            &format!("{name} axis: remove the weight. Ready?"),
        )? {
            return Err(CalibrationError::Aborted);
        }
        let dv = loaded - offset;
        if dv.abs() < 0.01 {
            return Err(step(
                "scaling the load cell",
                format!(
                    "AIN{} changed by only {:.4} V under {} N: is the load cell wired and powered?",
                    map.axis[i].load_cell.ain, dv, options.known_force
                ),
            ));
        }
        map.axis[i].load_cell.offset_volts = offset;
        map.axis[i].load_cell.newtons_per_volt = options.known_force / dv;
    }
    map.calibration = Some(CalibrationRecord {
        date: date.to_owned(),
        known_force: options.known_force,
        travel,
        notes,
    });
    map.validate()?;
    Ok(map)
}
