//! Exercise types beyond the games (002, after Kisner & Colby; spec `games-and-exercises.md`,
//! "Exercise types"), each rendered through the hybrid impedance controller (002 eq 5,
//! [`rehab_physics::HybridImpedanceController`]):
//!
//! | exercise | type | rendering |
//! |---|---|---|
//! | isometric | [`IsometricExercise`] | S = I, constant x_d, high K_d; force bar to a target force |
//! | isokinetic | [`IsokineticExercise`] | S = I along a ramp that advances at a constant speed only while the patient pushes above a threshold |
//! | isotonic / resistive | [`IsotonicExercise`] | S = 0 along the line with a constant resisting F_d |
//! | passive, active-assisted, active | [`PathExercise`] | along a cubic spline through via points: S = I with high K_d (passive), low K_d (active-assisted), S = 0 with F_d = 0 (active) |
//! | learning (teach-by-showing) | [`TeachSession`] | transparent: the therapist moves the limb and marks via points |
//! | diagnostics | [`DiagnosticsSession`] | transparent for the range of motion, then isometric pushes for the maximum force per direction |
//!
//! How it reaches the device (the choice, since 002's robot ran the law on the robot itself): the
//! law runs in the app's haptic thread as a reference model, integrated from the force the
//! device measured, and its setpoint goes to the device as the proxy of the virtual coupling; the
//! device's coupling (`K_c(x_p − x) + B_c(v_p − v)`, computed from its own fresh position) is the
//! inner position loop that tracks it. The law's axes are those of a frame along the exercise's
//! direction (axis 0) and two directions across it, so one exercise works along any direction.

mod diagnostics;
mod isokinetic;
mod isometric;
mod isotonic;
mod path;
mod teach;

pub use diagnostics::{DiagnosticsConfig, DiagnosticsSession};
pub use isokinetic::{IsokineticConfig, IsokineticExercise, IsokineticPhase};
pub use isometric::{IsometricConfig, IsometricExercise, IsometricPhase};
pub use isotonic::{IsotonicConfig, IsotonicExercise};
pub use path::{PathExercise, PathExerciseConfig, PathMode, PathPhase};
pub use teach::{TeachConfig, TeachError, TeachSession};

use crate::clock::{ConfigError, HandState};
use crate::event::{EventKind, GameEvent};
use crate::scene::{Colour, Material, Phrase, SceneItem, Shape};
use rehab_physics::{
    AxisMode, AxisReference, HapticFrame, HybridImpedanceController, HybridImpedanceParams,
    HybridImpedanceState, VirtualCoupling,
};
use serde::{Deserialize, Serialize};

/// The desired impedance and the coupling that renders it, shared by the exercise types.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImpedanceConfig {
    /// Desired mass M_d, kg (0.1–20). Default 1 kg (GAP: 002's values are for a wrist).
    pub mass: f64,
    /// Desired stiffness K_d along the exercise's direction, N/m (0–50 000). Each exercise type
    /// has its own default.
    pub stiffness: f64,
    /// Desired stiffness across the direction (holds the hand on the line), N/m (0–50 000).
    /// Default 3 000 N/m.
    pub cross_stiffness: f64,
    /// Damping ratio of the desired impedance (0.1–3): B_d = 2ζ√(K_d·M_d), or B_d = 2ζ·M_d·10 s⁻¹
    /// where K_d = 0. Default 1.
    pub damping_ratio: f64,
    /// Coupling stiffness K_c the device tracks the law's setpoint with, N/m (100–6 000); the
    /// device refuses more than its profile allows. Default 3 000 N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping B_c, N·s/m (0–100). Default 30 N·s/m.
    pub coupling_damping: f64,
}

impl ImpedanceConfig {
    /// The defaults with this stiffness along the direction.
    pub const fn with_stiffness(stiffness: f64) -> Self {
        Self {
            mass: 1.0,
            stiffness,
            cross_stiffness: 3_000.0,
            damping_ratio: 1.0,
            coupling_stiffness: 3_000.0,
            coupling_damping: 30.0,
        }
    }

