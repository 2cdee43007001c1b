//! The DAQ driver: a robot wired to a LabJack T7 (its [`IoMap`]), read and commanded over
//! Modbus TCP at the control rate, behind the same [`Device`] interface as the simulator.
//!
//! Per tick, with `daq.requests = "feedback"` (the default): LabJack's Modbus Feedback
//! ([`feedback`], function 76) carries every register the tick reads (the analog inputs in use as
//! one block of `AIN#`, the encoders' `DIO#_EF_READ_A` counts as one block, `DIO_STATE`: limit
//! switches, presence, stop button) in one request, and every register it writes (the `DAC#`
//! commands; `DIO_STATE` only when the enable output changes) in another: two round trips, over a
//! plain TCP socket with no allocation. With `daq.pipelined` the write of tick n and the reads for
//! tick n+1 travel in one request: one round trip a tick, and the loop works from readings one
//! period old. With `daq.requests = "registers"` (DAQs without Modbus Feedback) the standard
//! functions take four round trips a tick (three reads and the write) through tokio-modbus's
//! synchronous client, which allocates a small vector per read. The T7 is configured and
//! switched off through that client in every mode (not per tick).
//!
//! Switching off: every DAC in use to its centre voltage and the enable line off
//! ([`ModbusDaq::switch_off`]) on every way out of the control loop (the runner calls
//! [`Device::safe_off`]), when the driver is dropped, and on the first disabled command after the
//! link failed — on a fresh connection when the old one is gone. The T7's own hardware watchdog,
//! configured at [`ModbusDaq::connect`], does the same when no request reaches it for
//! `daq.watchdog_timeout` whole seconds (the process was killed, the host died, the cable was
//! pulled).
//!
//! Faults (the control loop turns each into a latched safety fault): a lost connection
//! ([`DriverError::ConnectionLost`]), a request slower than `daq.request_timeout`
//! ([`DriverError::Timeout`]; the connection is dropped too, since a late answer would be taken
//! for the next one), an analog input outside its valid range ([`DriverError::OutOfRange`]), a
//! limit switch ([`SensorReading::limit_switch`]). After a fault the driver sends nothing until
//! [`Device::reconnect`] (an explicit reset of the fault).
//!
mod address;
mod emg;
pub mod feedback;
mod feedback_tick;
mod round_trip;
mod watchdog;

pub use round_trip::{ROUND_TRIP_WARM_UP, RoundTrip};

use super::io_map::{DaqRequests, IoMap};
use super::t7;
use crate::driver::{ActuatorCommand, Device, DriverError, SensorReading};
use crate::profile::{DeviceProfile, MAX_DOF};
use feedback::{FeedbackError, FeedbackLink, Frame};
use feedback_tick::read_frames;
use std::net::SocketAddr;
use std::time::Duration;
use tokio_modbus::client::sync::{self, Context, Reader as _, Writer as _};

pub use address::{DaqError, parse_address};

/// A robot behind a LabJack T7 on Modbus TCP.
pub struct ModbusDaq {
    profile: DeviceProfile,
    map: IoMap,
    addr: SocketAddr,
    ctx: Option<Context>,
    /// First `AIN#` register and count of registers read each tick.
    ain_block: (u16, u16),
    /// First `DIO#_EF_READ_A` register and count.
    ef_block: (u16, u16),
    /// Low-pass state of each axis's force, N.
    filtered: [f64; MAX_DOF],
    /// Low-pass coefficient per axis (0: no filter).
    alpha: [f64; MAX_DOF],
    /// `DIO_STATE` as last written (enable line), and whether it was written at all.
    outputs: Option<u32>,
    /// Why the link is down, if it is.
    down: Option<String>,
    /// The last switch-off was confirmed by the T7 and nothing enabled the amplifier since.
    switched_off: bool,
    /// A switch-off was tried since the link went down (tried once per failure, not per tick).
    off_tried: bool,
    /// The driver's clock, and when it last wrote to the T7, s: after a silence long enough for
    /// the T7's watchdog to have acted, the enable line is written again even if unchanged.
    clock: crate::timekeeping::MonotonicClock,
    last_write: f64,
    /// The ticks' Modbus Feedback connection (`requests = "feedback"`), beside `ctx`.
    feedback: Option<FeedbackLink>,
    /// Words the last feedback exchange read.
    rx: [u16; feedback::MAX_PACKET_BYTES],
    /// Pipelined: the readings that came back with the last write, for the next tick's read.
    pending: Option<RawReading>,
    /// The map's EMG in stream mode, if any (`emg.rs`).
    emg: Option<emg::DaqEmg>,
    /// The control period, s (a pipelined reading is this old).
    period: f64,
}

