//! The safety layer, each function tripped on a simulated robot, tick by tick (no threads, no
//! network): watchdog, emergency stop (message and button), force, velocity and range-of-motion
//! limits, presence and breakaway, and the sensor faults (NaN, spike, stuck encoder, dropout).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rehab_device::control_loop::{
    ConstraintPlane, ControlLoop, LoopCommand, ProxyCommand, SafetyCause, SafetyState, StateSample,
    StopSource,
};
use rehab_device::driver::Device;
use rehab_device::patient::{PatientPreset, VirtualPatient};
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::sim::{SimFault, SimulatedRobot};

const DT: f64 = 0.001;

/// A stop condition: stopping, or already at rest and stopped if the device was not moving.
fn assert_stop(s: &StateSample, cause: SafetyCause) {
    assert!(
        matches!(s.safety, SafetyState::Stopping | SafetyState::Stopped) && s.cause == cause,
        "expected a stop for {cause:?}, got {:?} / {:?}",
        s.safety,
        s.cause
    );
}

struct Rig {
    robot: SimulatedRobot,
    control: ControlLoop,
    last: StateSample,
}

impl Rig {
    fn new(profile: &str) -> Self {
        Self::with_profile(DeviceProfile::find(profile, &default_profile_dir()).unwrap())
    }

    fn with_profile(profile: DeviceProfile) -> Self {
        Self {
            robot: SimulatedRobot::new(profile.clone(), DT, 11).unwrap(),
            control: ControlLoop::new(profile, DT).unwrap(),
            last: StateSample::default(),
        }
    }

    fn tick(&mut self, commands: &[LoopCommand]) -> StateSample {
        for c in commands {
            self.control.apply(c);
        }
        let reading = self.robot.read();
        let (command, sample) = self.control.tick(reading);
        self.robot.write(&command).unwrap();
        self.last = sample;
        sample
    }

    fn run(&mut self, seconds: f64, commands: &[LoopCommand]) -> StateSample {
        let n = (seconds / DT).round() as usize;
        for _ in 0..n {
            self.tick(commands);
        }
        self.last
    }

    /// A proxy at `position` (first axes), with the profile's default coupling.
    fn proxy(&self, position: &[f64]) -> LoopCommand {
        let p = self.control.profile();
        let mut cmd = ProxyCommand {
            coupling_stiffness: p.control.coupling_stiffness,
            coupling_damping: p.control.coupling_damping,
            ..ProxyCommand::default()
        };
        cmd.position[..position.len()].copy_from_slice(position);
        LoopCommand::Proxy(cmd)
    }

    fn armed(profile: &str) -> Self {
        let mut rig = Self::new(profile);
        let hold = rig.proxy(&[0.0]);
        rig.tick(&[hold, LoopCommand::Arm]);
        assert_eq!(rig.last.safety, SafetyState::Armed);
        rig
    }
}

#[test]
fn starts_idle_and_arms_only_with_a_fresh_heartbeat() {
    let mut rig = Rig::new("planar");
    assert_eq!(
        rig.tick(&[LoopCommand::Arm]).safety,
        SafetyState::Idle,
        "no heartbeat yet"
    );
    assert_eq!(
        rig.tick(&[LoopCommand::Heartbeat, LoopCommand::Arm]).safety,
        SafetyState::Armed
    );
}