    /// Checks every field; `game` names the exercise in the error.
    pub fn validate(&self, game: &'static str) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range(game, field, value, lo, hi);
        range("impedance.mass", self.mass, 0.1, 20.0)?;
        range("impedance.stiffness", self.stiffness, 0.0, 50_000.0)?;
        range(
            "impedance.cross_stiffness",
            self.cross_stiffness,
            0.0,
            50_000.0,
        )?;
        range("impedance.damping_ratio", self.damping_ratio, 0.1, 3.0)?;
        range(
            "impedance.coupling_stiffness",
            self.coupling_stiffness,
            100.0,
            6_000.0,
        )?;
        range(
            "impedance.coupling_damping",
            self.coupling_damping,
            0.0,
            100.0,
        )
    }

    fn axis(&self, stiffness: f64) -> HybridImpedanceParams {
        let natural = if stiffness > 0.0 {
            (stiffness / self.mass).sqrt()
        } else {
            10.0
        };
        HybridImpedanceParams {
            mass: self.mass,
            damping: 2.0 * self.damping_ratio * self.mass * natural,
            stiffness,
            ..HybridImpedanceParams::default()
        }
    }
}

impl Default for ImpedanceConfig {
    fn default() -> Self {
        Self::with_stiffness(3_000.0)
    }
}

/// The vectors of the exercise types' geometry (nalgebra's; the configurations and the hand keep
/// plain `[f64; 3]`, converted at the edges).
pub(crate) type V3 = nalgebra::Vector3<f64>;

/// A unit direction from a configured one, or the error naming the field.
fn unit_direction(game: &'static str, direction: [f64; 3]) -> Result<[f64; 3], ConfigError> {
    let n = V3::from(direction).norm();
    if !n.is_finite() || n < 1e-6 {
        return Err(ConfigError {
            game,
            field: "direction",
            value: format!("{direction:?}"),
            message: "expected a non-zero direction".into(),
        });
    }
    Ok([direction[0] / n, direction[1] / n, direction[2] / n])
}

/// An orthonormal frame: axis 0 along a direction, axes 1 and 2 across it (axis 2 as close to
/// vertical as the direction allows, so a planar exercise holds the hand at its height on axis 2).
#[derive(Debug, Clone, Copy, PartialEq)]
struct LineFrame {
    origin: [f64; 3],
    axes: [[f64; 3]; 3],
}

impl LineFrame {
    fn new(origin: [f64; 3], direction: [f64; 3]) -> Self {
        let d = V3::from(direction);
        let up = if direction[2].abs() < 0.9 {
            V3::z()
        } else {
            V3::x()
        };
        let across = up.cross(&d).normalize();
        let third = d.cross(&across);
        Self {
            origin,
            axes: [direction, across.into(), third.into()],
        }
    }

    /// The frame's axes as the rows of a rotation (world → local).
    fn rotation(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::from_rows(&self.axes.map(|a| V3::from(a).transpose()))
    }

    fn local_point(&self, p: [f64; 3]) -> [f64; 3] {
        (self.rotation() * (V3::from(p) - V3::from(self.origin))).into()
    }

    fn vector_to_local(&self, v: [f64; 3]) -> [f64; 3] {
        (self.rotation() * V3::from(v)).into()
    }

    fn world_point(&self, l: [f64; 3]) -> [f64; 3] {
        (V3::from(self.origin) + self.rotation().transpose() * V3::from(l)).into()
    }

    fn vector_to_world(&self, l: [f64; 3]) -> [f64; 3] {
        (self.rotation().transpose() * V3::from(l)).into()
    }
}

/// The hybrid impedance law in a [`LineFrame`], producing the device's proxy.
#[derive(Debug, Clone, PartialEq)]
struct HicRenderer {
    frame: LineFrame,
    controller: HybridImpedanceController<3>,
    state: [HybridImpedanceState; 3],
    coupling: VirtualCoupling,
    step: u64,
}

impl HicRenderer {
    /// At rest at the frame's origin.
    fn new(
        frame: LineFrame,
        impedance: &ImpedanceConfig,
        dt: f64,
        game: &'static str,
    ) -> Result<Self, ConfigError> {
        let along = impedance.axis(impedance.stiffness);
        let across = impedance.axis(impedance.cross_stiffness);
        let controller =
            HybridImpedanceController::new([along, across, across], dt).map_err(|e| {
                ConfigError {
                    game,
                    field: "impedance",
                    value: format!("{impedance:?}"),
                    message: e.to_string(),
                }
            })?;
        let coupling =
            VirtualCoupling::new(impedance.coupling_stiffness, impedance.coupling_damping)
                .map_err(|e| ConfigError {
                    game,
                    field: "impedance.coupling_stiffness",
                    value: impedance.coupling_stiffness.to_string(),
                    message: e.to_string(),
                })?;
        Ok(Self {
            frame,
            controller,
            state: [HybridImpedanceState::at_rest(0.0); 3],
            coupling,
            step: 0,
        })
    }

