//! An exercise checked against the device it is about to run on, at Start: an exercise type's
//! own bounds (`rehab_games`) know nothing of the robot, so an isometric target of 100 N passes
//! them and would only trip the planar robot's 15 N force stop mid-session. Each activity says
//! what it asks of the robot (`Activity::demands`) and which axes it moves
//! (`Activity::axes_needed`); here the axes must exist with the right kind, its forces are held
//! below the device's force stop (`safety.max_force`), its speeds within the speed stop
//! (`safety.max_velocity`), its distances within the free travel along its direction and its
//! stiffnesses within `gain_limits.max_coupling_stiffness`; a plan is checked exercise by
//! exercise. The error names the parameter (or the axis), its value and the device's bound.

use rehab_device::profile::{AxisKind, DeviceProfile};
use rehab_games::activity::{Activity, AxisUse, Demand};
use rehab_games::exercise::Exercise;

/// Why an exercise cannot run on a device.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{game}.{field} = {value} {unit} is beyond what the device allows: {bound} (profile {profile})"
)]
pub struct ExerciseLimitError {
    /// The exercise type.
    pub game: &'static str,
    /// The parameter.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// The device's bound, in words.
    pub bound: String,
    /// The device profile.
    pub profile: String,
}

/// Why an exercise cannot start on a device: it needs an axis the device does not have, or asks
/// more than the device allows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExerciseRefusal {
    /// The activity moves an axis the device lacks (or has of the other kind).
    #[error(
        "{game} moves axis {axis} as a {needed} axis, but profile {profile} {has}: it suits {suits}"
    )]
    Axes {
        /// The activity.
        game: &'static str,
        /// The axis index.
        axis: usize,
        /// How the activity uses it.
        needed: AxisUse,
        /// What the device has there, in words.
        has: String,
        /// The device profile.
        profile: String,
        /// What kind of device the activity suits, in words.
        suits: String,
    },
    /// A parameter beyond the device's limits.
    #[error(transparent)]
    Limit(#[from] ExerciseLimitError),
}

