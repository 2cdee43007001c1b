//! A hardware-in-the-loop emulator: a Modbus TCP server that behaves like a LabJack T7 wired to a
//! simulated robot as an [`IoMap`] says. It answers the T7's registers; a plant thread at the
//! profile's rate integrates the simulated robot (with its virtual patient) from the commanded DAC
//! voltage and the enable line, and writes back the load-cell voltage (the patient's force through
//! the map's gain and offset), the quadrature count (position through the counts per unit) and the
//! digital inputs (limit switches at the ends of travel, presence, stop button).
//!
//! The map given to the emulator is the *true* wiring (what calibration should find); the driver
//! may be given another. Faults can be injected: drop every connection (and refuse new ones until
//! cleared), delay every answer, freeze a register, spike a register to a value for 100 ms.
//!
//! It implements the T7's hardware watchdog as the datasheet describes it: once
//! `WATCHDOG_ENABLE_DEFAULT` is 1 and `WATCHDOG_TIMEOUT_S_DEFAULT` whole seconds pass without a
//! request, the DACs whose `WATCHDOG_DAC#_ENABLE_DEFAULT` is 1 take their default voltage and, with
//! `WATCHDOG_DIO_ENABLE_DEFAULT`, every line not inhibited takes its default state and direction;
//! the next request re-arms it.

mod server;
mod stream;

use super::io_map::IoMap;
use super::t7;
use crate::driver::{ActuatorCommand, Device as _};
use crate::patient::VirtualPatient;
use crate::profile::{DeviceProfile, MAX_DOF};
use crate::sim::SimulatedRobot;
use std::collections::HashMap;
use std::future::Future;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;
use tokio_modbus::{ExceptionCode, Request, Response, SlaveRequest};

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EmulatorFault {
    /// Close every connection and refuse new ones until [`EmulatorFault::Clear`].
    DropConnections,
    /// Answer every request this late, s.
    Delay(f64),
    /// Stop updating the register at this address (and the one after it: a 32-bit value).
    Freeze(u16),
    /// Make the 32-bit register at this address read this FLOAT32 value (or, for a UINT32
    /// register, its bits) for 100 ms.
    Spike(u16, f32),
    /// A constant force on the handle per axis, N (a calibration weight, a hand pushing).
    FixtureForce([f64; MAX_DOF]),
    /// Hold a digital input line at a level (true: high), whatever the plant says: a stuck or
    /// tripped switch.
    DigitalLevel(u8, bool),
    /// Clear every fault.
    Clear,
}