    /// The hand in the frame: position, velocity, interaction force.
    fn local_hand(&self, hand: &HandState) -> ([f64; 3], [f64; 3], [f64; 3]) {
        (
            self.frame.local_point(hand.position),
            self.frame.vector_to_local(hand.velocity),
            self.frame.vector_to_local(hand.force),
        )
    }

    /// The law's position along axis 0 (m from the origin).
    fn along(&self) -> f64 {
        self.state[0].position
    }

    /// The first tick of an exercise: the law starts at the hand and the patient is told to get
    /// ready. Returns where the hand is.
    fn first_tick(&mut self, hand: &HandState, events: &mut Vec<GameEvent>) -> [f64; 3] {
        self.re_anchor(hand.position);
        events.push(GameEvent {
            time: 0.0,
            kind: EventKind::Feedback {
                cue: "get_ready".into(),
            },
        });
        hand.position
    }

    /// Moves the frame's origin to `origin` and puts the law at rest there (the hand's place
    /// when an exercise starts for real, after its get-ready time).
    fn re_anchor(&mut self, origin: [f64; 3]) {
        self.frame.origin = origin;
        self.state = [HybridImpedanceState::at_rest(0.0); 3];
    }

    /// Stops axis 0 at `position` (a hard end of travel).
    fn stop_along_at(&mut self, position: f64) {
        self.state[0].position = position;
        self.state[0].velocity = 0.0;
    }

    /// One step: axis 0 in `mode` about `along` (with `desired_force` F_d in force mode), axes 1
    /// and 2 held on the line. `force` is the interaction force in the frame.
    fn step(
        &mut self,
        hand: &HandState,
        mode: AxisMode,
        along: AxisReference,
        desired_force: f64,
    ) -> HapticFrame {
        let (_, _, force) = self.local_hand(hand);
        let references = [along, AxisReference::default(), AxisReference::default()];
        let modes = [mode, AxisMode::Position, AxisMode::Position];
        let setpoint = self.controller.step(
            &mut self.state,
            &modes,
            &references,
            &force,
            &[desired_force, 0.0, 0.0],
        );
        self.frame_from(
            hand,
            setpoint.map(|s| s.position),
            setpoint.map(|s| s.velocity),
        )
    }

    /// One step with a full 3-D reference in world coordinates (the path exercise: the frame's
    /// axes are the world's there), every axis in `mode`.
    fn step_world(
        &mut self,
        hand: &HandState,
        mode: AxisMode,
        reference: ([f64; 3], [f64; 3], [f64; 3]),
    ) -> HapticFrame {
        let (_, _, force) = self.local_hand(hand);
        let p = self.frame.local_point(reference.0);
        let v = self.frame.vector_to_local(reference.1);
        let a = self.frame.vector_to_local(reference.2);
        let references = [0, 1, 2].map(|i| AxisReference {
            position: p[i],
            velocity: v[i],
            acceleration: a[i],
        });
        let setpoint =
            self.controller
                .step(&mut self.state, &[mode; 3], &references, &force, &[0.0; 3]);
        self.frame_from(
            hand,
            setpoint.map(|s| s.position),
            setpoint.map(|s| s.velocity),
        )
    }

    /// Puts the law at rest where the hand is (for a mode change or the start of a stroke).
    fn reset_to(&mut self, position: [f64; 3]) {
        let l = self.frame.local_point(position);
        self.state = l.map(HybridImpedanceState::at_rest);
    }

    fn frame_from(&mut self, hand: &HandState, p: [f64; 3], v: [f64; 3]) -> HapticFrame {
        self.step += 1;
        let proxy_position = self.frame.world_point(p);
        let proxy_velocity = self.frame.vector_to_world(v);
        let k = self.coupling.stiffness;
        let b = self.coupling.damping;
        let coupling_force_on_proxy = [0, 1, 2].map(|i| {
            k * (hand.position[i] - proxy_position[i]) + b * (hand.velocity[i] - proxy_velocity[i])
        });
        HapticFrame {
            step: self.step,
            proxy_position,
            proxy_velocity,
            coupling: self.coupling,
            coupling_force_on_proxy,
            ..HapticFrame::default()
        }
    }
}

