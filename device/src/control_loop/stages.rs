//! [`ControlLoop::tick`] in its stages, in the order they run: read and check the sensors, the
//! references (watchdog, coupling fade), the environment force (coupling, contact planes,
//! passivity, assistance, force limit), the soft boundary, the safety checks on the interaction,
//! the model for the safety state, the actuator command, the published sample. Each stage is a
//! method of the loop's own state, with no clock, no I/O and no allocation.

use super::{
    ControlLoop, DROPOUT_LIMIT, MAX_PLANES, SafetyCause, SafetyState, StateSample, VELOCITY_CUTOFF,
};
use crate::driver::{ActuatorCommand, DriverError, SensorReading};
use crate::profile::{AxisKind, MAX_DOF};
use rehab_physics::limits::limit_force;
use rehab_physics::{DeadBandAssistance, DeadBandParams, PassivityState};

/// A force or position per axis (units of the axes).
type Axes = [f64; MAX_DOF];

impl ControlLoop {
    /// One tick. `reading` is this tick's sensor read; returns what to write to the actuators and
    /// the sample to publish.
    pub fn tick(
        &mut self,
        reading: Result<SensorReading, DriverError>,
    ) -> (ActuatorCommand, StateSample) {
        let now = self.time;
        let upper_arm_acceleration = reading
            .as_ref()
            .ok()
            .and_then(|r| r.upper_arm_acceleration)
            .filter(|a| a.is_finite());
        // 1. Sensors.
        let measured_force = self.read_sensors(reading, now);
        // 2. References.
        let proxy_age = self.update_references(now);
        // 3. Control: the environment force, the boundary.
        let (environment, proxy_sequence) = self.environment_force(proxy_age, now);
        let boundary = self.boundary_force();
        // 4. Safety on the interaction.
        let speed = self.check_interaction(&measured_force);
        // 5. The model for this state, the actuators.
        self.step_model(&measured_force, &environment, &boundary, speed, now);
        let command = self.actuator_command();
        // 6. Publish.
        let sample = StateSample {
            sequence: self.sequence,
            time: now,
            position: self.position,
            velocity: self.velocity,
            measured_force,
            rendered_force: environment,
            motor_force: command.force,
            safety: self.state,
            cause: self.cause,
            coupling_gain: self.coupling_gain,
            proxy_age,
            proxy_sequence,
            upper_arm_acceleration,
            arm_truth: None,
        };
        self.sequence += 1;
        self.time += self.dt;
        (command, sample)
    }

    /// Stage 1: takes the reading (or the driver's error) and checks it — NaN, spikes, a stuck
    /// encoder, dropouts, presence, the stop button, the limit switch; returns the measured force.
    fn read_sensors(&mut self, reading: Result<SensorReading, DriverError>, now: f64) -> Axes {
        let mut measured_force = [0.0; MAX_DOF];
        let r = match reading {
            Err(DriverError::ConnectionLost(_)) => {
                self.fault(SafetyCause::ConnectionLost);
                return measured_force;
            }
            Err(DriverError::Timeout(_)) => {
                self.fault(SafetyCause::RequestTimeout);
                return measured_force;
            }
            Err(DriverError::OutOfRange(_)) => {
                self.fault(SafetyCause::SensorOutOfRange);
                return measured_force;
            }
            Err(DriverError::Dropout | DriverError::Hardware(_)) => {
                self.counters.dropouts += 1;
                self.consecutive_dropouts += 1;
                if self.consecutive_dropouts >= DROPOUT_LIMIT {
                    self.fault(SafetyCause::SensorDropout);
                }
                return measured_force;
            }
            Ok(r) => r,
        };
        self.consecutive_dropouts = 0;
        let dof = self.dof;
        let finite = r
            .position
            .iter()
            .take(dof)
            .chain(r.force.iter().take(dof))
            .all(|x| x.is_finite());
        if !finite {
            self.fault(SafetyCause::SensorNotFinite);
            return measured_force;
        }
        for i in 0..dof {
            if !self.read_axis(i, r.position[i], now) {
                break;
            }
            measured_force[i] = r.force[i];
        }
        if !self.initialised {
            self.initialised = true;
            self.sync_model_to_measurement();
        }
        if !r.limb_present {
            self.stop(SafetyCause::PresenceLost);
        }
        if r.stop_button {
            self.stop(SafetyCause::StopButton);
        }
        if r.limit_switch {
            self.fault(SafetyCause::LimitSwitch);
        }
        measured_force
    }

