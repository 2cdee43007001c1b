//! A simulated robot built from a [`DeviceProfile`]: per-axis rigid-body dynamics (the
//! [`super::LinearAxisPlant`] and [`super::RevoluteJointPlant`] the reproductions test) with actuator
//! limits, viscous and Coulomb friction, gravity on rotary links and hard stops, sub-stepped
//! inside each control period; an encoder with the profile's resolution; a force sensor with
//! seeded Gaussian noise; a presence sensor with a breakaway force; and fault injection.
//!
//! Axes are decoupled (each its own mass or inertia); for the ELISE arm that is an approximation of
//! the configuration-dependent inertia, noted in its profile.

use super::emg::{AxisEffort, SurfaceEmg};
use super::patient_arm::{PatientArm, PatientArmParams};
use super::wires::{MAX_WIRES, WireModel};
use super::{
    JointDynamics, LinearAxisParams, LinearAxisPlant, LinearAxisState, RevoluteJointPlant,
    RevoluteJointState,
};
use crate::driver::{ActuatorCommand, ArmTruth, Device, DriverError, SensorReading, SimFault};
use crate::emg::{EmgError, EmgMontage, EmgSource};
use crate::patient::{PatientInput, VirtualPatient};
use crate::profile::{AxisKind, DeviceProfile, KinematicsProfile, MAX_DOF};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Sub-steps of the dynamics per control period.
const SUBSTEPS: u32 = 10;

/// One axis's plant: the same [`LinearAxisPlant`] and [`RevoluteJointPlant`] the physics
/// reproductions and `rehab check` test, built from the profile's axis.
#[derive(Debug, Clone, Copy)]
enum AxisPlant {
    Linear(LinearAxisPlant),
    Revolute(RevoluteJointPlant),
}

impl AxisPlant {
    /// The plant of a profile's axis for a control period `dt` (s). `max_force`: the actuator
    /// limit the plant saturates at (N or N·m).
    fn new(
        axis: &crate::profile::AxisProfile,
        dt: f64,
        max_force: f64,
    ) -> Result<Self, super::PlantError> {
        let travel = Some((axis.min_position, axis.max_position));
        Ok(match axis.kind {
            AxisKind::Linear => Self::Linear(LinearAxisPlant::new(
                LinearAxisParams {
                    mass: axis.mass,
                    viscous_friction: axis.viscous_friction,
                    coulomb_friction: axis.coulomb_friction,
                    coulomb_speed: 1e-3,
                    max_force,
                    substeps: SUBSTEPS,
                    travel,
                },
                dt,
            )?),
            AxisKind::Rotary => Self::Revolute(RevoluteJointPlant::from_dynamics(
                JointDynamics {
                    inertia: axis.mass,
                    gravity_load: axis.gravity_load,
                    viscous_friction: axis.viscous_friction,
                    coulomb_friction: axis.coulomb_friction,
                    max_torque: max_force,
                    substeps: SUBSTEPS,
                    travel,
                },
                dt,
            )?),
        })
    }

    /// One control period from (`x`, `v`) with the motor and the person's force held.
    fn step(&self, x: f64, v: f64, motor: f64, external: f64) -> (f64, f64) {
        match self {
            Self::Linear(p) => {
                let mut s = LinearAxisState {
                    position: x,
                    velocity: v,
                };
                p.step(&mut s, motor, external);
                (s.position, s.velocity)
            }
            Self::Revolute(p) => {
                let mut s = RevoluteJointState {
                    angle: x,
                    velocity: v,
                };
                p.step(&mut s, motor, external);
                (s.angle, s.velocity)
            }
        }
    }
}

/// True state of the simulated mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    /// Positions, m or rad.
    pub position: [f64; MAX_DOF],
    /// Velocities.
    pub velocity: [f64; MAX_DOF],
    /// Simulated time, s.
    pub time: f64,
}

