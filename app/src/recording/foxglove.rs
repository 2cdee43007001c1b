//! The session in Foxglove's well-known schemas, for Foxglove and rerun to draw: the recorder's
//! writer thread turns the records into `foxglove.FrameTransforms`, `foxglove.PosesInFrame` and
//! `foxglove.SceneUpdate` messages (protobuf, with their FileDescriptorSets as schemas), written
//! to the MCAP file beside the channels `--verify` reads and, with `--foxglove-live`, served to
//! Foxglove's WebSocket clients ([`super::live`]).
//!
//! Frames: `world` → `device_base` (the device's coordinates: x right, y forward, z up, m; the
//! identity: a station has one device) → `handle` (the hand on the handle, from each device
//! state); the reconstructed arm's segments `arm/upper_arm` (at the shoulder), `arm/forearm` (at
//! the elbow) and `arm/hand` (at the wrist), children of `device_base`, each with its x axis along
//! its segment (the segment's twist is not drawn). The game's scene is drawn as the patient saw it
//! (with the arm, the force arrow and a wire-driven robot's wires, [`SceneDecoration`]) in
//! `device_base`: one entity per scene item, named by the item (stable ids), sent when it changes,
//! deleted when it goes, and every entity again once a second so a viewer that seeks finds the
//! whole scene within a second.
//!
//! Rates: the hand's pose and the handle's transform at most every [`POSE_PERIOD_NS`] of haptic
//! time (each from one device state, stamped with its log time); the reference as often (from
//! one assistance command, while assistance is on); the arm's transforms as often, from its
//! reconstructed joints; the scene at the game's snapshot rate.

use super::Record;
use crate::patient::arm::PlacedArm;
use crate::patient::decoration::{DecorationState, SceneDecoration};
use foxglove::Encode;
use foxglove::schemas::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, LinePrimitive, Log,
    Point3, PosesInFrame, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate,
    SpherePrimitive, TextPrimitive,
};
use nalgebra::{UnitQuaternion, Vector3 as V3};
pub use rehab_device::foxglove_live::messages::{
    DEVICE_FRAME, HANDLE_FRAME, POSE_PERIOD_NS, WORLD_FRAME,
};
use rehab_device::foxglove_live::messages::{
    LOG_INFO, device_base, hand_transforms, identity, log, pose_at, poses, safety_log, timestamp,
    transform, vector,
};
use rehab_device::profile::DeviceProfile;
use rehab_device::protocol::grid::drawn;
use rehab_games::body::ArmGeometry;
use rehab_games::scene::{Scene, SceneItem, Shape};
use std::collections::BTreeMap;

/// How often every scene entity (and the fixed transforms) is sent again, ns.
pub const KEYFRAME_PERIOD_NS: u64 = 1_000_000_000;

/// The Foxglove channels (topics).
pub mod foxglove_topic {
    /// `foxglove.FrameTransforms`: world → device_base → handle, the arm's segments.
    pub const TRANSFORMS: &str = rehab_device::foxglove_live::messages::TRANSFORMS_TOPIC;
    /// `foxglove.PosesInFrame`: the hand (the device's handle position).
    pub const HAND: &str = rehab_device::foxglove_live::messages::HAND_TOPIC;
    /// `foxglove.PosesInFrame`: the assistance's reference, while assistance is on.
    pub const REFERENCE: &str = "/foxglove/reference";
    /// `foxglove.SceneUpdate`: the game's scene as the patient saw it.
    pub const SCENE: &str = "/foxglove/scene";
    /// `foxglove.Log`: the game's events and the device's safety changes (Foxglove's Log panel).
    pub const LOG: &str = rehab_device::foxglove_live::messages::LOG_TOPIC;
}

/// A Foxglove channel: its topic and its schema (`foxglove.*`, protobuf).
#[derive(Debug, Clone)]
pub struct FoxgloveChannel {
    /// Topic.
    pub topic: &'static str,
    /// Schema.
    pub schema: foxglove::Schema,
}