    /// One axis's encoder reading `x`: the spike check, the filtered velocity, the stuck-encoder
    /// check. Returns `false` on a spike (the fault is latched and the axis is not updated).
    fn read_axis(&mut self, i: usize, x: f64, now: f64) -> bool {
        let dt = self.dt;
        let safety = self.profile.safety;
        let alpha = (-std::f64::consts::TAU * VELOCITY_CUTOFF * dt).exp();
        // A late read (a stalled DAQ link) may legitimately have moved further: allow the largest
        // speed over the extra time.
        let allowed =
            safety.spike_threshold + safety.max_velocity * (self.read_interval - dt).max(0.0);
        if self.initialised && (x - self.reading[i]).abs() > allowed {
            self.fault(SafetyCause::SensorSpike);
            return false;
        }
        let raw_v = if self.initialised {
            (x - self.reading[i]) / dt
        } else {
            0.0
        };
        self.velocity[i] = alpha * self.velocity[i] + (1.0 - alpha) * raw_v;
        // Stuck encoder: the motor pushes hard, the model moves away, no count changes.
        let axis = &self.profile.axes[i];
        let pushing = self.motor[i].abs() > safety.stuck_force
            && (self.model[i].position - x).abs() > 20.0 * axis.encoder_resolution;
        if pushing && self.initialised && x == self.reading[i] {
            let since = self.stuck_since[i].get_or_insert((now, x)).0;
            if now - since >= safety.stuck_time {
                self.fault(SafetyCause::EncoderStuck);
            }
        } else {
            self.stuck_since[i] = None;
        }
        self.reading[i] = x;
        self.position[i] = x + self.velocity[i] * self.sensing_delay;
        true
    }

    /// Stage 2: the watchdog, and the coupling fade toward 1 while armed with a fresh command
    /// (toward 0 otherwise); returns the proxy command's age, s.
    fn update_references(&mut self, now: f64) -> f64 {
        let safety = self.profile.safety;
        if self.state == SafetyState::Armed && now - self.last_alive > safety.watchdog_timeout {
            self.enter(SafetyState::Idle, SafetyCause::Watchdog);
        }
        let proxy_age = self.proxy.map_or(f64::INFINITY, |(t, _)| now - t);
        let assistance_age = self.assistance.map_or(f64::INFINITY, |(t, _)| now - t);
        // The coupling (and assistance) render while either command is fresh.
        let fresh = proxy_age.min(assistance_age) <= safety.watchdog_timeout;
        let target_gain = if self.state == SafetyState::Armed && fresh {
            1.0
        } else {
            0.0
        };
        let ramp = self.dt / safety.coupling_fade;
        if target_gain > self.coupling_gain {
            self.coupling_gain = (self.coupling_gain + ramp).min(1.0);
        } else if target_gain < self.coupling_gain {
            self.coupling_gain = (self.coupling_gain - ramp).max(0.0);
        }
        proxy_age
    }

    /// Stage 3: the environment force at the device's fresh position — the coupling to the proxy
    /// and its contact planes through the passivity controller, plus the assistance — within the
    /// force limit; with the proxy command's sequence number.
    fn environment_force(&mut self, proxy_age: f64, now: f64) -> (Axes, u64) {
        let proxy_sequence = self.proxy.as_ref().map_or(0, |(_, p)| p.sequence);
        let mut environment = self.coupling_force(proxy_age);
        self.add_assistance(&mut environment, now);
        let limited = limit_force(environment, self.profile.safety.max_force);
        if limited.limited {
            self.counters.force_limited += 1;
        }
        (limited.value, proxy_sequence)
    }