/// The seed of the arm's accelerometer noise (its own stream: the robot's sensor noise is
/// unchanged by whether an arm is modelled).
const ARM_SEED: u64 = 0x4152_4d53;

/// The simulated robot.
pub struct SimulatedRobot {
    profile: DeviceProfile,
    dt: f64,
    axes: [Option<AxisPlant>; MAX_DOF],
    state: RobotState,
    command: ActuatorCommand,
    rng: ChaCha8Rng,
    patient: Option<VirtualPatient>,
    /// Force a person applies directly (mouse drag in the app), N or N·m, added to the patient's.
    pub external_force: [f64; MAX_DOF],
    attached: bool,
    faults: Faults,
    last_handle_force: [f64; MAX_DOF],
    /// A wire-driven device's wires and the limb weight they carry (N), and the last tensions.
    wires: Option<(WireModel, f64)>,
    tensions: [f64; MAX_WIRES],
    /// The simulated EMG of the patient's muscles, if a montage was given; its source until
    /// [`Device::start_emg`] hands it out, and whether it started.
    emg: Option<SimulatedEmg>,
    /// The virtual patient's arm and the accelerometer on it (a patient on an end-effector).
    arm: Option<PatientArm>,
}

struct SimulatedEmg {
    model: SurfaceEmg,
    montage: EmgMontage,
    source: Option<EmgSource>,
    started: bool,
}

#[derive(Debug, Clone, Copy, Default)]
struct Faults {
    nan: Option<usize>,
    stuck: Option<(usize, f64)>,
    dropout: bool,
    spike: Option<(usize, f64)>,
    stop_button: bool,
    user_button: bool,
}

