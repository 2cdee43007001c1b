//! What the patient view draws over a game's scene from the device's state: the reconstructed
//! arm, the force the robot renders as an arrow at the hand, and on a wire-driven robot NeReBot's
//! arrow per wire (001 §V). The window ([`crate::ui`]) and the replay ([`crate::replay`]) both
//! draw through [`SceneDecoration`], so a replayed session shows what the patient saw.

use rehab_device::profile::{DeviceProfile, KinematicsProfile};
use rehab_device::sim::{MAX_WIRES, WireModel};
use rehab_games::scene::{Colour, Scene, SceneItem, Shape};

/// Length of the force arrow per newton, m/N (8 mm per N: 10 N is a hand's length).
pub const ARROW_M_PER_N: f64 = 0.008;
/// Forces below this are not drawn, N (a resting hand's sensor noise).
const SMALLEST_DRAWN_FORCE: f64 = 0.3;

/// The device's state that the decoration draws from, at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DecorationState {
    /// The hand (handle) position, m.
    pub hand: [f64; 3],
    /// The force the robot renders on the hand, N.
    pub rendered_force: [f64; 3],
    /// The force the actuators apply (shared out over the wires of a wire-driven robot), N.
    pub motor_force: [f64; 3],
    /// The arm's segments (shoulder, elbow, hand centre), m, when it is reconstructed.
    pub arm: Option<([f64; 3], [f64; 3], [f64; 3])>,
}

/// The decoration for one device: its wires, if it is wire-driven.
#[derive(Debug, Clone, Default)]
pub struct SceneDecoration {
    /// The wire model, its anchors (m) and the largest tension (N).
    wires: Option<(WireModel, Vec<[f64; 3]>, f64)>,
}

impl SceneDecoration {
    /// The decoration for a device with `profile` (`None`: no wires).
    pub fn for_profile(profile: Option<&DeviceProfile>) -> Self {
        let wires = match profile.map(|p| &p.kinematics) {
            Some(KinematicsProfile::WireDriven {
                anchors,
                pretension,
                max_tension,
                ..
            }) => Some((
                WireModel::new(anchors, *pretension, *max_tension),
                anchors.clone(),
                *max_tension,
            )),
            _ => None,
        };
        Self { wires }
    }

    /// `scene` with the arm, the wires' tensions and (while a game is on: `with_force`) the force
    /// arrow at the hand.
    pub fn decorate(&self, scene: Scene, state: &DecorationState, with_force: bool) -> Scene {
        let mut scene = match state.arm {
            Some((shoulder, elbow, hand)) => scene.with_arm(shoulder, elbow, hand),
            None => scene,
        };
        if let Some((model, anchors, max_tension)) = &self.wires {
            let mut tensions = [0.0; MAX_WIRES];
            model.distribute(state.hand, state.motor_force, &mut tensions);
            let n = model.count().min(anchors.len());
            scene =
                scene.with_wire_tensions(state.hand, &anchors[..n], &tensions[..n], *max_tension);
        }
        if with_force {
            push_force_arrow(&mut scene, state.hand, state.rendered_force);
        }
        scene
    }
}

/// The rendered force as an arrow from the hand ([`ARROW_M_PER_N`]), when it is felt.
fn push_force_arrow(scene: &mut Scene, from: [f64; 3], f: [f64; 3]) {
    let size = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    // NaN is not drawn either.
    if size.is_nan() || size <= SMALLEST_DRAWN_FORCE {
        return;
    }
    let to = [
        from[0] + f[0] * ARROW_M_PER_N,
        from[1] + f[1] * ARROW_M_PER_N,
        from[2] + f[2] * ARROW_M_PER_N,
    ];
    scene.items.push(SceneItem {
        name: "force".into(),
        shape: Shape::Segment {
            from,
            to,
            width: 0.004,
        },
        position: from,
        colour: Colour([0.9, 0.45, 0.1, 1.0]),
        material: Default::default(),
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wire_driven() -> DeviceProfile {
        let dir = rehab_device::profile::default_profile_dir();
        let profile = DeviceProfile::find("nerebot", &dir).expect("the shipped NeReBot profile");
        assert!(matches!(
            profile.kinematics,
            KinematicsProfile::WireDriven { .. }
        ));
        profile
    }

    #[test]
    fn a_wire_driven_robot_gets_an_arrow_per_wire_and_others_none() {
        let state = DecorationState {
            hand: [0.0, 0.0, 0.0],
            motor_force: [0.0, 0.0, 10.0],
            rendered_force: [0.0, 0.0, 5.0],
            arm: None,
        };
        let wires = |scene: &Scene| {
            scene
                .items
                .iter()
                .filter(|i| i.name.starts_with("arm_wire_") && !i.name.ends_with("_head"))
                .count()
        };
        let profile = wire_driven();
        let with =
            SceneDecoration::for_profile(Some(&profile)).decorate(Scene::default(), &state, true);
        let KinematicsProfile::WireDriven { anchors, .. } = &profile.kinematics else {
            unreachable!()
        };
        assert_eq!(wires(&with), anchors.len());
        assert!(with.items.iter().any(|i| i.name == "force"));
        let without = SceneDecoration::for_profile(None).decorate(Scene::default(), &state, false);
        assert_eq!(wires(&without), 0);
        assert!(!without.items.iter().any(|i| i.name == "force"));
    }

    #[test]
    fn a_small_force_draws_no_arrow() {
        let mut scene = Scene::default();
        push_force_arrow(&mut scene, [0.0; 3], [0.1, 0.1, 0.0]);
        assert!(scene.items.is_empty());
        push_force_arrow(&mut scene, [0.0; 3], [f64::NAN, 0.0, 0.0]);
        assert!(scene.items.is_empty());
        push_force_arrow(&mut scene, [0.0; 3], [2.0, 0.0, 0.0]);
        assert_eq!(scene.items.len(), 1);
    }
}