#[test]
fn watchdog_trips_within_its_timeout_and_fades_the_coupling() {
    let mut rig = Rig::armed("planar");
    let proxy = rig.proxy(&[0.05]);
    let before = rig.run(0.2, &[proxy]);

    assert_eq!(before.safety, SafetyState::Armed);
    assert!((before.coupling_gain - 1.0).abs() < 1e-12);
    // The app stops sending. The watchdog (20 ms) trips on the first tick past it.
    let timeout = rig.control.profile().safety.watchdog_timeout;
    let mut tripped_at = None;
    for n in 1..=100 {
        let s = rig.tick(&[]);
        if s.safety == SafetyState::Idle && tripped_at.is_none() {
            assert_eq!(s.cause, SafetyCause::Watchdog);
            tripped_at = Some(f64::from(n) * DT);
        }
    }
    let t = tripped_at.expect("watchdog tripped");
    assert!(
        t > timeout - DT && t <= timeout + 2.0 * DT,
        "tripped after {t} s"
    );
    // The coupling faded over the ramp, not at once.
    assert_eq!(rig.last.coupling_gain, 0.0);
    assert!(rig.last.rendered_force.iter().all(|f| *f == 0.0));
    // Reconnection needs an explicit re-arm: heartbeats alone do not re-arm.
    assert_eq!(
        rig.run(0.05, &[LoopCommand::Heartbeat]).safety,
        SafetyState::Idle
    );
    assert_eq!(rig.tick(&[LoopCommand::Arm]).safety, SafetyState::Armed);
}

#[test]
fn coupling_fade_is_a_ramp() {
    let mut rig = Rig::armed("planar");
    let proxy = rig.proxy(&[0.02]);
    rig.run(0.1, &[proxy]);
    let fade = rig.control.profile().safety.coupling_fade;
    rig.tick(&[LoopCommand::Disarm]);
    let mut gains = vec![rig.last.coupling_gain];
    for _ in 0..(fade / DT) as usize + 5 {
        gains.push(rig.tick(&[LoopCommand::Heartbeat]).coupling_gain);
    }
    assert!(gains.windows(2).all(|w| w[1] <= w[0]));
    assert!(gains[5] > 0.5, "faded too fast: {gains:?}");
    assert_eq!(*gains.last().unwrap(), 0.0);
}

/// An emergency stop while moving: controlled deceleration (not an abrupt drop), then no active
/// force, latched until reset.
#[test]
fn emergency_stop_decelerates_then_latches() {
    let mut rig = Rig::armed("planar");
    let proxy = LoopCommand::Heartbeat;
    // The person pushes the hand along +x; stop while it moves.
    rig.robot.external_force[0] = 10.0;
    let mut moving = rig.last;
    for _ in 0..300 {
        moving = rig.tick(&[proxy]);
        if moving.velocity[0] > 0.2 {
            break;
        }
    }
    assert!(
        moving.velocity[0] > 0.2,
        "not moving: {}",
        moving.velocity[0]
    );
    let v0 = rig.robot.state().velocity[0];
    let s = rig.tick(&[proxy, LoopCommand::EmergencyStop(StopSource::Message)]);
    rig.robot.external_force[0] = 0.0;
    assert_stop(&s, SafetyCause::StopMessage);
    let decel = rig.control.profile().safety.stop_deceleration;
    let mut t = 0.0;
    while rig.last.safety == SafetyState::Stopping {
        rig.tick(&[proxy]);
        t += DT;
        assert!(t < 2.0, "never came to rest");
    }
    assert_eq!(rig.last.safety, SafetyState::Stopped);
    // Took about v0/decel (controlled), not one tick.
    assert!(t > 0.5 * v0 / decel, "stopped in {t} s from {v0} m/s");
    assert!(rig.robot.state().velocity[0].abs() < 0.02);
    assert!(
        rig.last.motor_force.iter().all(|f| *f == 0.0),
        "no active force once stopped"
    );
    // Latched: arming does nothing until reset.
    assert_eq!(
        rig.tick(&[proxy, LoopCommand::Arm]).safety,
        SafetyState::Stopped
    );
    assert_eq!(rig.tick(&[LoopCommand::Reset]).safety, SafetyState::Idle);
    assert_eq!(
        rig.tick(&[proxy, LoopCommand::Arm]).safety,
        SafetyState::Armed
    );
}

#[test]
fn stop_button_on_the_device_stops() {
    let mut rig = Rig::armed("bedside");
    rig.robot.inject(SimFault::StopButton);
    let s = rig.tick(&[LoopCommand::Heartbeat]);
    assert_stop(&s, SafetyCause::StopButton);
}

