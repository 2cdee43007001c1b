//! End-to-end and cross-crate tests: closed loops of the control core (`rehab-physics`) on the
//! simulated robots (`rehab-device`), the games in closed loop with the virtual patient, and tests
//! across processes. The tests are under `tests/tests/`; this library holds the in-process rig
//! they share.

pub mod postgres_server;
pub mod process;

use rehab_device::control_loop::{
    ControlLoop, LoopCommand, ProxyCommand, SafetyState, StateSample,
};
use rehab_device::driver::Device;
use rehab_device::patient::{PatientParams, VirtualPatient};
use rehab_device::profile::{DeviceProfile, MAX_DOF, default_profile_dir};
use rehab_device::sim::SimulatedRobot;
use rehab_games::clock::HandState;
use rehab_physics::HapticFrame;

/// A simulated device with its control loop and a virtual patient, in one process (no zenoh): what
/// the app's haptic thread would see, tick by tick, without the network.
pub struct ClosedLoopRig {
    robot: SimulatedRobot,
    control: ControlLoop,
    sequence: u64,
    /// The last sample.
    pub sample: StateSample,
}

impl ClosedLoopRig {
    /// The rig for a shipped profile, armed, with a patient of these parameters.
    pub fn new(profile: &str, patient: PatientParams, seed: u64) -> Self {
        let profile = DeviceProfile::find(profile, &default_profile_dir())
            .unwrap_or_else(|e| panic!("profile {profile}: {e}"));
        let dt = 1.0 / profile.rate_hz;
        let patient = VirtualPatient::new(patient, &profile, seed);
        let robot = SimulatedRobot::new(profile.clone(), dt, seed)
            .unwrap_or_else(|e| panic!("robot: {e}"))
            .with_patient(patient);
        let mut control = ControlLoop::new(profile, dt).unwrap_or_else(|e| panic!("loop: {e}"));
        control.apply(&LoopCommand::Heartbeat);
        control.apply(&LoopCommand::Arm);
        Self {
            robot,
            control,
            sequence: 0,
            sample: StateSample::default(),
        }
    }

    /// The patient's next target (m, the first three axes), with its planned movement time (s).
    pub fn aim(&mut self, target: [f64; 3], movement_time: Option<f64>) {
        let mut t = [0.0; MAX_DOF];
        t[..3].copy_from_slice(&target);
        self.robot.set_patient_target(&t, movement_time);
    }

    /// Applies a command to the control loop (assistance, say) before the next tick.
    pub fn apply(&mut self, command: &LoopCommand) {
        self.control.apply(command);
    }

    /// The patient moves the hand to `target` with the device armed but no proxy (heartbeats
    /// only) for `seconds`; returns where the hand ended.
    pub fn settle_at(&mut self, target: [f64; 3], seconds: f64) -> HandState {
        self.aim(target, Some(seconds * 0.5));
        let ticks = (seconds * 1000.0) as usize;
        for _ in 0..ticks {
            self.tick(None);
        }
        self.hand()
    }

    /// Sends the frame as the proxy command (or a heartbeat), runs one control tick, and returns
    /// the hand the game sees next. Panics if the safety layer stopped the device.
    pub fn tick(&mut self, frame: Option<&HapticFrame>) -> HandState {
        match frame {
            Some(f) => {
                self.sequence += 1;
                self.control
                    .apply(&LoopCommand::Proxy(ProxyCommand::from_haptic_frame(
                        f,
                        self.sequence,
                    )));
            }
            None => self.control.apply(&LoopCommand::Heartbeat),
        }
        let reading = self.robot.read();
        let (command, sample) = self.control.tick(reading);
        if let Err(e) = self.robot.write(&command) {
            panic!("write: {e}");
        }
        assert_eq!(
            sample.safety,
            SafetyState::Armed,
            "safety tripped: {:?} at t = {}",
            sample.cause,
            self.robot.state().time
        );
        self.sample = sample;
        self.hand()
    }

    /// The hand as the game sees it (the device's measured position and velocity).
    pub fn hand(&self) -> HandState {
        let s = &self.sample;
        HandState {
            position: [s.position[0], s.position[1], s.position[2]],
            velocity: [s.velocity[0], s.velocity[1], s.velocity[2]],
            force: [
                s.measured_force[0],
                s.measured_force[1],
                s.measured_force[2],
            ],
        }
    }

    /// The robot's true state (for checks the device cannot see, such as the true hand position).
    pub fn robot(&self) -> &SimulatedRobot {
        &self.robot
    }
}