    /// The coupling and plane forces. The passivity controller guards the coupling as a two-port
    /// (power F_c·(v_proxy − v_device), so a proxy the app moves counts as input) and the planes at
    /// the device port.
    fn coupling_force(&mut self, proxy_age: f64) -> Axes {
        let mut environment = [0.0; MAX_DOF];
        if self.coupling_gain == 0.0 {
            // Faded out: nothing rendered; the observers start afresh when the coupling returns.
            self.passivity_state = [PassivityState::default(); MAX_DOF];
            self.plane_passivity_state = [PassivityState::default(); MAX_DOF];
            self.previous_proxy_point = None;
            return environment;
        }
        let Some((_, p)) = &self.proxy else {
            return environment;
        };
        let (dof, dt) = (self.dof, self.dt);
        let lead = proxy_age.min(self.profile.safety.proxy_extrapolation);
        let mut point = [0.0; MAX_DOF];
        for i in 0..dof {
            point[i] = p.position[i] + p.velocity[i] * lead;
        }
        let previous = self.previous_proxy_point.unwrap_or(point);
        self.previous_proxy_point = Some(point);
        let gain = self.coupling_gain;
        let mut planes = [0.0; MAX_DOF];
        for plane in p.planes.iter().take(p.plane_count.min(MAX_PLANES)) {
            let along: f64 = (0..dof).map(|i| plane.normal[i] * self.position[i]).sum();
            let depth = plane.offset - along;
            if depth > 0.0 {
                for i in 0..dof {
                    planes[i] += plane.stiffness * depth * plane.normal[i];
                }
            }
        }
        let mut passivity_active = false;
        for i in 0..dof {
            let coupling = gain
                * (p.coupling_stiffness * (point[i] - self.position[i])
                    + p.coupling_damping * (p.velocity[i] - self.velocity[i]));
            let proxy_velocity = (point[i] - previous[i]) / dt;
            let relative = self.velocity[i] - proxy_velocity;
            let coupling = self
                .passivity
                .step(&mut self.passivity_state[i], relative, coupling);
            let plane = self.passivity.step(
                &mut self.plane_passivity_state[i],
                self.velocity[i],
                gain * planes[i],
            );
            passivity_active |= self.passivity_state[i].last_damping > 0.0
                || self.plane_passivity_state[i].last_damping > 0.0;
            environment[i] = coupling + plane;
        }
        if passivity_active {
            self.counters.passivity_active += 1;
        }
        environment
    }

    /// The game's dead-band assistance at the fresh position, about the extrapolated reference,
    /// added to `environment` (outside the passivity controller: it is meant to add energy).
    fn add_assistance(&mut self, environment: &mut Axes, now: f64) {
        let safety = self.profile.safety;
        let Some((received, a)) = &self.assistance else {
            self.assistance_previous = [None; MAX_DOF];
            return;
        };
        if self.coupling_gain <= 0.0 || now - received > safety.watchdog_timeout {
            self.assistance_previous = [None; MAX_DOF];
            return;
        }
        let lead = (now - received).min(safety.proxy_extrapolation);
        for i in 0..self.dof {
            let law = DeadBandAssistance::new(DeadBandParams {
                stiffness: a.stiffness,
                damping: a.damping,
                side_stiffness: a.side_stiffness[i],
                side_damping: a.damping,
                ..DeadBandParams::default()
            });
            if let Ok(law) = law {
                let x = self.position[i];
                let x_prev = self.assistance_previous[i].unwrap_or(x);
                let x_m = a.reference_position[i] + a.reference_velocity[i] * lead;
                let (f, _) =
                    law.evaluate(x, self.velocity[i], x_prev, x_m, a.start[i], a.target[i]);
                environment[i] += self.coupling_gain * f;
            }
            self.assistance_previous[i] = Some(self.position[i]);
        }
    }

