//! The control-loop thread: runs a [`ControlLoop`] on a [`Device`] at a fixed rate, taking
//! commands from a lock-free queue and handing samples to the publisher through another. It never
//! blocks on the network or the disk, never allocates after start-up and never logs per tick; it
//! keeps period statistics and publishes them once a second.
//!
//! Every way out of the loop — its `--duration`, the stop flag (a signal, the process ending), a
//! panic inside it (caught here) — ends with [`Device::safe_off`]: zero command, power stage
//! disabled, confirmed by the hardware or logged as failed; then [`LoopChannels::switched_off`]
//! is set (a panic elsewhere in the process waits for it, see `cli`).

use crate::control_loop::{ControlLoop, LoopCommand, SafetyCause, SafetyState, StateSample};
use crate::driver::Device;
use crate::profile::MAX_DOF;
use crate::protocol::{PROTOCOL_VERSION, StatsMsg};
use crate::sim::SimFault;
use crate::stats::LoopStatistics;
use crate::thread_priority::RealtimePolicy;
use crate::timekeeping::{MonotonicClock, set_timer_slack};
use crossbeam_queue::ArrayQueue;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::{JoinHandle, Thread};

/// A command for the loop thread.
// Queue slots are preallocated; boxing would allocate per command.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeviceCommand {
    /// A control-loop command.
    Loop(LoopCommand),
    /// A target for a simulated device's virtual patient.
    PatientTarget([f64; MAX_DOF], Option<f64>),
    /// A fault to inject into a simulated device.
    Fault(SimFault),
}

/// What the loop hands to the publisher.
// The state is nearly every entry of the queue, and boxing it would allocate on every tick.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outbound {
    /// A state sample (every tick).
    State(StateSample),
    /// The safety state changed (or the 1 Hz repeat).
    Status {
        /// Device time, s.
        time: f64,
        /// State.
        state: SafetyState,
        /// Cause.
        cause: SafetyCause,
    },
    /// Loop statistics (1 Hz).
    Stats(StatsMsg),
    /// The therapist's button changed.
    Input {
        /// Device time, s.
        time: f64,
        /// Pressed or released.
        pressed: bool,
    },
}

/// Queues and flags shared between the loop thread and the network side.
#[derive(Debug, Clone)]
pub struct LoopChannels {
    /// Commands into the loop.
    pub commands: Arc<ArrayQueue<DeviceCommand>>,
    /// Samples and events out of the loop.
    pub outbound: Arc<ArrayQueue<Outbound>>,
    /// Set to stop the loop.
    pub stop: Arc<AtomicBool>,
    /// Commands refused because the queue was full (counted by the network side).
    pub commands_dropped: Arc<AtomicU64>,
    /// State samples the transport refused to publish (counted by the publisher; reported in
    /// `samples_dropped` with the ones the full queue refused).
    pub publish_failed: Arc<AtomicU64>,
    /// Set once the loop has ended and switched the actuators off (whether or not the hardware
    /// confirmed it: see the log).
    pub switched_off: Arc<AtomicBool>,
    /// The latest heartbeat is waiting to be applied: heartbeats are coalesced (latest wins) so
    /// a flood of them cannot crowd real commands out of the queue.
    pub heartbeat_pending: Arc<AtomicBool>,
}