/// How long a switch-off on a fresh connection may take to connect and be answered, s: longer
/// than a tick's request timeout, since a slow link is often why it is needed.
const SWITCH_OFF_TIMEOUT: Duration = Duration::from_millis(1000);

impl std::fmt::Debug for ModbusDaq {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModbusDaq")
            .field("addr", &self.addr)
            .field("profile", &self.profile.name)
            .field("connected", &self.ctx.is_some())
            .finish()
    }
}

fn block(addresses: impl Iterator<Item = u16>) -> (u16, u16) {
    let a: Vec<u16> = addresses.collect();
    let lo = a.iter().copied().min().unwrap_or(0);
    let hi = a.iter().copied().max().unwrap_or(0);
    (lo, hi - lo + 2)
}

impl ModbusDaq {
    /// Connects to the DAQ at `addr`, checks the map against the profile, and configures the
    /// DAQ: the quadrature counters, the enable line as an output (off), the DACs at their
    /// centre. `dt` is the control period (for the force filter), s.
    pub fn connect(
        addr: SocketAddr,
        profile: DeviceProfile,
        map: IoMap,
        dt: f64,
    ) -> Result<Self, DaqError> {
        map.validate()?;
        map.check_profile(&profile)?;
        let ain_block = block(
            map.axis
                .iter()
                .map(|a| t7::ain(a.load_cell.ain))
                .chain(map.accelerometer.iter().map(|a| t7::ain(a.ain))),
        );
        let ef_block = block(map.axis.iter().map(|a| t7::ef_read_a(a.encoder.dio)));
        let feedback_fits = FeedbackLink::requests_for(&read_frames(ain_block, ef_block)).is_ok();
        if ain_block.1 > t7::MAX_READ_REGISTERS
            || ef_block.1 > t7::MAX_READ_REGISTERS
            || (map.daq.requests == DaqRequests::Feedback && !feedback_fits)
        {
            return Err(DaqError::Configure {
                addr,
                message: "the analog inputs (or encoders) in use are too far apart for one read"
                    .into(),
            });
        }
        let emg = emg::DaqEmg::of(&map, addr);
        let mut daq = Self {
            emg,
            period: dt,
            profile,
            map,
            addr,
            ctx: None,
            ain_block,
            ef_block,
            filtered: [0.0; MAX_DOF],
            alpha: [0.0; MAX_DOF],
            outputs: None,
            down: None,
            switched_off: false,
            off_tried: false,
            clock: crate::timekeeping::MonotonicClock::new(),
            last_write: 0.0,
            feedback: None,
            rx: [0; feedback::MAX_PACKET_BYTES],
            pending: None,
        };
        daq.set_period(dt);
        daq.open().map_err(|e| match e {
            DriverError::ConnectionLost(message) | DriverError::Timeout(message) => {
                DaqError::Connect { addr, message }
            }
            other => DaqError::Configure {
                addr,
                message: other.to_string(),
            },
        })?;
        Ok(daq)
    }

