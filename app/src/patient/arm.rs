//! The patient's arm reconstructed on the haptic thread from each device state (004 ch. 4): the
//! hand's position from an end-effector robot, the upper arm's accelerometer from the state
//! message, the limb lengths and the shoulder from the game's arm (or the default one), and the
//! hand's orientation held to a neutral grip of the handle (`rehab_physics::human_arm`).
//!
//! Only end-effector robots (Cartesian or wire-driven, two axes or more) hold the hand at a point
//! the arm can be found from; on the others (one joint, a serial arm) there is nothing to do.

use nalgebra::Rotation3;
use rehab_device::profile::DeviceProfile;
use rehab_device::protocol::{ArmJointsMsg, DeviceStateMsg, PROTOCOL_VERSION};
use rehab_games::body::{ArmGeometry, LimbLengths};
use rehab_physics::ParameterError;
use rehab_physics::human_arm::reconstruction::{
    ArmReconstruction, HandSample, ReconstructionParams,
};
use rehab_physics::human_arm::{
    ArmJoints, ArmPlacement, HumanArm, NEUTRAL_GRIP_SWIVEL, neutral_grip,
};

/// The arm a session reconstructs: the game's (its side and shoulder; the default arm where the
/// game has none) with the patient's own limb lengths where their record gives them. Lengths the
/// arm cannot take (outside [`ArmGeometry::validate`]'s ranges) leave the game's, with a warning.
pub fn session_arm(game_arm: Option<&ArmGeometry>, limbs: Option<&LimbLengths>) -> ArmGeometry {
    let arm = game_arm.cloned().unwrap_or_default();
    match limbs.map(|l| arm.with_limbs(l)) {
        Some(Ok(theirs)) => theirs,
        Some(Err(e)) => {
            tracing::warn!("the patient's limb lengths are not used for the arm: {e}");
            arm
        }
        None => arm,
    }
}

/// The arm a session on `profile`'s device records on `/session/arm`: [`session_arm`] where the
/// device holds the hand at a point (the arm is reconstructed there), none elsewhere.
pub fn recorded_arm(
    profile: &DeviceProfile,
    game_arm: Option<&ArmGeometry>,
    limbs: Option<&LimbLengths>,
) -> Option<ArmGeometry> {
    profile
        .holds_hand_at_a_point()
        .then(|| session_arm(game_arm, limbs))
}

/// An arm placed at the device: where its shoulder, elbow and hand are for given joints (what a
/// replay and a recording's Foxglove view draw from `/arm/joints`, without reconstructing).
#[derive(Debug, Clone)]
pub struct PlacedArm {
    arm: HumanArm,
    placement: ArmPlacement,
}

impl PlacedArm {
    /// `geometry`'s arm at its shoulder.
    pub fn new(geometry: &ArmGeometry) -> Result<Self, ParameterError> {
        Ok(Self {
            arm: HumanArm::new(geometry.upper_arm_length, geometry.forearm_length)?,
            placement: ArmPlacement {
                shoulder: geometry.shoulder_position(),
                mirror: geometry.mirror(),
            },
        })
    }

    /// Where the shoulder, elbow and hand are at `joints`, device coordinates, m.
    pub fn segments_of(&self, joints: &ArmJoints) -> ([f64; 3], [f64; 3], [f64; 3]) {
        segments(&self.arm, &self.placement, joints)
    }
}

fn segments(
    arm: &HumanArm,
    placement: &ArmPlacement,
    joints: &ArmJoints,
) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let pose = arm.forward(joints);
    (
        placement.shoulder,
        placement.to_device(pose.elbow),
        placement.to_device(pose.wrist),
    )
}

/// The reconstruction for one arm on one device.
#[derive(Debug, Clone)]
pub struct ArmTracker {
    reconstruction: ArmReconstruction,
    placement: ArmPlacement,
    grip: Rotation3<f64>,
    last_time: Option<f64>,
    /// Whether the last state had an accelerometer reading.
    measured: bool,
}

impl ArmTracker {
    /// A tracker for `geometry`'s arm on `profile`'s device, or `None` where the device does not
    /// hold the hand at a point (see the module).
    pub fn for_device(
        profile: &DeviceProfile,
        geometry: &ArmGeometry,
    ) -> Result<Option<Self>, ParameterError> {
        if !profile.holds_hand_at_a_point() {
            return Ok(None);
        }
        Self::new(geometry).map(Some)
    }

    /// A tracker for `geometry`'s arm.
    pub fn new(geometry: &ArmGeometry) -> Result<Self, ParameterError> {
        let PlacedArm { arm, placement } = PlacedArm::new(geometry)?;
        let grip = neutral_grip(&arm, placement.to_arm([0.0; 3]), NEUTRAL_GRIP_SWIVEL);
        Ok(Self {
            reconstruction: ArmReconstruction::new(arm, ReconstructionParams::default())?,
            placement,
            grip,
            last_time: None,
            measured: false,
        })
    }

    /// Whether the swivel angle is measured (an accelerometer on the upper arm) or estimated by
    /// the rule `rehab_physics::human_arm::reconstruction` states; what the console says.
    pub fn measured_swivel(&self) -> bool {
        self.measured
    }

    /// The joints for one device state (each state once, in order).
    pub fn step(&mut self, state: &DeviceStateMsg) -> ArmJointsMsg {
        let dt = self.last_time.map_or(0.0, |t| state.time - t);
        self.last_time = Some(state.time);
        let hand = state.xyz(&state.position);
        let velocity = state.xyz(&state.velocity);
        let sample = HandSample {
            wrist: self.placement.to_arm(hand),
            wrist_velocity: self.placement.velocity_to_arm(velocity),
            hand: self.grip,
            radial_acceleration: state.upper_arm_acceleration(),
        };
        let estimate = self.reconstruction.step(&sample, dt);
        self.measured = estimate.measured_swivel;
        ArmJointsMsg {
            version: PROTOCOL_VERSION,
            measured_swivel: u32::from(estimate.measured_swivel),
            sequence: state.sequence,
            time: state.time,
            joints: estimate.joints,
            swivel: estimate.swivel,
        }
        .on_grid()
    }

    /// Where the reconstructed arm's shoulder, elbow and hand are, device coordinates, m (for
    /// drawing it).
    pub fn segments(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        segments(
            self.reconstruction.arm(),
            &self.placement,
            self.reconstruction.joints(),
        )
    }
}
