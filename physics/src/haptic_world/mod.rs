//! The haptic world: a rapier scene stepped at the haptic rate with a **proxy** (god-object) tied
//! to the device's handle by the [`VirtualCoupling`], static obstacles (maze walls, a table, a
//! shelf) and dynamic objects (a glass the hand can hold).
//!
//! Each [`HapticWorld::step`] takes the latest handle state the app has from the device, applies
//! the coupling force `K_c(x_h − x_p) + B_c(v_h − v_p)` to the proxy (the equal and opposite of
//! what the device renders), steps rapier by one fixed step and returns a [`HapticFrame`]: what the
//! device needs to render the coupling itself from its own fresh position (proxy position and
//! velocity, coupling gains, and the contacts active at the proxy as [`ContactPlane`]s with
//! stiffness). The network therefore never sits inside the stiffness loop (spec `control.md` §2).
//!
//! # Frame and units
//! The device frame: x to the patient's right, y forward (away from the patient), z up; metres,
//! kilograms, seconds; gravity −9.81 m/s² along z by default. Planar games (the maze) lock the
//! proxy's z translation, so one 3D world serves both the planar and the 3D games (see
//! [`HapticWorldConfig::planar`]); this is why the project uses `rapier3d-f64` only.
//!
//! # Contact planes
//! For the proxy and for a held object, every collider rapier's broad phase pairs it with is
//! checked with parry's exact `contact` query (within [`HapticWorldConfig::contact_margin`]). A
//! contact with unit normal `n` (into free space for the hand) and signed distance `d` becomes the
//! plane `n·x ≥ n·x_p − d` *in handle coordinates*: the hand may go as far as the proxy is now,
//! minus the gap. The device renders `k·max(0, offset − n·x)·n` from its own position.
//!
//! # Determinism
//! No clock, no randomness, insertion order fixed by the caller; rapier's
//! `enhanced-determinism` feature makes the step bit-identical across platforms. Same inputs →
//! bit-identical frames (tested below and in `tests/`).
//!
//! # Real time
//! The step does not log or lock. Rapier may allocate inside a step (its contact buffers grow to
//! their high-water mark and stay); this runs on the app's haptic thread, never on the device's
//! control loop.

mod description;

use crate::coupling::VirtualCoupling;
use crate::error::{ParameterError, in_range as check_range, non_negative};
pub use description::{
    BodyId, ContactPlane, HandleMotion, HapticFrame, HapticWorldConfig, ObjectSpec, ObjectState,
    ObstacleShape,
};
use rapier3d_f64::parry::query;
use rapier3d_f64::prelude::*;

/// Largest number of contact planes in one frame (the device protocol carries 4).
pub const MAX_CONTACT_PLANES: usize = 4;

/// Errors of the world's operations.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum HapticWorldError {
    /// A parameter is out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// No such object.
    #[error("no dynamic object {0:?} in the haptic world")]
    NoSuchObject(BodyId),
    /// The hand already holds something.
    #[error("the proxy already holds {0:?}")]
    AlreadyHolding(BodyId),
}

#[derive(Debug, Clone, Copy)]
struct BodyInfo {
    collider: ColliderHandle,
    body: Option<RigidBodyHandle>,
    stiffness: f64,
}

/// The world. See the module documentation.
pub struct HapticWorld {
    config: HapticWorldConfig,
    world: PhysicsWorld,
    proxy_body: RigidBodyHandle,
    proxy_collider: ColliderHandle,
    bodies: Vec<BodyInfo>,
    held: Option<(BodyId, ImpulseJointHandle)>,
    external_force: [f64; 3],
    step: u64,
}

impl std::fmt::Debug for HapticWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HapticWorld")
            .field("config", &self.config)
            .field("bodies", &self.bodies.len())
            .field("held", &self.held.map(|h| h.0))
            .field("step", &self.step)
            .finish()
    }
}

/// Natural frequency of contacts, Hz (rapier's default is 60 Hz against fixed bodies). Far above
/// the step rate, rapier's soft contact becomes a rigid one: measured, a proxy pushed with 36 N
/// into a wall crept 4 mm in at 400 Hz and stays put (< 1 µm) at this value.
const CONTACT_FREQUENCY: f64 = 1.0e5;
/// Their damping ratio (rapier's default is 10).
const CONTACT_DAMPING_RATIO: f64 = 1.0;

const PROXY_USER_DATA: u128 = u128::MAX;