    /// Sets the control period the force filter runs at, s (when the loop runs slower than
    /// planned, the filter keeps the map's cutoff).
    pub fn set_period(&mut self, dt: f64) {
        self.period = dt;
        for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
            self.alpha[i] = if a.load_cell.filter_hz > 0.0 {
                (-std::f64::consts::TAU * a.load_cell.filter_hz * dt).exp()
            } else {
                0.0
            };
        }
    }

    /// The IO map in use.
    pub fn map(&self) -> &IoMap {
        &self.map
    }

    fn timeout(&self) -> Duration {
        Duration::from_secs_f64(self.map.daq.request_timeout)
    }

    /// A new Modbus TCP connection whose requests time out after `timeout`.
    fn connect_context(&self, timeout: Duration) -> Result<Context, DriverError> {
        let slave = tokio_modbus::Slave(self.map.daq.unit_id);
        let mut ctx = sync::tcp::connect_slave_with_timeout(self.addr, slave, Some(timeout))
            .map_err(|e| DriverError::ConnectionLost(format!("{}: {e}", self.addr)))?;
        ctx.set_timeout(timeout);
        Ok(ctx)
    }

    /// Opens the connection and configures the DAQ.
    fn open(&mut self) -> Result<(), DriverError> {
        self.ctx = None;
        // Connecting (and configuring) may take longer than one request.
        self.ctx = Some(self.connect_context(self.timeout().max(Duration::from_secs(2)))?);
        // The amplifier off first, before anything else is configured.
        self.write_off()?;
        // Quadrature counters: disable, choose the feature, enable (DIO-EF must be off while
        // configured).
        for a in self.map.axis.clone() {
            let dio = a.encoder.dio;
            self.write_words(t7::ef_enable(dio), &t7::u32_words(0))?;
            self.write_words(t7::ef_index(dio), &t7::u32_words(t7::EF_INDEX_QUADRATURE))?;
            self.write_words(t7::ef_enable(dio), &t7::u32_words(1))?;
        }
        // The enable line is an output, off.
        let dir = self.read_u32(t7::DIO_DIRECTION)?;
        self.write_words(
            t7::DIO_DIRECTION,
            &t7::u32_words(dir | 1 << self.map.enable.dio),
        )?;
        self.write_off()?;
        self.configure_watchdog()?;
        self.configure_stream()?;
        let timeout = self.timeout();
        if let Some(c) = self.ctx.as_mut() {
            c.set_timeout(timeout);
        }
        self.pending = None;
        self.feedback = None;
        if self.map.daq.requests == DaqRequests::Feedback {
            let link = FeedbackLink::connect(
                self.addr,
                self.map.daq.unit_id,
                self.timeout().max(Duration::from_secs(2)),
            )
            .and_then(|mut l| l.set_timeout(timeout).map(|()| l))
            .map_err(|e| DriverError::ConnectionLost(format!("{}: {e}", self.addr)))?;
            self.feedback = Some(link);
        }
        self.down = None;
        self.off_tried = false;
        Ok(())
    }

    /// Every DAC in use to its centre voltage and the enable line off, on the open connection.
    fn write_off(&mut self) -> Result<(), DriverError> {
        // A disabled command is zero force: each DAC at its centre.
        self.write_dacs(&ActuatorCommand::default())?;
        let outputs = self.map.enable.set(0, false);
        self.write_words(t7::DIO_STATE, &t7::u32_words(outputs))?;
        self.outputs = Some(outputs);
        Ok(())
    }

    /// Switches the robot off: every DAC in use to its centre and the enable line off, on the
    /// open connection, or on a fresh one (up to [`SWITCH_OFF_TIMEOUT`]) when it is gone or fails.
    /// Ok only when the T7 confirmed both writes. A fresh connection is closed again afterwards
    /// (the driver reconnects for control only on an explicit reset).
    pub fn switch_off(&mut self) -> Result<(), DriverError> {
        if self.ctx.is_some() && self.write_off().is_ok() {
            self.switched_off = true;
            return Ok(());
        }
        let down = self.down.clone();
        self.ctx = Some(self.connect_context(SWITCH_OFF_TIMEOUT)?);
        let result = self.write_off();
        self.ctx = None;
        self.down = down.or_else(|| Some("closed after switching off".into()));
        self.switched_off = result.is_ok();
        result
    }

    /// Writes each wired DAC's voltage for `command` (the centre when disabled), saturated at the
    /// actuator's limit and the amplifier's range.
    fn write_dacs(&mut self, command: &ActuatorCommand) -> Result<(), DriverError> {
        let (words, used) = self.dac_words(command);
        match dac_span(&words, used) {
            Some((addr, span)) => self.write_words(addr, span),
            None => Ok(()),
        }
    }

    /// Each DAC's words for `command` (DAC0's two, then DAC1's) and which DACs are wired.
    fn dac_words(&self, command: &ActuatorCommand) -> ([u16; 4], [bool; 2]) {
        let mut words = [0_u16; 4];
        let mut used = [false; 2];
        for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
            let amp = &a.amplifier;
            let limit = self
                .profile
                .axes
                .get(i)
                .map_or(0.0, |x| x.max_actuator_force);
            let force = if command.enabled && command.force[i].is_finite() {
                command.force[i].clamp(-limit, limit)
            } else {
                0.0
            };
            let volts = (amp.centre_volts + force * amp.volts_per_newton)
                .clamp(amp.min_volts, amp.max_volts);
            let k = usize::from(amp.dac);
            if let (Some(slot), Some(u)) = (words.get_mut(2 * k..2 * k + 2), used.get_mut(k)) {
                slot.copy_from_slice(&t7::f32_words(volts as f32));
                *u = true;
            }
        }
        (words, used)
    }

    fn lost(&mut self, what: &str, e: tokio_modbus::Error) -> DriverError {
        self.ctx = None;
        let timed_out = matches!(&e, tokio_modbus::Error::Transport(io) if io.kind() == std::io::ErrorKind::TimedOut);
        let message = format!("{what} at {}: {e}", self.addr);
        self.down = Some(message.clone());
        if timed_out {
            DriverError::Timeout(message)
        } else {
            DriverError::ConnectionLost(message)
        }
    }

    fn ctx(&mut self) -> Result<&mut Context, DriverError> {
        match self.ctx.as_mut() {
            Some(c) => Ok(c),
            None => Err(DriverError::ConnectionLost(
                self.down.clone().unwrap_or_else(|| "not connected".into()),
            )),
        }
    }

    fn read_words(&mut self, addr: u16, count: u16) -> Result<Vec<u16>, DriverError> {
        match self.ctx()?.read_holding_registers(addr, count) {
            Ok(Ok(words)) if words.len() == usize::from(count) => Ok(words),
            Ok(Ok(words)) => Err(DriverError::Hardware(format!(
                "reading {count} registers at {addr}: {} came back",
                words.len()
            ))),
            Ok(Err(exception)) => Err(DriverError::Hardware(format!(
                "reading {count} registers at {addr}: Modbus exception {exception}"
            ))),
            Err(e) => Err(self.lost(&format!("reading register {addr}"), e)),
        }
    }

    fn write_words(&mut self, addr: u16, words: &[u16]) -> Result<(), DriverError> {
        match self.ctx()?.write_multiple_registers(addr, words) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(exception)) => Err(DriverError::Hardware(format!(
                "writing register {addr}: Modbus exception {exception}"
            ))),
            Err(e) => Err(self.lost(&format!("writing register {addr}"), e)),
        }
    }

    fn read_u32(&mut self, addr: u16) -> Result<u32, DriverError> {
        let w = self.read_words(addr, 2)?;
        match w.as_slice() {
            [h, l] => Ok(t7::words_u32(*h, *l)),
            _ => Err(DriverError::Hardware(format!("short read at {addr}"))),
        }
    }
}

