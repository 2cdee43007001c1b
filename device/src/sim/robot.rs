//! A simulated robot built from a [`DeviceProfile`]: per-axis rigid-body dynamics with actuator
//! limits, viscous and Coulomb friction, gravity on rotary links and hard stops, sub-stepped
//! inside each control period; an encoder with the profile's resolution; a force sensor with
//! seeded Gaussian noise; a presence sensor with a breakaway force; and fault injection.
//!
//! Axes are decoupled (each its own mass or inertia); for the ELISE arm that is an approximation of
//! the configuration-dependent inertia, noted in its profile.

use super::wires::{MAX_WIRES, WireModel};
use crate::driver::{ActuatorCommand, Device, DriverError, SensorReading, SimFault};
use crate::patient::{PatientInput, VirtualPatient};
use crate::profile::{AxisKind, DeviceProfile, KinematicsProfile, MAX_DOF};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rehab_physics::{DiscreteSecondOrder, Discretisation};

/// Sub-steps of the dynamics per control period.
const SUBSTEPS: u32 = 10;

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

/// The simulated robot.
pub struct SimulatedRobot {
    profile: DeviceProfile,
    dt: f64,
    axes: [Option<DiscreteSecondOrder>; MAX_DOF],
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
        for (i, a) in profile.axes.iter().enumerate().take(MAX_DOF) {
            axes[i] = Some(DiscreteSecondOrder::new(
                a.mass,
                a.viscous_friction,
                0.0,
                dt / f64::from(SUBSTEPS),
                Discretisation::ExactZeroOrderHold,
            )?);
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
        })
    }

    /// The wire tensions of the last write, N (a wire-driven device; zeros otherwise).
    pub fn wire_tensions(&self) -> &[f64] {
        let n = self.wires.as_ref().map_or(0, |(w, _)| w.count());
        &self.tensions[..n]
    }

    /// Puts a virtual patient on the handle.
    pub fn with_patient(mut self, patient: VirtualPatient) -> Self {
        self.patient = Some(patient);
        self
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

    fn read(&mut self) -> Result<SensorReading, DriverError> {
        if self.faults.dropout {
            return Err(DriverError::Dropout);
        }
        let dof = self.profile.dof();
        let handle = self.handle_force();
        self.last_handle_force = handle;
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
        let mut reading = SensorReading {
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
        for (i, axis) in self.profile.axes.iter().enumerate().take(MAX_DOF) {
            let Some(discrete) = self.axes[i] else {
                continue;
            };
            let motor = motors[i];
            let (mut x, mut v) = (self.state.position[i], self.state.velocity[i]);
            for _ in 0..SUBSTEPS {
                let gravity = match axis.kind {
                    AxisKind::Rotary => axis.gravity_load * x.sin(),
                    AxisKind::Linear => 0.0,
                };
                // Coulomb friction, smoothed over 1 mm/s (or 1 mrad/s).
                let friction = axis.coulomb_friction * (v / 1e-3).tanh();
                (x, v) = discrete.step(x, v, motor + handle[i] - gravity - friction);
                // Hard stops: an inelastic end of travel.
                if x < axis.min_position {
                    x = axis.min_position;
                    v = v.max(0.0);
                } else if x > axis.max_position {
                    x = axis.max_position;
                    v = v.min(0.0);
                }
            }
            self.state.position[i] = x;
            self.state.velocity[i] = v;
        }
        self.state.time += self.dt;
        Ok(())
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