#[test]
fn force_limit_trips() {
    let mut rig = Rig::armed("planar");
    let limit = rig.control.profile().safety.max_force;
    rig.robot.external_force[0] = limit * 1.2;
    let s = rig.tick(&[LoopCommand::Heartbeat]);
    assert_stop(&s, SafetyCause::ForceLimit);
}

#[test]
fn rendered_force_is_limited_and_computed_from_the_fresh_position() {
    let mut rig = Rig::armed("planar");
    // A wall plane at x = 0.05 (free space x ≤ 0.05: normal −x, offset −0.05) of 5000 N/m, with the
    // proxy far inside it: the rendered force must not exceed the 15 N limit.
    let mut cmd = ProxyCommand {
        coupling_stiffness: 0.0,
        coupling_damping: 0.0,
        plane_count: 1,
        ..Default::default()
    };
    let mut normal = [0.0; MAX_DOF];
    normal[0] = -1.0;
    cmd.planes[0] = ConstraintPlane {
        normal,
        offset: -0.05,
        stiffness: 5000.0,
    };
    rig.robot.external_force[0] = 10.0;
    let mut peak: f64 = 0.0;
    let mut forces = Vec::new();
    for _ in 0..500 {
        // Same command every tick: any change in force comes from the device's own motion.
        let s = rig.tick(&[LoopCommand::Proxy(cmd)]);
        peak = peak.max(s.rendered_force[0].abs());
        forces.push((s.position[0], s.rendered_force[0]));
    }
    assert!(peak <= 15.0 + 1e-9, "{peak}");
    // In contact, the force follows the fresh position: F = −5000·(x − 0.05).
    let (x, f) = forces
        .iter()
        .rev()
        .find(|(x, _)| *x > 0.05)
        .copied()
        .expect("reached the wall");
    assert!(
        (f + (5000.0 * (x - 0.05)).min(15.0)).abs() < 0.5,
        "x {x}, f {f}"
    );
    assert_eq!(rig.last.safety, SafetyState::Armed, "{:?}", rig.last.cause);
}

#[test]
fn velocity_limit_trips() {
    let mut rig = Rig::armed("bedside");
    rig.robot.external_force[0] = 30.0; // below the force limit; the admittance runs away to 0.6 m/s
    let mut s = rig.last;
    for _ in 0..2000 {
        s = rig.tick(&[LoopCommand::Heartbeat]);
        if s.safety != SafetyState::Armed {
            break;
        }
    }
    assert_stop(&s, SafetyCause::VelocityLimit);
}

#[test]
fn range_of_motion_soft_boundary_then_stop() {
    let mut profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    profile.safety.boundary_stiffness = 200.0;
    let mut rig = Rig::with_profile(profile);
    // Armed with no coupling (heartbeats only): the soft boundary is a powered wall, rendered
    // only while the amplifier is on.
    rig.tick(&[LoopCommand::Heartbeat, LoopCommand::Arm]);
    rig.robot.external_force[0] = 3.5;
    let mut s = rig.last;
    let mut felt_boundary = false;
    for _ in 0..5000 {
        s = rig.tick(&[LoopCommand::Heartbeat]);
        felt_boundary |= s.position[0] > 0.18 && s.velocity[0] < 0.1;
        if s.safety != SafetyState::Armed {
            break;
        }
    }
    assert!(
        felt_boundary,
        "the soft boundary slowed the hand first: {s:?}"
    );
    assert_stop(&s, SafetyCause::RangeOfMotion);
    assert!(
        rig.robot.state().position[0] < 0.2,
        "stopped before the hard stop"
    );
}

#[test]
fn presence_lost_and_breakaway_stop() {
    let mut rig = Rig::armed("bedside");
    rig.robot.inject(SimFault::Detach);
    let s = rig.tick(&[LoopCommand::Heartbeat]);
    assert_stop(&s, SafetyCause::PresenceLost);

    // Breakaway: a 35 N pull on the planar robot's 30 N magnet detaches the hand.
    let mut rig = Rig::armed("planar");
    rig.robot.external_force[1] = 35.0;
    let s = rig.tick(&[LoopCommand::Heartbeat]);
    assert!(!rig.robot.attached());
    assert_stop(&s, SafetyCause::PresenceLost);
}