/// Every Foxglove channel a session writes, with its schema.
pub fn channels() -> Vec<FoxgloveChannel> {
    use foxglove_topic as t;
    [
        (t::TRANSFORMS, FrameTransforms::get_schema()),
        (t::HAND, PosesInFrame::get_schema()),
        (t::REFERENCE, PosesInFrame::get_schema()),
        (t::SCENE, SceneUpdate::get_schema()),
        (t::LOG, Log::get_schema()),
    ]
    .into_iter()
    .filter_map(|(topic, schema)| schema.map(|schema| FoxgloveChannel { topic, schema }))
    .collect()
}

/// The session as Foxglove messages, built record by record (see the module).
#[derive(Debug)]
pub struct FoxgloveView {
    decoration: SceneDecoration,
    arm: Option<PlacedArm>,
    state: DecorationState,
    next_pose: u64,
    next_reference: u64,
    next_arm: u64,
    next_keyframe: u64,
    next_fixed: u64,
    /// The entities last sent, without their time stamps.
    entities: BTreeMap<String, SceneEntity>,
    buffer: Vec<u8>,
}

/// Where a Foxglove message goes: (topic, log time ns, encoded message).
pub type Emit<'a, E> = &'a mut dyn FnMut(&'static str, u64, &[u8]) -> Result<(), E>;

impl FoxgloveView {
    /// The view of a session on `profile`'s device whose arm (if it is reconstructed) is `arm`.
    pub fn new(profile: Option<&DeviceProfile>, arm: Option<&ArmGeometry>) -> Self {
        Self {
            decoration: SceneDecoration::for_profile(profile),
            arm: arm.and_then(|a| PlacedArm::new(a).ok()),
            state: DecorationState::default(),
            next_pose: 0,
            next_reference: 0,
            next_arm: 0,
            next_keyframe: 0,
            next_fixed: 0,
            entities: BTreeMap::new(),
            buffer: Vec::with_capacity(4096),
        }
    }

    /// The Foxglove messages `record` (logged at `t`, ns) makes, handed to `emit`.
    pub fn on_record<E>(&mut self, t: u64, record: &Record, emit: Emit<'_, E>) -> Result<(), E> {
        match record {
            Record::State(s) => {
                self.state.hand = s.xyz(&s.position);
                self.state.rendered_force = s.xyz(&s.rendered_force);
                self.state.motor_force = s.xyz(&s.motor_force);
                if t >= self.next_fixed {
                    self.next_fixed = t.saturating_add(KEYFRAME_PERIOD_NS);
                    let base = device_base(t);
                    self.send(
                        t,
                        foxglove_topic::TRANSFORMS,
                        &FrameTransforms {
                            transforms: vec![base],
                        },
                        emit,
                    )?;
                }
                if t >= self.next_pose {
                    self.next_pose = t.saturating_add(POSE_PERIOD_NS);
                    self.send_hand(t, emit)?;
                }
                Ok(())
            }
            Record::Assistance(a) => {
                if a.enabled == 0 || t < self.next_reference {
                    return Ok(());
                }
                self.next_reference = t.saturating_add(POSE_PERIOD_NS);
                let p = &a.reference_position;
                self.send(
                    t,
                    foxglove_topic::REFERENCE,
                    &poses(t, [p[0], p[1], p[2]]),
                    emit,
                )
            }
            Record::ArmJoints(j) => {
                let Some(arm) = &self.arm else { return Ok(()) };
                let segments = arm.segments_of(&j.joints);
                self.state.arm = Some(segments);
                if t < self.next_arm {
                    return Ok(());
                }
                self.next_arm = t.saturating_add(POSE_PERIOD_NS);
                let (shoulder, elbow, wrist) = segments;
                let transforms = vec![
                    segment(t, "arm/upper_arm", shoulder, elbow),
                    segment(t, "arm/forearm", elbow, wrist),
                    // The hand goes on along the forearm.
                    segment(
                        t,
                        "arm/hand",
                        wrist,
                        std::array::from_fn(|i| 2.0 * wrist[i] - elbow[i]),
                    ),
                ];
                self.send(
                    t,
                    foxglove_topic::TRANSFORMS,
                    &FrameTransforms { transforms },
                    emit,
                )
            }
            Record::Event(e) => {
                let message = serde_json::to_string(&e.kind).unwrap_or_default();
                self.send(
                    t,
                    foxglove_topic::LOG,
                    &log(t, LOG_INFO, "game", message),
                    emit,
                )
            }
            Record::Status(s) => self.send(
                t,
                foxglove_topic::LOG,
                &safety_log(t, s.state, &s.cause),
                emit,
            ),
            Record::Scene(scene) => {
                let decorated = if scene.items.is_empty() {
                    scene.as_ref().clone()
                } else {
                    // The decoration (the arm, the force arrows) on the grid like the game's
                    // items (`Scene::on_grid`): a drawing needs no finer, and compresses.
                    self.decoration
                        .decorate(scene.as_ref().clone(), &self.state, true)
                        .on_grid()
                };
                self.send_scene(t, &decorated, emit)
            }
            _ => Ok(()),
        }
    }

    fn send_hand<E>(&mut self, t: u64, emit: Emit<'_, E>) -> Result<(), E> {
        let hand = self.state.hand;
        self.send(
            t,
            foxglove_topic::TRANSFORMS,
            &hand_transforms(t, hand, false),
            emit,
        )?;
        self.send(t, foxglove_topic::HAND, &poses(t, hand), emit)
    }

    /// The scene as an update: the entities that changed (all of them at a keyframe) and the
    /// deletions of those that went.
    fn send_scene<E>(&mut self, t: u64, scene: &Scene, emit: Emit<'_, E>) -> Result<(), E> {
        let keyframe = t >= self.next_keyframe;
        if keyframe {
            self.next_keyframe = t.saturating_add(KEYFRAME_PERIOD_NS);
        }
        let now = scene_entities(scene);
        let stamp = Some(timestamp(t));
        let deletions = self
            .entities
            .keys()
            .filter(|id| !now.contains_key(*id))
            .map(|id| SceneEntityDeletion {
                timestamp: stamp,
                r#type: 0, // MATCHING_ID
                id: id.clone(),
            })
            .collect();
        let entities = now
            .iter()
            .filter(|(id, e)| keyframe || self.entities.get(*id) != Some(e))
            .map(|(_, e)| SceneEntity {
                timestamp: stamp,
                ..e.clone()
            })
            .collect();
        let update = SceneUpdate {
            deletions,
            entities,
        };
        self.entities = now;
        if update.deletions.is_empty() && update.entities.is_empty() {
            return Ok(());
        }
        self.send(t, foxglove_topic::SCENE, &update, emit)
    }

    fn send<E, M: Encode>(
        &mut self,
        t: u64,
        topic: &'static str,
        message: &M,
        emit: Emit<'_, E>,
    ) -> Result<(), E> {
        self.buffer.clear();
        // Encoding into a growing Vec cannot run out of room.
        if message.encode(&mut self.buffer).is_err() {
            return Ok(());
        }
        emit(topic, t, &self.buffer)
    }
}

/// A rotation as drawn: its components on the angle grid (2⁻²⁰, a millionth of a radian; the
/// viewers normalise it).
fn quaternion(q: UnitQuaternion<f64>) -> Quaternion {
    use rehab_device::protocol::grid::{ANGLE_PLACES, on_grid};
    let c = |x: f64| on_grid(x, ANGLE_PLACES);
    Quaternion {
        x: c(q.i),
        y: c(q.j),
        z: c(q.k),
        w: c(q.w),
    }
}

/// The rotation that turns `from` (a unit axis) onto the direction of `to` (identity for a
/// zero vector; half a turn about an axis at right angles for the opposite one).
fn rotation_onto(from: V3<f64>, to: [f64; 3]) -> UnitQuaternion<f64> {
    let to = V3::from(to);
    if to.norm() < 1e-12 {
        return UnitQuaternion::identity();
    }
    UnitQuaternion::rotation_between(&from, &to).unwrap_or_else(|| {
        let side = if from.x.abs() < 0.9 { V3::x() } else { V3::y() };
        let axis = nalgebra::Unit::new_normalize(from.cross(&side));
        UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI)
    })
}