    /// The soft boundary before each hard stop; past three quarters of it, a range-of-motion stop.
    fn boundary_force(&mut self) -> Axes {
        let safety = self.profile.safety;
        let mut boundary = [0.0; MAX_DOF];
        for i in 0..self.dof {
            let a = &self.profile.axes[i];
            let (lo, hi) = (
                a.min_position + a.soft_boundary,
                a.max_position - a.soft_boundary,
            );
            let x = self.position[i];
            let v = self.velocity[i];
            if x < lo {
                boundary[i] =
                    safety.boundary_stiffness * (lo - x) - safety.hold_damping * v.min(0.0);
            } else if x > hi {
                boundary[i] =
                    -safety.boundary_stiffness * (x - hi) - safety.hold_damping * v.max(0.0);
            }
            let trip = 0.75 * a.soft_boundary;
            if x < lo - trip || x > hi + trip {
                self.stop(SafetyCause::RangeOfMotion);
            }
        }
        boundary
    }

    /// Stage 4: the interaction force and the speed against their limits (a controlled stop);
    /// returns the speed, m/s.
    fn check_interaction(&mut self, measured_force: &Axes) -> f64 {
        let safety = self.profile.safety;
        let dof = self.dof;
        let force_norm = measured_force
            .iter()
            .take(dof)
            .map(|f| f * f)
            .sum::<f64>()
            .sqrt();
        if force_norm > safety.max_force {
            self.stop(SafetyCause::ForceLimit);
        }
        let speed = self
            .velocity
            .iter()
            .take(dof)
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        if speed > safety.max_velocity {
            self.stop(SafetyCause::VelocityLimit);
        }
        speed
    }

    /// Stage 5: the model for the safety state — the admittance model while armed, the controlled
    /// deceleration while stopping (then stopped), the handle's own position otherwise.
    fn step_model(
        &mut self,
        measured_force: &Axes,
        environment: &Axes,
        boundary: &Axes,
        speed: f64,
        now: f64,
    ) {
        let safety = self.profile.safety;
        let dt = self.dt;
        match self.state {
            SafetyState::Armed => {
                let v_max = self.profile.gain_limits.max_velocity;
                let mut reference = [0.0; MAX_DOF];
                for (ri, a) in reference.iter_mut().zip(self.profile.axes.iter()) {
                    *ri = a.home;
                }
                for i in 0..self.dof {
                    let input = measured_force[i] + environment[i] + boundary[i];
                    self.admittance
                        .step(&mut self.model[i], input, reference[i]);
                    self.model[i].velocity = self.model[i].velocity.clamp(-v_max, v_max);
                }
            }
            SafetyState::Stopping => {
                let dv = safety.stop_deceleration * dt;
                let mut at_rest = true;
                for m in self.model.iter_mut().take(self.dof) {
                    m.velocity -= m.velocity.signum() * m.velocity.abs().min(dv);
                    m.position += m.velocity * dt;
                    at_rest &= m.velocity == 0.0;
                }
                // At rest, or out of time: the amplifier goes off (a person still pushing must not
                // keep the motor powered).
                if (at_rest && speed < 0.01 * safety.max_velocity)
                    || now - self.stopping_since >= self.max_stop_time()
                {
                    self.state = SafetyState::Stopped;
                }
            }
            // Amplifier off: the model follows the handle, so arming starts where it is.
            SafetyState::Idle | SafetyState::Stopped | SafetyState::Fault => {
                self.sync_model_to_measurement()
            }
        }
    }

    /// Stage 5, the actuators: the outer PD toward the model plus gravity compensation, enabled
    /// only while armed or stopping (zero force and enable off otherwise).
    fn actuator_command(&mut self) -> ActuatorCommand {
        let enabled = matches!(self.state, SafetyState::Armed | SafetyState::Stopping);
        let mut command = ActuatorCommand {
            force: [0.0; MAX_DOF],
            enabled,
        };
        if enabled {
            for i in 0..self.dof {
                let a = &self.profile.axes[i];
                let gravity = match a.kind {
                    AxisKind::Rotary => a.gravity_load * self.position[i].sin(),
                    AxisKind::Linear => 0.0,
                };
                let pd = self.profile.axis_pd(i);
                command.force[i] =
                    pd.force(&self.model[i], self.position[i], self.velocity[i]) + gravity;
            }
        }
        self.motor = command.force;
        command
    }
}