#[test]
fn sensor_faults_latch() {
    for (fault, cause) in [
        (
            SimFault::NanPosition { axis: 1 },
            SafetyCause::SensorNotFinite,
        ),
        (
            SimFault::Spike {
                axis: 0,
                jump: 0.05,
            },
            SafetyCause::SensorSpike,
        ),
        (SimFault::Dropout, SafetyCause::SensorDropout),
    ] {
        let mut rig = Rig::armed("planar");
        rig.run(0.05, &[LoopCommand::Heartbeat]);
        rig.robot.inject(fault);
        let s = rig.run(0.01, &[LoopCommand::Heartbeat]);
        assert_eq!(
            (s.safety, s.cause),
            (SafetyState::Fault, cause),
            "{fault:?}"
        );
        assert!(s.motor_force.iter().all(|f| *f == 0.0));
        // Latched even after the fault clears, until reset.
        rig.robot.clear_faults();
        assert_eq!(
            rig.run(0.05, &[LoopCommand::Heartbeat]).safety,
            SafetyState::Fault
        );
        assert_eq!(rig.tick(&[LoopCommand::Reset]).safety, SafetyState::Idle);
    }
}

#[test]
fn stuck_encoder_latches() {
    let mut rig = Rig::armed("planar");
    rig.robot.inject(SimFault::StuckEncoder { axis: 0 });
    let proxy = rig.proxy(&[0.1]);
    let s = rig.run(0.5, &[proxy]);
    assert_eq!(
        (s.safety, s.cause),
        (SafetyState::Fault, SafetyCause::EncoderStuck)
    );
}

#[test]
fn every_profile_runs_with_every_patient_preset() {
    let dir = default_profile_dir();
    for name in DeviceProfile::available(&dir) {
        let profile = DeviceProfile::find(&name, &dir).unwrap();
        for preset in PatientPreset::ALL {
            let mut patient = VirtualPatient::new(preset.params(), &profile, 5);
            let mut home = [0.0; MAX_DOF];
            let mut target = [0.0; MAX_DOF];
            for (i, a) in profile.axes.iter().enumerate() {
                home[i] = a.home;
                target[i] = a.home + 0.25 * (a.max_position - a.soft_boundary - a.home);
            }
            patient.set_target(0.0, &home, &target, Some(2.0));
            let mut rig = Rig::with_profile(profile.clone());
            rig.robot = SimulatedRobot::new(profile.clone(), DT, 5)
                .unwrap()
                .with_patient(patient);
            let s = rig.run(6.0, &[]);
            assert_eq!(
                s.safety,
                SafetyState::Idle,
                "{name}/{}: {:?}",
                preset.name(),
                s.cause
            );
            let moved = (s.position[0] - home[0]) / (target[0] - home[0]);
            match preset {
                PatientPreset::Passive => {
                    assert!(moved.abs() < 0.1, "{name}/passive moved {moved}")
                }
                PatientPreset::Healthy | PatientPreset::Mild => {
                    assert!(
                        moved > 0.5,
                        "{name}/{}: reached {moved} of the way",
                        preset.name()
                    )
                }
                _ => assert!(
                    moved > 0.05,
                    "{name}/{}: reached {moved} of the way",
                    preset.name()
                ),
            }
        }
    }
}