impl HapticWorld {
    /// An empty world with the proxy at `config.proxy_start`.
    pub fn new(config: HapticWorldConfig) -> Result<Self, HapticWorldError> {
        config.validate()?;
        let mut world = PhysicsWorld::new();
        world.gravity = to_vector(config.gravity);
        world.integration_parameters.dt = config.dt;
        // Our scenes are centimetres, not metres: scale rapier's tolerances to them.
        world.integration_parameters.length_unit = 0.01;
        // Predictive contacts out to 5 mm: at 1 kHz a proxy moving 1 m/s travels 1 mm a step,
        // so a contact exists before the proxy reaches the surface and it does not sink in.
        world.integration_parameters.normalized_prediction_distance = 0.5;
        // Rapier's contacts are soft springs (60 Hz against fixed bodies by default): a proxy
        // pushed by tens of newtons would sink millimetres into a wall. A god-object must not:
        // make the contact with fixed bodies near-rigid at the haptic rate.
        world.integration_parameters.static_contact_softness =
            SpringCoefficients::new(CONTACT_FREQUENCY, CONTACT_DAMPING_RATIO);
        world.integration_parameters.contact_softness =
            SpringCoefficients::new(CONTACT_FREQUENCY / 2.0, CONTACT_DAMPING_RATIO);
        let mut start = config.proxy_start;
        let mut locked = LockedAxes::ROTATION_LOCKED;
        if let Some(z) = config.planar {
            start[2] = z;
            locked |= LockedAxes::TRANSLATION_LOCKED_Z;
        }
        let (proxy_body, proxy_collider) = world.insert(
            RigidBodyBuilder::dynamic()
                .translation(to_vector(start))
                .gravity_scale(0.0)
                .locked_axes(locked)
                .ccd_enabled(true)
                .can_sleep(false),
            ColliderBuilder::ball(config.proxy_radius)
                .mass(config.proxy_mass)
                .friction(0.0)
                .user_data(PROXY_USER_DATA),
        );
        Ok(Self {
            config,
            world,
            proxy_body,
            proxy_collider,
            bodies: Vec::new(),
            held: None,
            external_force: [0.0; 3],
            step: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &HapticWorldConfig {
        &self.config
    }

    /// Adds a fixed obstacle (a wall, the table) whose surface the hand feels with `stiffness`
    /// (N/m, 0–20 000; the device limits it further).
    pub fn add_obstacle(
        &mut self,
        shape: ObstacleShape,
        position: [f64; 3],
        stiffness: f64,
    ) -> Result<BodyId, HapticWorldError> {
        shape.validate()?;
        check_range("stiffness", stiffness, 0.0, 20_000.0, "N/m")?;
        for p in position {
            check_range("position", p, -10.0, 10.0, "m")?;
        }
        let id = BodyId(self.bodies.len() as u32);
        let collider = self.world.insert_collider(
            shape
                .collider()
                .translation(to_vector(position))
                .friction(0.3)
                .user_data(u128::from(id.0)),
            None,
        );
        self.bodies.push(BodyInfo {
            collider,
            body: None,
            stiffness,
        });
        Ok(id)
    }

    /// Adds a dynamic object (a glass).
    pub fn add_object(&mut self, spec: &ObjectSpec) -> Result<BodyId, HapticWorldError> {
        spec.shape.validate()?;
        check_range("mass", spec.mass, 0.001, 10.0, "kg")?;
        check_range("friction", spec.friction, 0.0, 2.0, "")?;
        check_range("stiffness", spec.stiffness, 0.0, 20_000.0, "N/m")?;
        for p in spec.position {
            check_range("position", p, -10.0, 10.0, "m")?;
        }
        let id = BodyId(self.bodies.len() as u32);
        let (body, collider) = self.world.insert(
            RigidBodyBuilder::dynamic()
                .translation(to_vector(spec.position))
                .can_sleep(false),
            spec.shape
                .collider()
                .mass(spec.mass)
                .friction(spec.friction)
                .user_data(u128::from(id.0)),
        );
        self.bodies.push(BodyInfo {
            collider,
            body: Some(body),
            stiffness: spec.stiffness,
        });
        Ok(id)
    }

    /// Holds a dynamic object rigidly at its present pose relative to the proxy (a grasp). The
    /// hand then feels its weight and its contacts.
    pub fn grasp(&mut self, id: BodyId) -> Result<(), HapticWorldError> {
        if let Some((held, _)) = self.held {
            return Err(HapticWorldError::AlreadyHolding(held));
        }
        let body = self
            .bodies
            .get(id.0 as usize)
            .and_then(|b| b.body)
            .ok_or(HapticWorldError::NoSuchObject(id))?;
        let (proxy_pose, object_pose) = match (
            self.world.bodies.get(self.proxy_body),
            self.world.bodies.get(body),
        ) {
            (Some(p), Some(o)) => (*p.position(), *o.position()),
            _ => return Err(HapticWorldError::NoSuchObject(id)),
        };
        // Joint frames: the proxy's frame at the identity, the object's frame at the proxy's pose
        // seen from the object, so the joint holds the present relative pose.
        let joint = FixedJointBuilder::new()
            .local_frame1(Pose::IDENTITY)
            .local_frame2(object_pose.inv_mul(&proxy_pose))
            .contacts_enabled(false);
        let handle = self
            .world
            .insert_impulse_joint(self.proxy_body, body, joint);
        self.held = Some((id, handle));
        Ok(())
    }

    /// Lets go of what the proxy holds (nothing if it holds nothing); returns what it held.
    pub fn release(&mut self) -> Option<BodyId> {
        let (id, handle) = self.held.take()?;
        self.world.remove_impulse_joint(handle);
        Some(id)
    }

    /// A force on the proxy besides the coupling, N, applied at every step until changed: a game's
    /// guidance (the coupling then carries it to the hand). Non-finite components count as 0.
    pub fn set_proxy_external_force(&mut self, force: [f64; 3]) {
        self.external_force = force.map(|f| if f.is_finite() { f } else { 0.0 });
    }

    /// What the proxy holds.
    pub fn held(&self) -> Option<BodyId> {
        self.held.map(|h| h.0)
    }

    /// A dynamic object's state.
    pub fn object_state(&self, id: BodyId) -> Result<ObjectState, HapticWorldError> {
        let body = self
            .bodies
            .get(id.0 as usize)
            .and_then(|b| b.body)
            .and_then(|h| self.world.bodies.get(h))
            .ok_or(HapticWorldError::NoSuchObject(id))?;
        let r = body.rotation();
        let up = *r * Vector::Z;
        Ok(ObjectState {
            position: from_vector(body.translation()),
            velocity: from_vector(body.linvel()),
            rotation: [r.x, r.y, r.z, r.w],
            axis: from_vector(up),
            tilt: up.z.clamp(-1.0, 1.0).acos(),
        })
    }

    /// Puts a dynamic object back at `position` (m), upright and at rest: a game's next
    /// repetition (the block pushed to its mark returns to its start). Refused for an obstacle, a
    /// held object, or a non-finite position.
    pub fn place_object(&mut self, id: BodyId, position: [f64; 3]) -> Result<(), HapticWorldError> {
        for p in position {
            check_range("position", p, -10.0, 10.0, "m")?;
        }
        if self.held.is_some_and(|(held, _)| held == id) {
            return Err(HapticWorldError::AlreadyHolding(id));
        }
        let body = self
            .bodies
            .get(id.0 as usize)
            .and_then(|b| b.body)
            .and_then(|h| self.world.bodies.get_mut(h))
            .ok_or(HapticWorldError::NoSuchObject(id))?;
        body.set_translation(to_vector(position), true);
        body.set_rotation(Rotation::IDENTITY, true);
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(AngVector::ZERO, true);
        Ok(())
    }

    /// The proxy's position, m.
    pub fn proxy_position(&self) -> [f64; 3] {
        self.world
            .bodies
            .get(self.proxy_body)
            .map_or([0.0; 3], |b| from_vector(b.translation()))
    }

    /// Moves the proxy (and what it holds) to `position` at rest, e.g. to the handle at the start
    /// of a game so the coupling does not jerk.
    pub fn reset_proxy(&mut self, position: [f64; 3]) {
        let mut position = position;
        if let Some(z) = self.config.planar {
            position[2] = z;
        }
        if let Some(b) = self.world.bodies.get_mut(self.proxy_body) {
            b.set_translation(to_vector(position), true);
            b.set_linvel(Vector::ZERO, true);
        }
    }

    /// Signed distance from the proxy's surface to the nearest obstacle (negative: penetration),
    /// m, looking no further than `max`; `None` when nothing is within `max`. For tests and the
    /// maze's penetration check.
    pub fn proxy_clearance(&self, max: f64) -> Option<f64> {
        let proxy = self.world.colliders.get(self.proxy_collider)?;
        let mut best: Option<f64> = None;
        for info in self.bodies.iter().filter(|b| b.body.is_none()) {
            let Some(other) = self.world.colliders.get(info.collider) else {
                continue;
            };
            if let Ok(Some(c)) = query::contact(
                proxy.position(),
                proxy.shape(),
                other.position(),
                other.shape(),
                max,
            ) {
                best = Some(best.map_or(c.dist, |b: f64| b.min(c.dist)));
            }
        }
        best
    }

    /// One fixed step from the latest handle state.
    pub fn step(&mut self, handle: &HandleMotion) -> HapticFrame {
        let mut handle = *handle;
        if let Some(z) = self.config.planar {
            handle.position[2] = z;
            handle.velocity[2] = 0.0;
        }
        let (x_p, v_p) = self
            .world
            .bodies
            .get(self.proxy_body)
            .map_or(([0.0; 3], [0.0; 3]), |b| {
                (from_vector(b.translation()), from_vector(b.linvel()))
            });
        let on_device =
            self.config
                .coupling
                .force_on_device(&handle.position, &handle.velocity, &x_p, &v_p);
        let on_proxy = on_device.map(|f| -f);
        if let Some(b) = self.world.bodies.get_mut(self.proxy_body) {
            b.reset_forces(false);
            b.add_force(to_vector(on_proxy), true);
            b.add_force(to_vector(self.external_force), true);
        }
        self.world.step();
        self.step += 1;

        let mut frame = HapticFrame {
            step: self.step,
            coupling: self.config.coupling,
            coupling_force_on_proxy: on_proxy,
            ..HapticFrame::default()
        };
        if let Some(b) = self.world.bodies.get(self.proxy_body) {
            frame.proxy_position = from_vector(b.translation());
            frame.proxy_velocity = from_vector(b.linvel());
        }
        self.collect_planes(&mut frame);
        frame
    }

    /// The contacts of the proxy and of what it holds, as planes through the proxy (deepest first;
    /// planes with nearly the same normal merged, keeping the deeper).
    fn collect_planes(&self, frame: &mut HapticFrame) {
        let proxy_position = frame.proxy_position;
        let held_collider = self
            .held
            .and_then(|(id, _)| self.bodies.get(id.0 as usize))
            .map(|b| b.collider);
        let margin = self.config.contact_margin;
        for own in std::iter::once(self.proxy_collider).chain(held_collider) {
            let Some(own_collider) = self.world.colliders.get(own) else {
                continue;
            };
            for pair in self.world.contact_pairs_with(own) {
                let other = if pair.collider1 == own {
                    pair.collider2
                } else {
                    pair.collider1
                };
                if Some(other) == held_collider || other == self.proxy_collider {
                    continue;
                }
                let Some(other_collider) = self.world.colliders.get(other) else {
                    continue;
                };
                let Some(info) = self.bodies.get(other_collider.user_data as usize) else {
                    continue;
                };
                let Ok(Some(contact)) = query::contact(
                    own_collider.position(),
                    own_collider.shape(),
                    other_collider.position(),
                    other_collider.shape(),
                    margin,
                ) else {
                    continue;
                };
                // normal1 points from our shape toward the other: free space is the opposite.
                let n = from_vector(-contact.normal1);
                let plane = ContactPlane {
                    normal: n,
                    offset: dot(&n, &proxy_position) - contact.dist,
                    stiffness: info.stiffness,
                    body: BodyId(other_collider.user_data as u32),
                    gap: contact.dist,
                };
                insert_plane(frame, plane);
            }
        }
    }
}

/// Adds a plane: merges with one of nearly the same normal (cos > 0.999, keeps the larger
/// offset), else inserts it keeping the deepest `MAX_CONTACT_PLANES` (smallest gap first). Ties
/// are broken by body id so the result does not depend on rapier's pair order.
fn insert_plane(frame: &mut HapticFrame, plane: ContactPlane) {
    let n = frame.plane_count.min(MAX_CONTACT_PLANES);
    for existing in frame.planes.iter_mut().take(n) {
        if dot(&existing.normal, &plane.normal) > 0.999 {
            if (plane.gap, plane.body) < (existing.gap, existing.body) {
                *existing = plane;
            }
            return;
        }
    }
    let mut at = n;
    while at > 0 {
        let prev = frame.planes[at - 1];
        if (prev.gap, prev.body) <= (plane.gap, plane.body) {
            break;
        }
        at -= 1;
    }
    if at >= MAX_CONTACT_PLANES {
        return;
    }
    let last = (n + 1).min(MAX_CONTACT_PLANES);
    for i in (at + 1..last).rev() {
        frame.planes[i] = frame.planes[i - 1];
    }
    frame.planes[at] = plane;
    frame.plane_count = last;
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    to_vector(*a).dot(to_vector(*b))
}

fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

fn from_vector(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[cfg(test)]
mod tests;