/// Errors starting the emulator.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorError {
    /// The IO map is invalid or does not fit the profile.
    #[error(transparent)]
    Map(#[from] super::io_map::IoMapError),
    /// The simulated robot cannot be built from the profile.
    #[error("the simulated robot: {0}")]
    Plant(String),
    /// Listening or starting a thread failed.
    #[error("the emulator: {0}")]
    Io(#[from] std::io::Error),
}

/// How often the emulated muscles hand scans to the stream thread, s.
const STREAM_HANDOVER_S: f64 = 0.005;
/// How long a spike lasts, s.
const SPIKE_DURATION: f64 = 0.1;
/// Distance from a hard stop at which its limit switch closes, m or rad.
const LIMIT_SWITCH_MARGIN: f64 = 0.5e-3;

#[derive(Debug, Default)]
struct Registers {
    words: HashMap<u16, u16>,
    /// `DIO_STATE` as the client wrote it (outputs).
    dio_outputs: u32,
    /// The digital inputs as the plant drives them.
    dio_inputs: u32,
    frozen: Vec<u16>,
    spike: Option<(u16, [u16; 2], f64)>,
    /// Input lines held at a level: (line, high).
    forced: Vec<(u8, bool)>,
}

impl Registers {
    fn read(&self, addr: u16) -> u16 {
        if let Some((a, w, _)) = self.spike {
            if addr == a {
                return w[0];
            }
            if addr == a.wrapping_add(1) {
                return w[1];
            }
        }
        if addr == t7::DIO_STATE || addr == t7::DIO_STATE + 1 {
            let dir = self.word_u32(t7::DIO_DIRECTION);
            let state = (self.dio_outputs & dir) | (self.dio_inputs & !dir);
            let [h, l] = t7::u32_words(state);
            return if addr == t7::DIO_STATE { h } else { l };
        }
        self.word(addr)
    }

    fn word(&self, addr: u16) -> u16 {
        self.words.get(&addr).copied().unwrap_or(0)
    }

    /// The 32-bit register at `addr` as stored (most significant word first).
    fn word_u32(&self, addr: u16) -> u32 {
        t7::words_u32(self.word(addr), self.word(addr.wrapping_add(1)))
    }

    fn write(&mut self, addr: u16, words: &[u16]) {
        for (i, w) in words.iter().enumerate() {
            self.words.insert(addr.wrapping_add(i as u16), *w);
        }
        if addr == t7::DIO_STATE && words.len() >= 2 {
            self.dio_outputs = t7::words_u32(words[0], words[1]);
        }
    }

    /// A plant update of a 32-bit register (unless it is frozen).
    fn update(&mut self, addr: u16, words: [u16; 2]) {
        if !self.frozen.contains(&addr) {
            self.words.insert(addr, words[0]);
            self.words.insert(addr + 1, words[1]);
        }
    }
}

#[derive(Debug)]
struct Shared {
    registers: Mutex<Registers>,
    delay_ns: AtomicU64,
    dropped: AtomicBool,
    stop: AtomicBool,
    requests: AtomicU64,
    /// Of them, Modbus Feedback requests.
    feedback_requests: AtomicU64,
    patient_target: Mutex<Option<([f64; MAX_DOF], Option<f64>)>>,
    fixture: Mutex<[f64; MAX_DOF]>,
    /// The emulator's clock, and the time of the last request on it, ns.
    clock: crate::timekeeping::MonotonicClock,
    last_request_ns: AtomicU64,
    /// Watchdog timeouts so far, and whether the current silence already tripped it.
    watchdog_trips: AtomicU64,
    watchdog_tripped: AtomicBool,
}

impl Shared {
    /// The T7's watchdog: acts once per silence longer than its timeout.
    fn check_watchdog(&self) {
        let mut r = lock(&self.registers);
        let timeout = r.word_u32(t7::WATCHDOG_TIMEOUT_S_DEFAULT);
        if r.word_u32(t7::WATCHDOG_ENABLE_DEFAULT) != 1 || timeout == 0 {
            return;
        }
        let now = self.clock.now();
        let last = self.last_request_ns.load(Ordering::Acquire) as f64 * 1e-9;
        if now - last < f64::from(timeout) {
            self.watchdog_tripped.store(false, Ordering::Release);
            return;
        }
        if self.watchdog_tripped.swap(true, Ordering::AcqRel) {
            return;
        }
        if r.word_u32(t7::WATCHDOG_DIO_ENABLE_DEFAULT) == 1 {
            let inhibit = r.word_u32(t7::WATCHDOG_DIO_INHIBIT_DEFAULT);
            let state = r.word_u32(t7::WATCHDOG_DIO_STATE_DEFAULT);
            let direction = r.word_u32(t7::WATCHDOG_DIO_DIRECTION_DEFAULT);
            r.dio_outputs = (r.dio_outputs & inhibit) | (state & !inhibit);
            let current = r.word_u32(t7::DIO_DIRECTION);
            let new = (current & inhibit) | (direction & !inhibit);
            r.write(t7::DIO_DIRECTION, &t7::u32_words(new));
        }
        for dac in 0..t7::DAC_COUNT {
            if r.word_u32(t7::watchdog_dac_enable(dac)) == 1 {
                let a = t7::watchdog_dac(dac);
                let words = [r.word(a), r.word(a + 1)];
                r.write(t7::dac(dac), &words);
            }
        }
        self.watchdog_trips.fetch_add(1, Ordering::Relaxed);
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The longest backlog the plant thread integrates at once after a late wake-up, s.
const MAX_CATCH_UP: f64 = 0.003;

/// The running emulator: the Modbus server thread and the plant thread.
#[derive(Debug)]
pub struct DaqEmulator {
    shared: Arc<Shared>,
    addr: SocketAddr,
    stream_addr: Option<SocketAddr>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

/// What the emulator runs.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// The simulated robot.
    pub profile: DeviceProfile,
    /// The true wiring.
    pub map: IoMap,
    /// The virtual patient on the handle, if any.
    pub patient: Option<crate::patient::PatientParams>,
    /// Seed of the sensor noise and the patient.
    pub seed: u64,
    /// Where to listen (port 0: any free port).
    pub listen: SocketAddr,
}

impl DaqEmulator {
    /// Starts the server and the plant.
    pub fn start(config: EmulatorConfig) -> Result<Self, EmulatorError> {
        config.map.validate()?;
        config.map.check_profile(&config.profile)?;
        let dt = 1.0 / config.profile.rate_hz;
        let mut robot = SimulatedRobot::new(config.profile.clone(), dt, config.seed)
            .map_err(|e| EmulatorError::Plant(e.to_string()))?;
        if let Some(p) = config.patient {
            robot = robot.with_patient(VirtualPatient::new(p, &config.profile, config.seed));
        }
        // The EMG the patient's muscles make, for the T7's stream (from the emulator's start).
        let mut emg = None;
        if let Some(mut m) = config.map.emg.clone() {
            // The muscles hand their scans to the stream every 5 ms, as a T7 sends its packets
            // (not in the published blocks' length, which would delay the stream by as much).
            m.block_seconds = (STREAM_HANDOVER_S * m.rate_hz).round().max(1.0) / m.rate_hz;
            robot = robot
                .with_emg(m, config.seed)
                .map_err(|e| EmulatorError::Plant(e.to_string()))?;
            emg = robot
                .start_emg()
                .map_err(|e| EmulatorError::Plant(e.to_string()))?;
        }
        let mut registers = Registers::default();
        registers.write(t7::PRODUCT_ID, &t7::f32_words(7.0));
        let shared = Arc::new(Shared {
            registers: Mutex::new(registers),
            delay_ns: AtomicU64::new(0),
            dropped: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            requests: AtomicU64::new(0),
            feedback_requests: AtomicU64::new(0),
            patient_target: Mutex::new(None),
            fixture: Mutex::new([0.0; MAX_DOF]),
            clock: crate::timekeeping::MonotonicClock::new(),
            last_request_ns: AtomicU64::new(0),
            watchdog_trips: AtomicU64::new(0),
            watchdog_tripped: AtomicBool::new(false),
        });
        // Plant registers before the first request.
        let mut plant = Plant {
            robot,
            map: config.map.clone(),
            profile: config.profile.clone(),
            time: 0.0,
        };
        plant.step(&shared, false);
        // Bound here, so the emulator answers as soon as `start` returns.
        let (listener, stream_listener) = stream::bind(config.listen, &config.map)?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let stream_addr = stream_listener
            .as_ref()
            .map(std::net::TcpListener::local_addr)
            .transpose()?;
        let mut threads = Vec::new();
        if let (Some(l), Some(source)) = (stream_listener, emg) {
            let s = Arc::clone(&shared);
            let unit = config.map.daq.unit_id;
            #[allow(clippy::disallowed_methods)] // The emulator's stream thread (a test fixture).
            threads.push(
                std::thread::Builder::new()
                    .name("daq-stream".into())
                    .spawn(move || stream::serve(&s, l, source, unit))?,
            );
        }
        let s = Arc::clone(&shared);
        #[allow(clippy::disallowed_methods)] // The emulator's plant thread (a test fixture).
        threads.push(
            std::thread::Builder::new()
                .name("daq-plant".into())
                .spawn(move || plant.run(&s, dt))?,
        );
        let s = Arc::clone(&shared);
        #[allow(clippy::disallowed_methods)] // The emulator's Modbus server thread.
        threads.push(
            std::thread::Builder::new()
                .name("daq-modbus".into())
                .spawn(move || server::serve(&s, addr, listener))?,
        );
        Ok(Self {
            shared,
            addr,
            stream_addr,
            threads,
        })
    }

    /// Where it listens.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Whether the client has the T7's stream running (`STREAM_ENABLE` = 1).
    pub fn streaming(&self) -> bool {
        lock(&self.shared.registers).word_u32(t7::STREAM_ENABLE) == 1
    }

    /// Where its stream socket listens (an IO map with EMG).
    pub fn stream_addr(&self) -> Option<SocketAddr> {
        self.stream_addr
    }

    /// Requests answered so far.
    pub fn requests(&self) -> u64 {
        self.shared.requests.load(Ordering::Relaxed)
    }

    /// Modbus Feedback (function 76) requests answered so far.
    pub fn feedback_requests(&self) -> u64 {
        self.shared.feedback_requests.load(Ordering::Relaxed)
    }

    /// How often the T7's hardware watchdog has acted.
    pub fn watchdog_trips(&self) -> u64 {
        self.shared.watchdog_trips.load(Ordering::Relaxed)
    }

    /// The amplifier's enable line as the emulated robot sees it, and each DAC's voltage, V.
    pub fn outputs(&self, map: &IoMap) -> (bool, [f32; 2]) {
        let r = lock(&self.shared.registers);
        let dac = |n: u16| t7::words_f32(r.word(t7::dac(n)), r.word(t7::dac(n) + 1));
        (map.enable.is_on(r.dio_outputs), [dac(0), dac(1)])
    }

    /// Injects a fault.
    pub fn inject(&self, fault: EmulatorFault) {
        let s = &self.shared;
        match fault {
            EmulatorFault::DropConnections => s.dropped.store(true, Ordering::Release),
            EmulatorFault::Delay(d) => s
                .delay_ns
                .store((d.max(0.0) * 1e9) as u64, Ordering::Relaxed),
            EmulatorFault::Freeze(a) => lock(&s.registers).frozen.push(a),
            EmulatorFault::Spike(a, v) => {
                lock(&s.registers).spike = Some((a, t7::f32_words(v), SPIKE_DURATION));
            }
            EmulatorFault::FixtureForce(f) => *lock(&s.fixture) = f,
            EmulatorFault::DigitalLevel(line, high) => {
                let mut r = lock(&s.registers);
                r.forced.retain(|(l, _)| *l != line);
                r.forced.push((line, high));
            }
            EmulatorFault::Clear => {
                s.dropped.store(false, Ordering::Release);
                s.delay_ns.store(0, Ordering::Relaxed);
                let mut r = lock(&s.registers);
                r.frozen.clear();
                r.spike = None;
                r.forced.clear();
                *lock(&s.fixture) = [0.0; MAX_DOF];
            }
        }
    }

    /// Gives the virtual patient a target (what `cmd/patient` carries).
    pub fn set_patient_target(&self, target: [f64; MAX_DOF], movement_time: Option<f64>) {
        *lock(&self.shared.patient_target) = Some((target, movement_time));
    }
}

impl Drop for DaqEmulator {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

struct Plant {
    robot: SimulatedRobot,
    map: IoMap,
    profile: DeviceProfile,
    time: f64,
}

impl Plant {
    fn run(&mut self, shared: &Shared, dt: f64) {
        let clock = crate::timekeeping::MonotonicClock::new();
        let mut next = clock.now();
        while !shared.stop.load(Ordering::Acquire) {
            next += dt;
            let woke = clock.wait_until(next, 100e-6);
            // Starved of the CPU (a loaded test machine), the plant goes on from where it is (its
            // time runs slow) rather than integrating the backlog in one burst: a real robot
            // never jumps, and the driver's spike check would rightly take the burst for one.
            if woke - next > MAX_CATCH_UP {
                next = woke;
            }
            shared.check_watchdog();
            self.step(shared, true);
        }
    }

    /// One plant step: the command from the registers, the robot, the sensors into the registers.
    fn step(&mut self, shared: &Shared, integrate: bool) {
        let mut command = ActuatorCommand::default();
        {
            let r = lock(&shared.registers);
            command.enabled = self.map.enable.is_on(r.dio_outputs);
            for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
                let amp = &a.amplifier;
                let addr = t7::dac(amp.dac);
                let volts = f64::from(t7::words_f32(r.word(addr), r.word(addr + 1)));
                // An unwritten DAC reads 0 V: no command until the driver writes one.
                command.force[i] = if r.words.contains_key(&addr) {
                    (volts.clamp(amp.min_volts, amp.max_volts) - amp.centre_volts)
                        / amp.volts_per_newton
                } else {
                    0.0
                };
            }
        }
        if let Some((target, time)) = lock(&shared.patient_target).take() {
            self.robot.set_patient_target(&target, time);
        }
        self.robot.external_force = *lock(&shared.fixture);
        if integrate {
            let _ = self.robot.write(&command);
            self.time += 1.0 / self.profile.rate_hz;
        }
        let Ok(reading) = self.robot.read() else {
            return;
        };
        let position = self.robot.state().position;
        let mut r = lock(&shared.registers);
        if let (Some(a), Some(acc)) = (&self.map.accelerometer, reading.upper_arm_acceleration) {
            r.update(t7::ain(a.ain), t7::f32_words(a.volts(acc) as f32));
        }
        let mut inputs = 0_u32;
        for (i, a) in self.map.axis.iter().enumerate().take(MAX_DOF) {
            let lc = &a.load_cell;
            // The amplifier's output rails (a T7 input spans ±10 V).
            let volts =
                (lc.offset_volts + reading.force[i] / lc.newtons_per_volt).clamp(-10.0, 10.0);
            r.update(t7::ain(lc.ain), t7::f32_words(volts as f32));
            let counts = ((reading.position[i] - a.encoder.zero_position)
                / a.encoder.units_per_count)
                .round() as i32;
            r.update(t7::ef_read_a(a.encoder.dio), t7::u32_words(counts as u32));
            if let Some(axis) = self.profile.axes.get(i) {
                let p = position[i];
                inputs = a
                    .limits
                    .min
                    .set(inputs, p <= axis.min_position + LIMIT_SWITCH_MARGIN);
                inputs = a
                    .limits
                    .max
                    .set(inputs, p >= axis.max_position - LIMIT_SWITCH_MARGIN);
            }
        }
        if let Some(p) = &self.map.presence {
            inputs = p.set(inputs, reading.limb_present);
        }
        if let Some(b) = &self.map.stop_button {
            inputs = b.set(inputs, reading.stop_button);
        }
        if let Some(b) = &self.map.user_button {
            inputs = b.set(inputs, reading.user_button);
        }
        for &(line, high) in &r.forced {
            inputs = if high {
                inputs | 1 << line
            } else {
                inputs & !(1 << line)
            };
        }
        if !r.frozen.contains(&t7::DIO_STATE) {
            r.dio_inputs = inputs;
        }
        if let Some((_, _, left)) = r.spike.as_mut() {
            *left -= 1.0 / self.profile.rate_hz;
            if *left <= 0.0 {
                r.spike = None;
            }
        }
    }
}