/// The DAQ's readings before any scaling: what calibration works from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RawReading {
    /// Each axis's load-cell voltage, V.
    pub volts: [f64; MAX_DOF],
    /// Each axis's quadrature count.
    pub counts: [i32; MAX_DOF],
    /// `DIO_STATE`.
    pub dio_state: u32,
    /// The upper-arm accelerometer's voltage, V, where one is wired.
    pub accelerometer_volts: Option<f64>,
}

impl ModbusDaq {
    /// Reads the load-cell voltages, the encoder counts and the digital lines, unscaled and
    /// unchecked.
    pub fn read_raw(&mut self) -> Result<RawReading, DriverError> {
        if self.map.daq.requests == DaqRequests::Feedback {
            if let Some(raw) = self.pending.take() {
                return Ok(raw);
            }
            let frames = read_frames(self.ain_block, self.ef_block);
            self.feedback_exchange(&frames)?;
            return self.decode_feedback();
        }
        let ain = self.read_words(self.ain_block.0, self.ain_block.1)?;
        let ef = self.read_words(self.ef_block.0, self.ef_block.1)?;
        let dio_state = self.read_u32(t7::DIO_STATE)?;
        self.decode_raw(&ain, &ef, dio_state)
    }

    /// The readings from the `AIN#` block's words, the encoders' block's and `DIO_STATE`.
    fn decode_raw(
        &self,
        ain: &[u16],
        ef: &[u16],
        dio_state: u32,
    ) -> Result<RawReading, DriverError> {
        let mut raw = RawReading {
            dio_state,
            ..RawReading::default()
        };
        for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
            let off = usize::from(t7::ain(a.load_cell.ain) - self.ain_block.0);
            let (h, l) = word_pair(ain, off)
                .ok_or_else(|| DriverError::Hardware(format!("AIN{} missing", a.load_cell.ain)))?;
            raw.volts[i] = f64::from(t7::words_f32(h, l));
            let off = usize::from(t7::ef_read_a(a.encoder.dio) - self.ef_block.0);
            let (h, l) = word_pair(ef, off).ok_or_else(|| {
                DriverError::Hardware(format!("DIO{}_EF_READ_A missing", a.encoder.dio))
            })?;
            raw.counts[i] = t7::words_u32(h, l) as i32;
        }
        if let Some(a) = &self.map.accelerometer {
            let off = usize::from(t7::ain(a.ain) - self.ain_block.0);
            raw.accelerometer_volts =
                word_pair(ain, off).map(|(h, l)| f64::from(t7::words_f32(h, l)));
        }
        Ok(raw)
    }
}