impl SimulatedRobot {
    /// Builds the robot at its home position for a control period `dt` (s), with a seed for the
    /// sensor noise.
    pub fn new(profile: DeviceProfile, dt: f64, seed: u64) -> Result<Self, super::PlantError> {
        let mut axes = [None; MAX_DOF];
        let mut state = RobotState::default();
        let profile_kinematics = profile.kinematics.clone();
        // A wire-driven device's axes are moved by its wires (whose own limits the wire model
        // applies), not by an actuator per axis: their plants do not saturate.
        let wire_driven = profile.is_wire_driven();
        for (i, a) in profile.axes.iter().enumerate().take(MAX_DOF) {
            let max_force = if wire_driven {
                f64::MAX
            } else {
                a.max_actuator_force
            };
            axes[i] = Some(AxisPlant::new(a, dt, max_force)?);
            state.position[i] = a.home;
        }
        Ok(Self {
            profile,
            dt,
            axes,
            state,
            command: ActuatorCommand::default(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            patient: None,
            external_force: [0.0; MAX_DOF],
            attached: true,
            faults: Faults::default(),
            last_handle_force: [0.0; MAX_DOF],
            wires: match &profile_kinematics {
                KinematicsProfile::WireDriven {
                    anchors,
                    pretension,
                    max_tension,
                    limb_weight,
                } => Some((
                    WireModel::new(anchors, *pretension, *max_tension),
                    *limb_weight,
                )),
                _ => None,
            },
            tensions: [0.0; MAX_WIRES],
            emg: None,
            arm: None,
        })
    }

    /// Electrodes over the patient's muscles: the robot produces their EMG (`sim::emg`'s model,
    /// from the virtual patient's effort; the noise floor alone without a patient) once the
    /// loop starts it. `seed` seeds the signal.
    pub fn with_emg(mut self, montage: EmgMontage, seed: u64) -> Result<Self, EmgError> {
        montage.validate("emg")?;
        montage.check_axes(self.profile.dof(), "emg")?;
        let (model, source) = SurfaceEmg::new(&montage, seed);
        self.emg = Some(SimulatedEmg {
            model,
            montage,
            source: Some(source),
            started: false,
        });
        Ok(self)
    }

    /// Produces the EMG due by now from the patient's effort this tick.
    fn advance_emg(&mut self) {
        let Some(emg) = self.emg.as_mut().filter(|e| e.started) else {
            return;
        };
        let mut effort = [AxisEffort::default(); MAX_DOF];
        let (mut co, mut fatigue) = (0.0, 1.0);
        if let Some(p) = self.patient.as_ref() {
            for (e, f) in effort.iter_mut().zip(p.active_force()) {
                *e = AxisEffort {
                    active_force: *f,
                    max_positive: p.max_voluntary_force(true),
                    max_negative: p.max_voluntary_force(false),
                };
            }
            co = p.params().co_activation;
            fatigue = p.fatigue_factor();
        }
        emg.model.advance(self.state.time, &effort, co, fatigue);
    }

    /// The wire tensions of the last write, N (a wire-driven device; zeros otherwise).
    pub fn wire_tensions(&self) -> &[f64] {
        let n = self.wires.as_ref().map_or(0, |(w, _)| w.count());
        &self.tensions[..n]
    }

    /// Puts a virtual patient on the handle.
    pub fn with_patient(mut self, patient: VirtualPatient) -> Self {
        self.patient = Some(patient);
        // On an end-effector (the hand on a Cartesian handle) the patient's arm is modelled too,
        // with an accelerometer on the upper arm; the defaults cannot fail their checks.
        if self.profile.holds_hand_at_a_point() {
            self.arm = PatientArm::new(PatientArmParams::default(), ARM_SEED).ok();
        }
        self
    }

    /// The patient's arm with these parameters (an end-effector with a patient), or none.
    pub fn with_patient_arm(
        mut self,
        params: Option<PatientArmParams>,
    ) -> Result<Self, rehab_physics::ParameterError> {
        self.arm = match params {
            Some(p) => Some(PatientArm::new(p, ARM_SEED)?),
            None => None,
        };
        Ok(self)
    }

    /// The virtual patient, if any (to give it targets).
    pub fn patient_mut(&mut self) -> Option<&mut VirtualPatient> {
        self.patient.as_mut()
    }

    /// True mechanical state (for tests; the loop sees only [`SensorReading`]s).
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// Whether the limb is attached.
    pub fn attached(&self) -> bool {
        self.attached
    }

    /// Injects a fault from now on (a spike affects one reading).
    pub fn inject(&mut self, fault: SimFault) {
        let quantised = |s: &Self, axis: usize| {
            s.quantise(axis, s.state.position.get(axis).copied().unwrap_or(0.0))
        };
        match fault {
            SimFault::NanPosition { axis } => self.faults.nan = Some(axis),
            SimFault::StuckEncoder { axis } => {
                self.faults.stuck = Some((axis, quantised(self, axis)))
            }
            SimFault::Dropout => self.faults.dropout = true,
            SimFault::Spike { axis, jump } => self.faults.spike = Some((axis, jump)),
            SimFault::Detach => self.attached = false,
            SimFault::StopButton => self.faults.stop_button = true,
            SimFault::UserButton(pressed) => self.faults.user_button = pressed,
        }
    }

    /// Clears injected faults and re-attaches the limb.
    pub fn clear_faults(&mut self) {
        self.faults = Faults::default();
        self.attached = true;
    }

    fn quantise(&self, axis: usize, x: f64) -> f64 {
        let res = self
            .profile
            .axes
            .get(axis)
            .map_or(1e-6, |a| a.encoder_resolution);
        (x / res).round() * res
    }

    fn gaussian(&mut self) -> f64 {
        use rand::RngExt;
        // Box–Muller from two uniforms in (0, 1].
        let u1: f64 = 1.0 - self.rng.random::<f64>();
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// The force the person applies to the handle this tick: the virtual patient's plus any
    /// external force; nothing once detached.
    fn handle_force(&mut self) -> [f64; MAX_DOF] {
        let mut f = self.external_force;
        if let Some(patient) = self.patient.as_mut() {
            let input = PatientInput {
                time: self.state.time,
                position: self.state.position,
                velocity: self.state.velocity,
            };
            let pf = patient.force(&input);
            for (a, b) in f.iter_mut().zip(pf.iter()) {
                *a += b;
            }
        }
        if !self.attached {
            return [0.0; MAX_DOF];
        }
        f
    }
}

impl Device for SimulatedRobot {
    fn profile(&self) -> &DeviceProfile {
        &self.profile
    }

    fn emg_montage(&self) -> Option<&EmgMontage> {
        self.emg.as_ref().map(|e| &e.montage)
    }

    fn start_emg(&mut self) -> Result<Option<EmgSource>, DriverError> {
        let time = self.state.time;
        let Some(emg) = self.emg.as_mut() else {
            return Ok(None);
        };
        emg.model.restart_at(time);
        emg.started = true;
        Ok(emg.source.take())
    }

    fn read(&mut self) -> Result<SensorReading, DriverError> {
        if self.faults.dropout {
            return Err(DriverError::Dropout);
        }
        let dof = self.profile.dof();
        let handle = self.handle_force();
        self.last_handle_force = handle;
        self.advance_emg();
        // Breakaway: a pull above the attachment's strength detaches the limb (a wire-driven
        // device's magnets: any wire's tension above it).
        let breakaway = self.profile.safety.breakaway_force;
        let pull = match &self.wires {
            Some(_) => self.tensions.iter().copied().fold(0.0, f64::max),
            None => handle.iter().map(|x| x * x).sum::<f64>().sqrt(),
        };
        if self.profile.safety.presence_sensor && breakaway > 0.0 && pull > breakaway {
            self.attached = false;
        }
        let dt = self.dt;
        let (time, p) = (self.state.time, self.state.position);
        let upper_arm_acceleration = self
            .arm
            .as_mut()
            .map(|arm| arm.step([p[0], p[1], p[2]], time, dt));
        let mut reading = SensorReading {
            upper_arm_acceleration,
            limb_present: !self.profile.safety.presence_sensor || self.attached,
            stop_button: self.faults.stop_button,
            user_button: self.faults.user_button,
            ..SensorReading::default()
        };
        for i in 0..dof {
            reading.position[i] = self.quantise(i, self.state.position[i]);
            let noise = self.profile.axes[i].force_noise;
            reading.force[i] = self.last_handle_force[i] + noise * self.gaussian();
        }
        if let Some((axis, x)) = self.faults.stuck
            && let Some(p) = reading.position.get_mut(axis)
        {
            *p = x;
        }
        if let Some((axis, jump)) = self.faults.spike.take()
            && let Some(p) = reading.position.get_mut(axis)
        {
            *p += jump;
        }
        if let Some(axis) = self.faults.nan
            && let Some(p) = reading.position.get_mut(axis)
        {
            *p = f64::NAN;
        }
        Ok(reading)
    }

    fn write(&mut self, command: &ActuatorCommand) -> Result<(), DriverError> {
        self.command = *command;
        let mut handle = self.last_handle_force;
        let mut motors = [0.0; MAX_DOF];
        for (i, axis) in self.profile.axes.iter().enumerate().take(MAX_DOF) {
            motors[i] = if command.enabled && command.force[i].is_finite() {
                command.force[i].clamp(-axis.max_actuator_force, axis.max_actuator_force)
            } else {
                0.0
            };
        }
        if let Some((wires, weight)) = &self.wires {
            // The wires carry the limb's weight and the commanded force, pulling only; the weight
            // itself acts on the cuff (through the limb) whether the motors run or not.
            let p = [
                self.state.position[0],
                self.state.position[1],
                self.state.position[2],
            ];
            let wanted = if command.enabled {
                [motors[0], motors[1], motors[2] + weight]
            } else {
                // Disabled, the winches brake: the wires carry the arm and nothing more.
                [0.0, 0.0, *weight]
            };
            let rendered = wires.distribute(p, wanted, &mut self.tensions);
            motors[..3].copy_from_slice(&rendered);
            if self.attached {
                handle[2] -= weight;
            }
        }
        for (i, plant) in self.axes.iter().enumerate() {
            let Some(plant) = plant else {
                continue;
            };
            (self.state.position[i], self.state.velocity[i]) = plant.step(
                self.state.position[i],
                self.state.velocity[i],
                motors[i],
                handle[i],
            );
        }
        self.state.time += self.dt;
        Ok(())
    }

    fn arm_truth(&self) -> Option<ArmTruth> {
        self.arm.as_ref().map(PatientArm::truth)
    }

    fn set_patient_target(&mut self, target: &[f64; MAX_DOF], movement_time: Option<f64>) -> bool {
        let (time, position) = (self.state.time, self.state.position);
        match self.patient.as_mut() {
            Some(p) => {
                p.set_target(time, &position, target, movement_time);
                true
            }
            None => false,
        }
    }

    fn inject_fault(&mut self, fault: SimFault) -> bool {
        self.inject(fault);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::default_profile_dir;
    use rehab_physics::{DiscreteSecondOrder, Discretisation};

    /// The robot's axes, now the plants the physics reproductions and `rehab check` test
    /// (`LinearAxisPlant`, `RevoluteJointPlant`), integrate bit for bit what its own per-axis
    /// loop did before (second order per sub-step with gravity on rotary links, smoothed Coulomb
    /// friction and inelastic hard stops, written out here): 3 s of a motor force that drives each
    /// axis into its ends.
    #[test]
    fn the_plants_integrate_what_the_robot_integrated() {
        let dt = 1e-3;
        for name in ["bedside", "wrist", "planar"] {
            let profile = DeviceProfile::find(name, &default_profile_dir()).unwrap();
            let mut robot = SimulatedRobot::new(profile.clone(), dt, 7).unwrap();
            let mut state: Vec<(f64, f64)> = profile.axes.iter().map(|a| (a.home, 0.0)).collect();
            let mut stops = vec![false; profile.axes.len()];
            for tick in 0..3000 {
                let t = f64::from(tick) * dt;
                let mut command = ActuatorCommand {
                    force: [0.0; MAX_DOF],
                    enabled: true,
                };
                for (i, a) in profile.axes.iter().enumerate() {
                    command.force[i] = 0.8 * a.max_actuator_force * (2.0 * t).sin();
                }
                robot.write(&command).unwrap();
                for (i, a) in profile.axes.iter().enumerate() {
                    let discrete = DiscreteSecondOrder::new(
                        a.mass,
                        a.viscous_friction,
                        0.0,
                        dt / f64::from(SUBSTEPS),
                        Discretisation::ExactZeroOrderHold,
                    )
                    .unwrap();
                    let (mut x, mut v) = state[i];
                    for _ in 0..SUBSTEPS {
                        let gravity = match a.kind {
                            AxisKind::Rotary => a.gravity_load * x.sin(),
                            AxisKind::Linear => 0.0,
                        };
                        let friction = a.coulomb_friction * (v / 1e-3).tanh();
                        (x, v) = discrete.step(x, v, command.force[i] - gravity - friction);
                        if x < a.min_position {
                            (x, v) = (a.min_position, v.max(0.0));
                        } else if x > a.max_position {
                            (x, v) = (a.max_position, v.min(0.0));
                        }
                    }
                    state[i] = (x, v);
                    stops[i] |= x == a.min_position || x == a.max_position;
                    assert_eq!(
                        robot.state().position[i].to_bits(),
                        x.to_bits(),
                        "{name} {i}"
                    );
                    assert_eq!(
                        robot.state().velocity[i].to_bits(),
                        v.to_bits(),
                        "{name} {i}"
                    );
                }
            }
            assert!(
                stops.iter().all(|&s| s),
                "{name}: every axis reached a stop"
            );
        }
    }
}
