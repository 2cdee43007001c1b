//! A profile checked when it is read: every field within its documented range (naming the file
//! and the field), the axes, the kinematics and the safety limits consistent with each other.

use super::*;
use rehab_physics::OutOfRange;

impl DeviceProfile {
    /// Checks every field of the profile read from `path` (named in the error).
    pub(super) fn validate(&self, path: &Path) -> Result<(), ProfileError> {
        let invalid = |field: String, message: String| ProfileError::Invalid {
            path: path.to_owned(),
            field,
            message,
        };
        // The one range check; the profile's own words (what its users have read since the first
        // profiles).
        let positive = |field: &str, v: f64| {
            OutOfRange::check_positive("", v, f64::INFINITY, "")
                .map(|_| ())
                .map_err(|_| {
                    invalid(
                        field.to_owned(),
                        format!("must be a positive number, got {v}"),
                    )
                })
        };
        let non_negative = |field: &str, v: f64| {
            OutOfRange::check("", v, 0.0, f64::INFINITY, "")
                .map(|_| ())
                .map_err(|_| invalid(field.to_owned(), format!("must be ≥ 0, got {v}")))
        };
        if self.axes.is_empty() || self.axes.len() > MAX_DOF {
            return Err(invalid(
                "axes".into(),
                format!("need 1 to {MAX_DOF} axes, got {}", self.axes.len()),
            ));
        }
        OutOfRange::check("rate_hz", self.rate_hz, 100.0, 10_000.0, "Hz").map_err(|_| {
            invalid(
                "rate_hz".into(),
                format!("expected 100 to 10000 Hz, got {}", self.rate_hz),
            )
        })?;
        for (i, a) in self.axes.iter().enumerate() {
            let f = |name: &str| format!("axes[{i}].{name}");
            positive(&f("mass"), a.mass)?;
            non_negative(&f("viscous_friction"), a.viscous_friction)?;
            non_negative(&f("coulomb_friction"), a.coulomb_friction)?;
            non_negative(&f("gravity_load"), a.gravity_load)?;
            positive(&f("max_actuator_force"), a.max_actuator_force)?;
            positive(&f("encoder_resolution"), a.encoder_resolution)?;
            non_negative(&f("force_noise"), a.force_noise)?;
            non_negative(&f("soft_boundary"), a.soft_boundary)?;
            if !(a.min_position.is_finite()
                && a.max_position.is_finite()
                && a.min_position < a.max_position)
            {
                return Err(invalid(
                    f("min_position"),
                    format!(
                        "need finite min_position < max_position, got [{}, {}]",
                        a.min_position, a.max_position
                    ),
                ));
            }
            if 2.0 * a.soft_boundary >= a.max_position - a.min_position {
                return Err(invalid(
                    f("soft_boundary"),
                    format!("{} leaves no free travel", a.soft_boundary),
                ));
            }
            if !(a.home.is_finite()
                && a.home >= a.min_position + a.soft_boundary
                && a.home <= a.max_position - a.soft_boundary)
            {
                return Err(invalid(
                    f("home"),
                    format!("{} is not inside the free travel", a.home),
                ));
            }
            let pd = self.axis_pd(i);
            positive(&f("pd_p"), pd.p)?;
            non_negative(&f("pd_d"), pd.d)?;
        }
        // The PD at the profile's rate must be stable on each axis' mass (sampled PD: d·T/m and
        // p·T²/m); the loop checks it again at the rate it actually runs (`check_rate`).
        if let Err(e) = self.check_rate(self.rate_hz) {
            return Err(invalid(format!("axes[{}].pd_d", e.axis), e.to_string()));
        }
        for (i, a) in self.axes.iter().enumerate() {
            let f = |name: &str| format!("axes[{i}].{name}");
            if a.gravity_load > 0.0 && a.kind == AxisKind::Linear {
                return Err(invalid(
                    f("gravity_load"),
                    "only rotary axes carry a gravity load".into(),
                ));
            }
        }
        let c = &self.control;
        positive("control.admittance_mass", c.admittance_mass)?;
        non_negative("control.admittance_damping", c.admittance_damping)?;
        non_negative("control.admittance_stiffness", c.admittance_stiffness)?;
        positive("control.pd_p", c.pd_p)?;
        non_negative("control.pd_d", c.pd_d)?;
        non_negative("control.coupling_stiffness", c.coupling_stiffness)?;
        non_negative("control.coupling_damping", c.coupling_damping)?;
        let g = &self.gain_limits;
        positive(
            "gain_limits.max_coupling_stiffness",
            g.max_coupling_stiffness,
        )?;
        positive("gain_limits.max_coupling_damping", g.max_coupling_damping)?;
        // The default gains must lie inside the profile's own bounds.
        self.device_limits()
            .check(&AdmittanceConfig {
                mass: c.admittance_mass,
                damping: c.admittance_damping,
                stiffness: c.admittance_stiffness,
                max_velocity: g.max_velocity,
                max_force: g.max_force,
            })
            .map_err(|e| invalid("control".into(), e.to_string()))?;
        if c.coupling_stiffness > g.max_coupling_stiffness
            || c.coupling_damping > g.max_coupling_damping
        {
            return Err(invalid(
                "control.coupling_stiffness".into(),
                "default coupling exceeds gain_limits".into(),
            ));
        }
        let s = &self.safety;
        // Upper bounds: a safety threshold that can never trip is no threshold. Forces and speeds
        // past what a person can exert at the bedside, a watchdog slower than a reaction, a spike
        // threshold larger than a tenth of the shortest travel are refused.
        let shortest_travel = self
            .axes
            .iter()
            .map(|a| a.max_position - a.min_position)
            .fold(f64::INFINITY, f64::min);
        for (field, value, max, why) in [
            ("safety.max_force", s.max_force, MAX_SAFETY_FORCE, "N (N·m)"),
            (
                "safety.max_velocity",
                s.max_velocity,
                MAX_SAFETY_VELOCITY,
                "m/s (rad/s)",
            ),
            (
                "safety.watchdog_timeout",
                s.watchdog_timeout,
                MAX_WATCHDOG_TIMEOUT,
                "s",
            ),
            ("safety.coupling_fade", s.coupling_fade, 1.0, "s"),
            (
                "safety.stop_deceleration",
                s.stop_deceleration,
                100.0,
                "m/s² (rad/s²)",
            ),
            ("safety.stuck_time", s.stuck_time, 5.0, "s"),
            (
                "safety.spike_threshold",
                s.spike_threshold,
                0.1 * shortest_travel,
                "m (rad): a tenth of the shortest axis travel",
            ),
        ] {
            if value > max {
                return Err(invalid(
                    field.to_owned(),
                    format!("{value} is above the largest allowed, {max} {why}"),
                ));
            }
        }
        positive("safety.max_force", s.max_force)?;
        positive("safety.max_velocity", s.max_velocity)?;
        positive("safety.watchdog_timeout", s.watchdog_timeout)?;
        positive("safety.coupling_fade", s.coupling_fade)?;
        non_negative("safety.proxy_extrapolation", s.proxy_extrapolation)?;
        if s.proxy_extrapolation >= s.watchdog_timeout {
            return Err(invalid(
                "safety.proxy_extrapolation".into(),
                format!(
                    "{} s must be shorter than watchdog_timeout {} s",
                    s.proxy_extrapolation, s.watchdog_timeout
                ),
            ));
        }
        positive("safety.stop_deceleration", s.stop_deceleration)?;
        positive("safety.hold_damping", s.hold_damping)?;
        non_negative("safety.boundary_stiffness", s.boundary_stiffness)?;
        non_negative("safety.breakaway_force", s.breakaway_force)?;
        positive("safety.spike_threshold", s.spike_threshold)?;
        positive("safety.stuck_time", s.stuck_time)?;
        positive("safety.stuck_force", s.stuck_force)?;
        positive(
            "control.tracking_tolerance",
            self.control.tracking_tolerance,
        )?;
        if let KinematicsProfile::WireDriven {
            anchors,
            pretension,
            max_tension,
            limb_weight,
        } = &self.kinematics
        {
            if self.axes.len() != 3 || self.axes.iter().any(|a| a.kind != AxisKind::Linear) {
                return Err(invalid(
                    "kinematics".into(),
                    "a wire-driven device has three linear (x, y, z) axes".into(),
                ));
            }
            if anchors.len() < 3 || anchors.iter().flatten().any(|c| !c.is_finite()) {
                return Err(invalid(
                    "kinematics.anchors".into(),
                    format!(
                        "{} anchors: three or more finite points are needed",
                        anchors.len()
                    ),
                ));
            }
            non_negative("kinematics.pretension", *pretension)?;
            non_negative("kinematics.limb_weight", *limb_weight)?;
            if !(max_tension.is_finite() && *max_tension > *pretension) {
                return Err(invalid(
                    "kinematics.max_tension".into(),
                    format!("{max_tension} N must exceed the pretension {pretension} N"),
                ));
            }
        }
        if let KinematicsProfile::PlanarSerial { link_lengths } = &self.kinematics {
            if link_lengths.len() != self.axes.len() {
                return Err(invalid(
                    "kinematics.link_lengths".into(),
                    format!(
                        "{} lengths for {} axes",
                        link_lengths.len(),
                        self.axes.len()
                    ),
                ));
            }
            for (i, l) in link_lengths.iter().enumerate() {
                positive(&format!("kinematics.link_lengths[{i}]"), *l)?;
            }
            if self.axes.iter().any(|a| a.kind != AxisKind::Rotary) {
                return Err(invalid(
                    "kinematics".into(),
                    "a planar serial arm has rotary axes only".into(),
                ));
            }
        }
        Ok(())
    }
}