/// The registers a tick writes for the DACs in use, from [`ModbusDaq::dac_words`]: both DACs in
/// one write when both are wired, the one in use otherwise (`None`: no DAC wired).
fn dac_span(words: &[u16; 4], used: [bool; 2]) -> Option<(u16, &[u16])> {
    match used {
        [true, true] => Some((t7::dac(0), &words[..])),
        [true, false] => Some((t7::dac(0), &words[..2])),
        [false, true] => Some((t7::dac(1), &words[2..])),
        [false, false] => None,
    }
}

fn word_pair(words: &[u16], offset: usize) -> Option<(u16, u16)> {
    Some((*words.get(offset)?, *words.get(offset + 1)?))
}

impl Device for ModbusDaq {
    fn profile(&self) -> &DeviceProfile {
        &self.profile
    }

    fn read(&mut self) -> Result<SensorReading, DriverError> {
        let raw = self.read_raw()?;
        let dio = raw.dio_state;
        let mut reading = SensorReading {
            limb_present: self.map.presence.is_none_or(|p| p.is_on(dio)),
            stop_button: self.map.stop_button.is_some_and(|b| b.is_on(dio)),
            user_button: self.map.user_button.is_some_and(|b| b.is_on(dio)),
            upper_arm_acceleration: self
                .map
                .accelerometer
                .zip(raw.accelerometer_volts)
                .and_then(|(a, v)| a.acceleration(v)),
            ..SensorReading::default()
        };
        for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
            let lc = &a.load_cell;
            let volts = raw.volts[i];
            if !(volts >= lc.min_volts && volts <= lc.max_volts) {
                return Err(DriverError::OutOfRange(format!(
                    "AIN{} ({} load cell) reads {volts:.3} V, outside its {}–{} V",
                    lc.ain, a.name, lc.min_volts, lc.max_volts
                )));
            }
            let force = (volts - lc.offset_volts) * lc.newtons_per_volt;
            self.filtered[i] = self.alpha[i] * self.filtered[i] + (1.0 - self.alpha[i]) * force;
            reading.force[i] = self.filtered[i];
            reading.position[i] =
                a.encoder.zero_position + f64::from(raw.counts[i]) * a.encoder.units_per_count;
            if a.limits.min.is_on(dio) || a.limits.max.is_on(dio) {
                reading.limit_switch = true;
            }
        }
        Ok(reading)
    }

    fn write(&mut self, command: &ActuatorCommand) -> Result<(), DriverError> {
        if self.ctx.is_none() {
            // The link failed: the first command after it (the loop's fault: disabled) switches
            // the robot off on a fresh connection, once; the outcome is logged (a transition, not
            // a tick).
            if !command.enabled && !self.off_tried {
                self.off_tried = true;
                let result = self.switch_off();
                match &result {
                    Ok(()) => tracing::warn!(
                        addr = %self.addr,
                        "the DAQ link failed: switched off on a fresh connection (DACs at centre, enable off)"
                    ),
                    Err(e) => tracing::error!(
                        addr = %self.addr,
                        error = %e,
                        timeout_s = self.map.daq.watchdog_timeout,
                        "the DAQ link failed and switching off on a fresh connection failed too: \
                         the T7's hardware watchdog switches off after its timeout"
                    ),
                }
                return result;
            }
            return Err(DriverError::ConnectionLost(
                self.down.clone().unwrap_or_else(|| "not connected".into()),
            ));
        }
        if command.enabled {
            self.switched_off = false;
        }
        // Silent for half the watchdog's timeout: it may have switched the enable line off.
        let now = self.clock.now();
        if now - self.last_write > 0.5 * f64::from(self.map.daq.watchdog_timeout) {
            self.outputs = None;
        }
        self.last_write = now;
        let outputs = self.map.enable.set(0, command.enabled);
        if self.map.daq.requests == DaqRequests::Feedback {
            return self.write_feedback(command, outputs);
        }
        self.write_dacs(command)?;
        if self.outputs != Some(outputs) {
            self.write_words(t7::DIO_STATE, &t7::u32_words(outputs))?;
            self.outputs = Some(outputs);
        }
        Ok(())
    }

    fn safe_off(&mut self) -> Result<(), DriverError> {
        self.switch_off()
    }

    fn sensing_delay(&self) -> f64 {
        if self.map.daq.requests == DaqRequests::Feedback && self.map.daq.pipelined {
            self.period
        } else {
            0.0
        }
    }

    fn emg_montage(&self) -> Option<&crate::emg::EmgMontage> {
        self.emg.as_ref().map(|e| &e.montage)
    }

    fn start_emg(&mut self) -> Result<Option<crate::emg::EmgSource>, DriverError> {
        self.start_stream()
    }

    fn reconnect(&mut self) -> Result<(), DriverError> {
        tracing::info!(addr = %self.addr, "reconnecting to the DAQ");
        self.open()
    }

    fn link_fault(&self) -> bool {
        self.ctx.is_none()
    }
}

impl Drop for ModbusDaq {
    /// A driver dropped with the amplifier possibly on (an early return, a panic unwinding)
    /// switches it off first.
    fn drop(&mut self) {
        self.stop_stream();
        if !self.switched_off {
            match self.switch_off() {
                Ok(()) => tracing::info!(addr = %self.addr, "DAQ driver dropped: switched off"),
                Err(e) => tracing::error!(
                    addr = %self.addr,
                    error = %e,
                    "DAQ driver dropped: switching off failed (the T7's watchdog will)"
                ),
            }
        }
    }
}