impl LoopChannels {
    /// Queues sized for one second of samples at `rate_hz` and 1024 commands.
    pub fn new(rate_hz: f64) -> Self {
        let samples = (rate_hz.max(1.0) as usize).clamp(64, 20_000);
        Self {
            commands: Arc::new(ArrayQueue::new(1024)),
            outbound: Arc::new(ArrayQueue::new(samples)),
            stop: Arc::new(AtomicBool::new(false)),
            commands_dropped: Arc::new(AtomicU64::new(0)),
            publish_failed: Arc::new(AtomicU64::new(0)),
            switched_off: Arc::new(AtomicBool::new(false)),
            heartbeat_pending: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Marks a heartbeat for the loop without taking a queue slot (many heartbeats between two
    /// ticks count as one).
    pub fn heartbeat(&self) {
        self.heartbeat_pending.store(true, Ordering::Release);
    }

    /// Hands a command to the loop without blocking; false (and counted) when the queue is full.
    pub fn send(&self, command: DeviceCommand) -> bool {
        let ok = self.commands.push(command).is_ok();
        if !ok {
            self.commands_dropped.fetch_add(1, Ordering::Relaxed);
        }
        ok
    }
}

/// Timing of the loop thread.
#[derive(Debug, Clone, PartialEq)]
pub struct RunnerConfig {
    /// Rate, Hz.
    pub rate_hz: f64,
    /// Sleep until this long before each deadline, then spin, s. Default 200 µs.
    pub spin: f64,
    /// Stop after this many seconds of device time.
    pub duration: Option<f64>,
    /// Faults to inject at device times (s), for tests of the safety layer.
    pub faults: Vec<(f64, SimFault)>,
    /// The loop thread's scheduling class (`SCHED_FIFO` where granted, by default).
    pub priority: RealtimePolicy,
}

/// What the loop reports when it ends.
#[derive(Debug, Clone)]
pub struct LoopReport {
    /// Period statistics.
    pub statistics: LoopStatistics,
    /// Samples the publisher queue could not take.
    pub samples_dropped: u64,
    /// Final safety state.
    pub safety: (SafetyState, SafetyCause),
    /// Whether the hardware confirmed the final switch-off (zero command, power stage off).
    pub switched_off: Result<(), crate::driver::DriverError>,
}

/// Starts the loop thread (`control-loop`), the loop compensating the device's sensing delay
/// ([`Device::sensing_delay`]). `publisher` is woken after each tick. The thread
/// switches the device off however the loop ends; a panic in the loop is re-raised after that.
pub fn spawn_control_loop(
    mut device: Box<dyn Device>,
    mut control: ControlLoop,
    config: RunnerConfig,
    channels: LoopChannels,
    publisher: Option<Thread>,
) -> std::io::Result<JoinHandle<LoopReport>> {
    // A device whose readings arrive a period late (a pipelined DAQ): the loop predicts them on.
    control
        .set_sensing_delay(device.sensing_delay())
        .map_err(|e| std::io::Error::other(format!("the device's sensing delay: {e}")))?;
    std::thread::Builder::new()
        .name("control-loop".into())
        .spawn(move || {
            let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                run_loop(
                    device.as_mut(),
                    &mut control,
                    &config,
                    &channels,
                    publisher.as_ref(),
                )
            }));
            let off = device.safe_off();
            match &off {
                Ok(()) => tracing::info!(
                    "control loop ended: actuators switched off (zero command, power stage disabled)"
                ),
                Err(e) => tracing::error!(
                    error = %e,
                    "control loop ended: switching the actuators off FAILED"
                ),
            }
            channels.switched_off.store(true, Ordering::Release);
            channels.stop.store(true, Ordering::Release);
            if let Some(p) = &publisher {
                p.unpark();
            }
            match ran {
                Ok((statistics, samples_dropped)) => LoopReport {
                    statistics,
                    samples_dropped,
                    safety: control.safety(),
                    switched_off: off,
                },
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
}

/// Whether a reset of the loop's current state should reconnect the hardware: only a latched
/// fault whose cause is the link.
fn link_fault_reset(control: &ControlLoop, device: &dyn Device) -> bool {
    let (state, cause) = control.safety();
    state == SafetyState::Fault
        && (matches!(
            cause,
            SafetyCause::ConnectionLost | SafetyCause::RequestTimeout
        ) || device.link_fault())
}

/// The loop itself, until the duration or the stop flag; returns the statistics and the samples
/// the queue could not take.
fn run_loop(
    device: &mut dyn Device,
    control: &mut ControlLoop,
    config: &RunnerConfig,
    channels: &LoopChannels,
    publisher: Option<&Thread>,
) -> (LoopStatistics, u64) {
    set_timer_slack(1);
    crate::thread_priority::apply_realtime_policy(config.priority, "the control loop");
    let clock = MonotonicClock::new();
    let period = 1.0 / config.rate_hz;
    let mut statistics = LoopStatistics::default();
    let mut samples_dropped = 0_u64;
    let mut next_fault = 0;
    let mut last_safety = (SafetyState::Idle, SafetyCause::None);
    let mut last_driver_error: Option<String> = None;
    let mut last_read: Option<f64> = None;
    let mut user_button = false;
    let mut next_report = 0.0;
    let mut deadline = clock.now() + period;
    let _ = channels.outbound.push(Outbound::Status {
        time: 0.0,
        state: last_safety.0,
        cause: last_safety.1,
    });
    while !channels.stop.load(Ordering::Relaxed) {
        let woke = clock.wait_until(deadline, config.spin);
        let lateness = woke - deadline;
        let mut reconnected = false;
        if channels.heartbeat_pending.swap(false, Ordering::AcqRel) {
            control.apply(&LoopCommand::Heartbeat);
        }
        while let Some(command) = channels.commands.pop() {
            match command {
                DeviceCommand::Loop(c) => {
                    // A real driver reconnects only on an explicit reset of a link fault; the
                    // reconnect blocks this thread with the motor off, so that tick is not
                    // counted and the deadline starts afresh after it.
                    if matches!(c, LoopCommand::Reset) && link_fault_reset(control, device) {
                        reconnected = true;
                        if let Err(e) = device.reconnect() {
                            tracing::warn!(error = %e, "reconnecting the hardware failed");
                        }
                    }
                    control.apply(&c);
                }
                DeviceCommand::PatientTarget(target, time) => {
                    device.set_patient_target(&target, time);
                }
                DeviceCommand::Fault(fault) => {
                    device.inject_fault(fault);
                }
            }
        }
        if reconnected {
            last_read = None;
        }
        while let Some((at, fault)) = config.faults.get(next_fault) {
            if control.time() < *at {
                break;
            }
            device.inject_fault(*fault);
            next_fault += 1;
        }
        let reading = device.read();
        let read_at = clock.now();
        if let Some(previous) = last_read {
            control.set_read_interval(read_at - previous);
        }
        last_read = Some(read_at);
        if let Ok(r) = &reading
            && r.user_button != user_button
        {
            user_button = r.user_button;
            let _ = channels.outbound.push(Outbound::Input {
                time: control.time(),
                pressed: user_button,
            });
        }
        if let Err(e) = &reading
            && last_driver_error.is_none()
        {
            // Kept (not logged here: the hot path) until the fault it causes is reported.
            last_driver_error = Some(e.to_string());
        }
        let (command, mut sample) = control.tick(reading);
        sample.arm_truth = device.arm_truth();
        // A failed write shows up as a dropout on the next read; the loop does not stop for it.
        let _ = device.write(&command);
        if channels.outbound.push(Outbound::State(sample)).is_err() {
            samples_dropped += 1;
        }
        let safety = (sample.safety, sample.cause);
        let report_due = sample.time >= next_report;
        if safety != last_safety || report_due {
            if safety != last_safety && safety.0 == SafetyState::Fault {
                // A state change, not a tick: the driver's own words for the operator.
                tracing::error!(
                    cause = safety.1.describe(),
                    driver = last_driver_error.as_deref().unwrap_or("none"),
                    "safety fault"
                );
            }
            if safety.0 != SafetyState::Fault {
                last_driver_error = None;
            }
            last_safety = safety;
            let _ = channels.outbound.push(Outbound::Status {
                time: sample.time,
                state: safety.0,
                cause: safety.1,
            });
        }
        if report_due {
            next_report += 1.0;
            let s = statistics.summary();
            let c = control.counters;
            let _ = channels.outbound.push(Outbound::Stats(StatsMsg {
                version: PROTOCOL_VERSION,
                rate_hz: config.rate_hz,
                ticks: s.ticks,
                overruns: s.overruns,
                lateness_p50: s.p50,
                lateness_p99: s.p99,
                lateness_p999: s.p999,
                lateness_max: s.max,
                work_mean: s.mean_work,
                work_max: s.max_work,
                samples_dropped: samples_dropped + channels.publish_failed.load(Ordering::Relaxed),
                commands_dropped: channels.commands_dropped.load(Ordering::Relaxed),
                force_limited: c.force_limited,
                passivity_active: c.passivity_active,
                dropouts: c.dropouts,
            }));
        }
        if let Some(p) = publisher {
            p.unpark();
        }
        let done = clock.now();
        if reconnected {
            // Not a control tick's work: the deadline starts afresh after the reconnect.
            deadline = done;
        } else {
            statistics.record(lateness, done - woke, period);
        }
        deadline += period;
        // Far behind (the process was suspended): resynchronise instead of bursting.
        if done - deadline > 10.0 * period {
            deadline = done + period;
        }
        if config.duration.is_some_and(|d| control.time() >= d) {
            break;
        }
    }
    (statistics, samples_dropped)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::driver::{ActuatorCommand, DriverError, SensorReading};
    use crate::profile::{DeviceProfile, default_profile_dir};
    use std::sync::Mutex;

    /// A device that records every write and panics on its `panic_at`-th read.
    struct Recorder {
        profile: DeviceProfile,
        reads: usize,
        panic_at: usize,
        writes: Arc<Mutex<Vec<ActuatorCommand>>>,
        safe_offs: Arc<AtomicU64>,
    }

    impl Device for Recorder {
        fn profile(&self) -> &DeviceProfile {
            &self.profile
        }
        fn read(&mut self) -> Result<SensorReading, DriverError> {
            self.reads += 1;
            assert!(self.reads < self.panic_at, "the driver's read panicked");
            Ok(SensorReading {
                limb_present: true,
                ..SensorReading::default()
            })
        }
        fn write(&mut self, command: &ActuatorCommand) -> Result<(), DriverError> {
            self.writes.lock().unwrap().push(*command);
            Ok(())
        }
        fn safe_off(&mut self) -> Result<(), DriverError> {
            self.safe_offs.fetch_add(1, Ordering::SeqCst);
            self.write(&ActuatorCommand::default())
        }
    }

    fn run(
        panic_at: usize,
        duration: f64,
    ) -> (std::thread::Result<LoopReport>, Vec<ActuatorCommand>, u64) {
        let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
        let writes = Arc::new(Mutex::new(Vec::new()));
        let safe_offs = Arc::new(AtomicU64::new(0));
        let device = Recorder {
            profile: profile.clone(),
            reads: 0,
            panic_at,
            writes: writes.clone(),
            safe_offs: safe_offs.clone(),
        };
        let channels = LoopChannels::new(1000.0);
        // Armed, so the amplifier is on when the loop ends.
        let _ = channels.send(DeviceCommand::Loop(LoopCommand::Heartbeat));
        let _ = channels.send(DeviceCommand::Loop(LoopCommand::Arm));
        let handle = spawn_control_loop(
            Box::new(device),
            ControlLoop::new(profile, 1e-3).unwrap(),
            RunnerConfig {
                rate_hz: 1000.0,
                spin: 0.0,
                duration: Some(duration),
                faults: Vec::new(),
                priority: RealtimePolicy::Normal,
            },
            channels.clone(),
            None,
        )
        .unwrap();
        let result = handle.join();
        assert!(channels.switched_off.load(Ordering::SeqCst));
        let w = writes.lock().unwrap().clone();
        (result, w, safe_offs.load(Ordering::SeqCst))
    }

    #[test]
    fn the_loops_end_switches_the_device_off() {
        let (result, writes, offs) = run(usize::MAX, 0.01);
        let report = result.unwrap();
        assert!(report.switched_off.is_ok());
        assert!(writes.iter().any(|c| c.enabled), "armed before the end");
        assert_eq!(offs, 1);
        assert_eq!(writes.last(), Some(&ActuatorCommand::default()));
    }

    #[test]
    fn a_panic_in_the_loop_switches_the_device_off_then_propagates() {
        let (result, writes, offs) = run(5, 1.0);
        assert!(
            result.is_err(),
            "the panic is re-raised after switching off"
        );
        assert_eq!(offs, 1);
        assert_eq!(writes.last(), Some(&ActuatorCommand::default()));
    }
}