/// A segment's frame: at `from`, its x axis towards `to`.
fn segment(t: u64, child: &str, from: [f64; 3], to: [f64; 3]) -> FrameTransform {
    let along = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
    let rotation = quaternion(rotation_onto(V3::x(), along));
    transform(t, DEVICE_FRAME, child, drawn(from), rotation)
}

fn color(c: rehab_games::scene::Colour) -> Color {
    let [r, g, b, a] = c.0;
    Color {
        r: f64::from(r),
        g: f64::from(g),
        b: f64::from(b),
        a: f64::from(a),
    }
}

/// The id of the scene's text.
pub const TEXT_ENTITY: &str = "text";

/// The scene's entities by id, without time stamps: one per item (a repeated name gets `#2`,
/// `#3`, …), and the text.
pub fn scene_entities(scene: &Scene) -> BTreeMap<String, SceneEntity> {
    let mut entities = BTreeMap::new();
    for item in &scene.items {
        let Some(entity) = item_entity(item) else {
            continue;
        };
        let mut id = item.name.clone();
        let mut n = 2;
        while entities.contains_key(&id) {
            id = format!("{}#{n}", item.name);
            n += 1;
        }
        entities.insert(id.clone(), SceneEntity { id, ..entity });
    }
    if !scene.text.is_empty() {
        let text = TextPrimitive {
            pose: Some(pose_at([0.0, 0.0, 0.3], identity())),
            billboard: true,
            font_size: 24.0,
            scale_invariant: true,
            color: Some(color(rehab_games::scene::Colour([1.0, 1.0, 1.0, 1.0]))),
            // In English: the channel is for the engineer and the researcher who open the file
            // (the JSON scene keeps the messages themselves, for any language).
            text: scene
                .text
                .iter()
                .map(rehab_games::language::Phrase::english)
                .collect::<Vec<_>>()
                .join("\n"),
        };
        entities.insert(
            TEXT_ENTITY.into(),
            SceneEntity {
                frame_id: DEVICE_FRAME.into(),
                id: TEXT_ENTITY.into(),
                texts: vec![text],
                ..Default::default()
            },
        );
    }
    entities
}