#[test]
fn same_seed_replays_bit_for_bit() {
    let run = || {
        let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
        let mut patient = VirtualPatient::new(PatientPreset::Moderate.params(), &profile, 9);
        patient.set_target(0.0, &[0.0; MAX_DOF], &[0.1, 0.05, 0.0, 0.0, 0.0, 0.0], None);
        let mut rig = Rig::with_profile(profile.clone());
        rig.robot = SimulatedRobot::new(profile, DT, 9)
            .unwrap()
            .with_patient(patient);
        (0..3000)
            .map(|_| rig.tick(&[]).position[0].to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

/// A position that moves 8 mm between two reads is a spike when the reads are one period apart,
/// and plausible motion when the second read came 10 ms late (a stalled DAQ link): the check
/// allows the profile's largest speed over the extra time.
#[test]
fn a_late_read_widens_the_spike_check_by_the_largest_speed() {
    use rehab_device::control_loop::{ControlLoop, SafetyCause};
    use rehab_device::driver::SensorReading;
    use rehab_device::profile::{DeviceProfile, default_profile_dir};
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    assert!(profile.safety.spike_threshold < 0.008);
    assert!(profile.safety.spike_threshold + profile.safety.max_velocity * 0.010 > 0.008);
    let reading = |x: f64| SensorReading {
        position: [x, 0.0, 0.0, 0.0, 0.0, 0.0],
        limb_present: true,
        ..SensorReading::default()
    };
    for (interval, expect_spike) in [(1e-3, true), (11e-3, false)] {
        let mut control = ControlLoop::new(profile.clone(), 1e-3).unwrap();
        control.tick(Ok(reading(0.0)));
        control.set_read_interval(interval);
        control.tick(Ok(reading(0.008)));
        let spike = control.safety().1 == SafetyCause::SensorSpike;
        assert_eq!(spike, expect_spike, "interval {interval} s");
    }
}

/// The wire-driven NeReBot profile: the wires only pull, within their range, while the loop holds
/// the cuff; a sideways pull that loads one wire past the 30 N magnets breaks the cuff away and
/// the loop stops for the lost presence.
#[test]
fn wire_driven_tensions_stay_in_range_and_the_magnets_break_away() {
    let mut rig = Rig::armed("nerebot");
    let mut worst: (f64, f64) = (f64::INFINITY, 0.0);
    for _ in 0..1000 {
        rig.tick(&[rig.proxy(&[0.0, 0.0, 0.0])]);
        for &t in rig.robot.wire_tensions() {
            worst = (worst.0.min(t), worst.1.max(t));
        }
    }
    assert_eq!(rig.robot.wire_tensions().len(), 3);
    assert!(worst.0 >= 2.0 && worst.1 <= 100.0, "tensions {worst:?} N");
    // Holding the arm still: the cuff stays put (the wires carry its weight).
    assert!(rig.last.position[2].abs() < 0.01, "{:?}", rig.last.position);
    // A 25 N pull toward −x (under the 30 N force limit) loads the +x wire past 30 N.
    rig.robot.external_force[0] = -25.0;
    let mut peak: f64 = 0.0;
    let mut s = rig.last;
    for _ in 0..2000 {
        s = rig.tick(&[rig.proxy(&[0.0, 0.0, 0.0])]);
        peak = peak.max(
            rig.robot
                .wire_tensions()
                .iter()
                .copied()
                .fold(0.0, f64::max),
        );
        if s.safety != SafetyState::Armed {
            break;
        }
    }
    assert!(peak > 30.0, "peak tension {peak} N");
    assert!(!rig.robot.attached());
    assert_stop(&s, SafetyCause::PresenceLost);
}

#[test]
fn the_amplifier_is_on_only_while_armed_or_stopping() {
    // Idle (never armed), idle after the watchdog, stopped, faulted: amplifier off, no force.
    let mut rig = Rig::new("planar");
    let control = |rig: &mut Rig, commands: &[LoopCommand]| {
        for c in commands {
            rig.control.apply(c);
        }
        let (command, sample) = rig.control.tick(rig.robot.read());
        rig.robot.write(&command).unwrap();
        (command, sample)
    };
    let (c, s) = control(&mut rig, &[]);
    assert_eq!(s.safety, SafetyState::Idle);
    assert!(!c.enabled && c.force == [0.0; MAX_DOF], "idle: {c:?}");
    let (c, s) = control(&mut rig, &[LoopCommand::Heartbeat, LoopCommand::Arm]);
    assert_eq!(s.safety, SafetyState::Armed);
    assert!(c.enabled, "armed: on");
    // The watchdog drops it to idle: off.
    let mut last = (c, s);
    for _ in 0..100 {
        last = control(&mut rig, &[]);
    }
    assert_eq!(
        (last.1.safety, last.1.cause),
        (SafetyState::Idle, SafetyCause::Watchdog)
    );
    assert!(!last.0.enabled, "idle after the watchdog: off");
    // A stop while idle latches at once (nothing to decelerate under power).
    let (c, s) = control(&mut rig, &[LoopCommand::EmergencyStop(StopSource::Message)]);
    assert_eq!(s.safety, SafetyState::Stopped);
    assert!(!c.enabled);
}

#[test]
fn a_controlled_stop_is_powered_for_a_bounded_time() {
    // Armed, then stopped while the patient keeps pushing: the amplifier goes off within the
    // stop's time bound even if the handle never comes to rest.
    let mut rig = Rig::armed("bedside");
    let limit = rig.control.max_stop_time();
    // A push that keeps reversing every 50 ms: the handle never settles.
    let push = |rig: &mut Rig, tick: usize| {
        rig.robot.external_force[0] = if (tick / 50).is_multiple_of(2) {
            8.0
        } else {
            -8.0
        };
    };
    for t in 0..200 {
        push(&mut rig, t);
        rig.tick(&[LoopCommand::Heartbeat]);
    }
    assert_eq!(rig.last.safety, SafetyState::Armed, "{:?}", rig.last.cause);
    rig.tick(&[LoopCommand::EmergencyStop(StopSource::Message)]);
    assert_eq!(rig.last.safety, SafetyState::Stopping);
    let n = ((limit + 0.01) / DT) as usize;
    for t in 0..n {
        push(&mut rig, t);
        rig.tick(&[LoopCommand::Heartbeat]);
    }
    assert_eq!(
        rig.last.safety,
        SafetyState::Stopped,
        "still powered after {limit} s"
    );
}

#[test]
fn a_spike_fault_can_be_reset() {
    // The encoder jumps (a spike), and while the loop is faulted (motor off) the handle is moved
    // 2 cm by hand: the reset must take the position as it is now, not compare it against the
    // position before the spike and trip again.
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    let mut control = ControlLoop::new(profile, DT).unwrap();
    let at = |x: f64| {
        let mut r = rehab_device::driver::SensorReading {
            limb_present: true,
            ..Default::default()
        };
        r.position[0] = x;
        Ok(r)
    };
    control.apply(&LoopCommand::Heartbeat);
    control.apply(&LoopCommand::Arm);
    for _ in 0..10 {
        control.tick(at(0.0));
    }
    let (_, s) = control.tick(at(0.5));
    assert_eq!(
        (s.safety, s.cause),
        (SafetyState::Fault, SafetyCause::SensorSpike)
    );
    for _ in 0..10 {
        control.tick(at(0.02));
    }
    control.apply(&LoopCommand::Reset);
    for _ in 0..10 {
        let (c, s) = control.tick(at(0.02));
        assert_eq!(
            s.safety,
            SafetyState::Idle,
            "after the reset: {:?}",
            s.cause
        );
        assert!(!c.enabled);
    }
}

#[test]
fn the_pd_rule_is_checked_at_the_rate_the_loop_runs() {
    let profile = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
    let min = profile.min_stable_rate();
    assert!(min > 100.0 && min < profile.rate_hz, "{min}");
    // At the boundary: just above runs, just below is refused with the numbers.
    assert!(ControlLoop::new(profile.clone(), 1.0 / (min * 1.001)).is_ok());
    let e = ControlLoop::new(profile.clone(), 1.0 / (min * 0.999))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unstable") && e.contains("0.25"), "{e}");
    let e = ControlLoop::new(profile, 0.01).unwrap_err().to_string();
    assert!(e.contains("100 Hz") && e.contains("needs at least"), "{e}");
}