/// Seconds to get ready before an exercise's first repetition: the device arms, the hand settles,
/// and the exercise anchors where the hand is then.
const READY_TIME: f64 = 2.0;

/// The hand cursor, drawn by every exercise.
/// "Rest — N s": the seconds of the rest that are left, rounded up.
fn rest_seconds(left: f64) -> Phrase {
    Phrase::new("rest-seconds").number("seconds", left.max(0.0).ceil(), 0)
}

fn hand_item(hand: &HandState) -> SceneItem {
    SceneItem {
        name: "hand".into(),
        shape: Shape::Sphere { radius: 0.008 },
        position: hand.position,
        colour: Colour::HAND,
        material: Material::PLASTIC,
    }
}

/// A segment item.
fn segment(name: String, from: [f64; 3], to: [f64; 3], width: f64, colour: Colour) -> SceneItem {
    SceneItem {
        name,
        shape: Shape::Segment { from, to, width },
        position: from,
        colour,
        material: Default::default(),
    }
}

/// A bar that fills with a force toward its target: the bar at `base`, growing along screen-up
/// (+y) to `length` at the target (drawn up to 1.5 × the target), and the target line.
fn force_bar(base: [f64; 3], fraction: f64, length: f64, reached: bool) -> [SceneItem; 3] {
    let filled = length * fraction.clamp(0.0, 1.5);
    let colour = if reached {
        Colour::PATH_DONE
    } else {
        Colour::TARGET
    };
    [
        SceneItem {
            name: "force_bar_frame".into(),
            shape: Shape::Cuboid {
                half_extents: [0.012, 0.75 * length, 0.002],
            },
            position: [base[0], base[1] + 0.75 * length, base[2] - 0.004],
            colour: Colour::INACTIVE,
            material: Default::default(),
        },
        SceneItem {
            name: "force_bar".into(),
            shape: Shape::Cuboid {
                half_extents: [0.01, 0.5 * filled.max(1e-4), 0.003],
            },
            position: [base[0], base[1] + 0.5 * filled, base[2]],
            colour,
            material: Default::default(),
        },
        segment(
            "force_target".into(),
            [base[0] - 0.02, base[1] + length, base[2] + 0.004],
            [base[0] + 0.02, base[1] + length, base[2] + 0.004],
            0.003,
            Colour::PATH_PENDING,
        ),
    ]
}

/// Repetition bookkeeping shared by the stroke exercises.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct StrokeMeasure {
    force_sum: f64,
    peak_force: f64,
    ticks: u64,
    moving_ticks: u64,
}

impl StrokeMeasure {
    fn add(&mut self, force: f64, moving: bool) {
        self.force_sum += force;
        self.peak_force = self.peak_force.max(force);
        self.ticks += 1;
        if moving {
            self.moving_ticks += 1;
        }
    }

    fn mean_force(&self) -> f64 {
        if self.ticks == 0 {
            0.0
        } else {
            self.force_sum / self.ticks as f64
        }
    }

    fn moving_fraction(&self) -> f64 {
        if self.ticks == 0 {
            0.0
        } else {
            self.moving_ticks as f64 / self.ticks as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_is_orthonormal_and_round_trips() {
        for d in [
            [0.0, 1.0, 0.0],
            [0.6, 0.8, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ] {
            let f = LineFrame::new([0.1, -0.2, 0.05], d);
            for i in 0..3 {
                for j in 0..3 {
                    let expected = if i == j { 1.0 } else { 0.0 };
                    let dot = V3::from(f.axes[i]).dot(&V3::from(f.axes[j]));
                    assert!((dot - expected).abs() < 1e-12);
                }
            }
            let p = [0.3, 0.1, -0.4];
            let back = f.world_point(f.local_point(p));
            assert!((V3::from(back) - V3::from(p)).norm() < 1e-12);
            let along: [f64; 3] = (V3::from(f.origin) + V3::from(d) * 0.2).into();
            assert!((f.local_point(along)[0] - 0.2).abs() < 1e-12);
        }
        // A planar direction keeps axis 2 vertical.
        let f = LineFrame::new([0.0; 3], [0.6, 0.8, 0.0]);
        assert!((f.axes[2][2].abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_zero_direction_is_refused_by_name() {
        let e = unit_direction("isometric", [0.0; 3])
            .unwrap_err()
            .to_string();
        assert!(e.contains("direction"), "{e}");
    }
}