/// One item as an entity (its id left to the caller); a mesh has none (no game draws one).
fn item_entity(item: &SceneItem) -> Option<SceneEntity> {
    let mut entity = SceneEntity {
        frame_id: DEVICE_FRAME.into(),
        ..Default::default()
    };
    let c = Some(color(item.colour));
    let at = |o: Quaternion| Some(pose_at(item.position, o));
    match &item.shape {
        Shape::Sphere { radius } => entity.spheres.push(SpherePrimitive {
            pose: at(identity()),
            size: Some(vector([2.0 * radius; 3])),
            color: c,
        }),
        Shape::Segment { from, to, width } => entity.lines.push(LinePrimitive {
            r#type: 2, // LINE_LIST
            pose: Some(pose_at([0.0; 3], identity())),
            thickness: *width,
            scale_invariant: false,
            points: [from, to]
                .into_iter()
                .map(|p| Point3 {
                    x: p[0],
                    y: p[1],
                    z: p[2],
                })
                .collect(),
            color: c,
            colors: Vec::new(),
            indices: Vec::new(),
        }),
        Shape::Cuboid { half_extents } => entity.cubes.push(CubePrimitive {
            pose: at(identity()),
            size: Some(vector(half_extents.map(|h| 2.0 * h))),
            color: c,
        }),
        Shape::Cylinder {
            half_height,
            radius,
            axis,
        } => entity.cylinders.push(CylinderPrimitive {
            pose: at(quaternion(rotation_onto(V3::z(), *axis))),
            size: Some(vector([2.0 * radius, 2.0 * radius, 2.0 * half_height])),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: c,
        }),
        Shape::Mesh { .. } => return None,
    }
    Some(entity)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