/// Whether `activity` can move on `profile`'s axes: `Err` names the first axis it lacks.
pub fn check_axes(activity: &Activity, profile: &DeviceProfile) -> Result<(), ExerciseRefusal> {
    let needed = activity.axes_needed();
    for &(axis, use_) in &needed {
        let has = match profile.axes.get(axis) {
            None => Some(format!("has {} axes", profile.axes.len())),
            Some(a) => {
                let kind = match a.kind {
                    AxisKind::Linear => AxisUse::Linear,
                    AxisKind::Rotary => AxisUse::Rotary,
                };
                (kind != use_).then(|| format!("has a {kind} axis {} there", a.name))
            }
        };
        if let Some(has) = has {
            let suits = needed
                .iter()
                .map(|(i, u)| format!("axis {i} {u}"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(ExerciseRefusal::Axes {
                game: activity.name(),
                axis,
                needed: use_,
                has,
                profile: profile.name.clone(),
                suits: format!("a device with {suits}"),
            });
        }
    }
    Ok(())
}

/// Checks `exercise` against `profile` (a plan activity by activity; teaching sets nothing): its
/// axes first, then its limits.
pub fn check_exercise(exercise: &Exercise, profile: &DeviceProfile) -> Result<(), ExerciseRefusal> {
    let check = |a: &Activity| -> Result<(), ExerciseRefusal> {
        check_axes(a, profile)?;
        Ok(check_activity(a, profile)?)
    };
    match exercise {
        Exercise::Activity(a) => check(a),
        Exercise::Plan(p) => p.exercises.iter().try_for_each(check),
        Exercise::Teach(_) => Ok(()),
    }
}

/// Checks one game or exercise type against `profile`.
fn check_activity(activity: &Activity, profile: &DeviceProfile) -> Result<(), ExerciseLimitError> {
    let s = &profile.safety;
    // The free travel (between the soft boundaries) along a world direction: the first axis it
    // runs out of, m.
    let travel_along = |direction: [f64; 3]| {
        let norm = direction.iter().map(|d| d * d).sum::<f64>().sqrt();
        profile
            .axes
            .iter()
            .zip(direction)
            .filter(|(_, d)| *d != 0.0 && norm > 0.0)
            .map(|(a, d)| {
                (a.max_position - a.min_position - 2.0 * a.soft_boundary) / (d / norm).abs()
            })
            .fold(f64::INFINITY, f64::min)
    };
    // `within` is whether the value is inside the device's bound; `bound` says the bound in words.
    let check = |within: bool, game, field, value, unit, bound: String| {
        if within {
            Ok(())
        } else {
            Err(ExerciseLimitError {
                game,
                field,
                value,
                unit,
                bound,
                profile: profile.name.clone(),
            })
        }
    };
    let force = |game, field, value: f64| {
        let bound = format!("below the force stop of {} N", s.max_force);
        check(value < s.max_force, game, field, value, "N", bound)
    };
    let speed = |game, field, value: f64| {
        let bound = format!("at most the speed stop of {} m/s", s.max_velocity);
        check(value <= s.max_velocity, game, field, value, "m/s", bound)
    };
    let distance = |game, field, value: f64, direction: [f64; 3]| {
        let travel = travel_along(direction);
        let bound = format!("at most the free travel along its direction, {travel:.3} m");
        check(value <= travel, game, field, value, "m", bound)
    };
    let stiffness = |game, field, value: f64| {
        let max = profile.gain_limits.max_coupling_stiffness;
        check(
            value <= max,
            game,
            field,
            value,
            "N/m",
            format!("at most {max} N/m"),
        )
    };
    let game = activity.name();
    activity
        .demands()
        .into_iter()
        .try_for_each(|d| match d.amount {
            Demand::Force(v) => force(game, d.field, v),
            Demand::Speed(v) => speed(game, d.field, v),
            Demand::Distance(v, direction) => distance(game, d.field, v, direction),
            Demand::Stiffness(v) => stiffness(game, d.field, v),
        })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rehab_device::profile::default_profile_dir;
    use rehab_games::plan::SessionPlan;
    use rehab_games::therapy::IsometricConfig;

    #[test]
    fn an_isometric_target_past_the_force_stop_is_refused_with_the_numbers() {
        let planar = DeviceProfile::find("planar", &default_profile_dir()).unwrap();
        let ok = IsometricConfig {
            target_force: 10.0,
            ..IsometricConfig::default()
        };
        check_exercise(&Exercise::Activity(Activity::Isometric(ok)), &planar).unwrap();
        let too_strong = IsometricConfig {
            target_force: 100.0,
            ..ok
        };
        let e = check_exercise(
            &Exercise::Activity(Activity::Isometric(too_strong)),
            &planar,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("isometric.target_force = 100")
                && e.contains("15 N")
                && e.contains("planar"),
            "{e}"
        );
        // Inside a plan too.
        let plan = Exercise::Plan(SessionPlan {
            exercises: vec![Activity::Isometric(too_strong)],
            ..SessionPlan::default()
        });
        assert!(check_exercise(&plan, &planar).is_err());
    }

    #[test]
    fn every_shipped_preset_fits_the_profiles_it_is_meant_for() {
        let dir = default_profile_dir();
        let planar = DeviceProfile::find("planar", &dir).unwrap();
        let presets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
        for name in [
            "isometric",
            "isokinetic",
            "isotonic",
            "passive_path",
            "plan_arm",
        ] {
            let e = Exercise::from_file(&presets.join(format!("{name}.toml"))).unwrap();
            check_exercise(&e, &planar).unwrap_or_else(|err| panic!("{name}: {err}"));
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod suits {
    use super::*;
    use rehab_device::profile::default_profile_dir;

    /// Every shipped preset says which shipped profiles it suits (its `# Suits:` line), and that
    /// is exactly where it starts: its axes exist and its demands fit the device's limits.
    #[test]
    fn every_shipped_preset_says_truly_which_profiles_it_suits() {
        let dir = default_profile_dir();
        let presets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
        for entry in std::fs::read_dir(&presets).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            let said: Vec<&str> = text
                .lines()
                .find_map(|l| l.strip_prefix("# Suits:"))
                .unwrap_or_else(|| panic!("{}: no `# Suits:` line", path.display()))
                .split(',')
                .map(str::trim)
                .collect();
            let e = Exercise::from_file(&path).unwrap();
            let fits: Vec<String> = DeviceProfile::available(&dir)
                .into_iter()
                .filter(|n| check_exercise(&e, &DeviceProfile::find(n, &dir).unwrap()).is_ok())
                .collect();
            assert_eq!(said, fits, "{}", path.display());
            assert!(!fits.is_empty(), "{} plays nowhere", path.display());
        }
    }
}
