//! The control-loop thread: runs a [`ControlLoop`] on a [`Device`] at a fixed rate, taking
//! commands from a lock-free queue and handing samples to the publisher through another. It never
//! blocks on the network or the disk, never allocates after start-up and never logs per tick; it
//! keeps period statistics and publishes them once a second.

use crate::clock::{MonotonicClock, set_timer_slack};
use crate::control_loop::{ControlLoop, LoopCommand, SafetyCause, SafetyState, StateSample};
use crate::driver::Device;
use crate::profile::MAX_DOF;
use crate::protocol::{PROTOCOL_VERSION, StatsMsg};
use crate::sim::SimFault;
use crate::stats::LoopStatistics;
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
        }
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
}

/// Starts the loop thread (`control-loop`). `publisher` is woken after each tick.
pub fn spawn_control_loop(
    mut device: Box<dyn Device>,
    mut control: ControlLoop,
    config: RunnerConfig,
    channels: LoopChannels,
    publisher: Option<Thread>,
) -> std::io::Result<JoinHandle<LoopReport>> {
    std::thread::Builder::new()
        .name("control-loop".into())
        .spawn(move || {
            set_timer_slack(1);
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
                while let Some(command) = channels.commands.pop() {
                    match command {
                        DeviceCommand::Loop(c) => {
                            // A real driver reconnects only on an explicit reset of its fault.
                            if matches!(c, LoopCommand::Reset)
                                && let Err(e) = device.reconnect()
                            {
                                tracing::warn!(error = %e, "reconnecting the hardware failed");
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
                let (command, sample) = control.tick(reading);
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
                        samples_dropped: samples_dropped
                            + channels.publish_failed.load(Ordering::Relaxed),
                        commands_dropped: channels.commands_dropped.load(Ordering::Relaxed),
                        force_limited: c.force_limited,
                        passivity_active: c.passivity_active,
                        dropouts: c.dropouts,
                    }));
                }
                if let Some(p) = &publisher {
                    p.unpark();
                }
                let done = clock.now();
                statistics.record(lateness, done - woke, period);
                deadline += period;
                // Far behind (the process was suspended): resynchronise instead of bursting.
                if done - deadline > 10.0 * period {
                    deadline = done + period;
                }
                if config.duration.is_some_and(|d| control.time() >= d) {
                    break;
                }
            }
            LoopReport {
                statistics,
                samples_dropped,
                safety: control.safety(),
            }
        })
}
