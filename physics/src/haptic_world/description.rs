//! What a haptic world is made of and what its step returns: the world's configuration, obstacle
//! shapes and dynamic objects, and the frame (proxy state, coupling, contact planes) the device
//! renders.

use super::*;

/// Configuration of the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HapticWorldConfig {
    /// Fixed step, s (1e-4–0.01). Default 0.001 s (1 kHz).
    pub dt: f64,
    /// Radius of the proxy sphere, m (0.002–0.05). Default 0.006 m.
    pub proxy_radius: f64,
    /// Mass of the proxy, kg (0.005–2). Default 0.05 kg. With the coupling gains it sets the
    /// proxy's own resonance `√(K_c/m)`, which must stay well under the step's Nyquist rate.
    pub proxy_mass: f64,
    /// Coupling gains the device renders and the proxy feels.
    pub coupling: VirtualCoupling,
    /// Lock the proxy to the horizontal plane z = this height (m): planar games. `None`: 3D.
    pub planar: Option<f64>,
    /// Gravity, m/s², acting on dynamic objects (never on the proxy). Default (0, 0, −9.81).
    pub gravity: [f64; 3],
    /// Contacts within this gap are reported as planes, m (0–0.01). Default 0.001 m.
    pub contact_margin: f64,
    /// Where the proxy starts, m.
    pub proxy_start: [f64; 3],
}

impl Default for HapticWorldConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            proxy_radius: 0.006,
            proxy_mass: 0.05,
            coupling: VirtualCoupling::default(),
            planar: None,
            gravity: [0.0, 0.0, -9.81],
            contact_margin: 0.001,
            proxy_start: [0.0; 3],
        }
    }
}

impl HapticWorldConfig {
    /// The lightest proxy (kg) that keeps the explicit coupling stable for `stiffness` (N/m) at
    /// step `dt` (s): `√(K_c/m)·dt ≤ 0.2` (rapier's symplectic Euler is stable below 2; 10×
    /// margin).
    pub fn min_proxy_mass(stiffness: f64, dt: f64) -> f64 {
        stiffness * (dt / 0.2).powi(2)
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check_range("dt", self.dt, 1e-4, 0.01, "s")?;
        check_range("proxy_radius", self.proxy_radius, 0.002, 0.05, "m")?;
        check_range("proxy_mass", self.proxy_mass, 0.005, 2.0, "kg")?;
        non_negative("coupling_stiffness", self.coupling.stiffness, "N/m")?;
        non_negative("coupling_damping", self.coupling.damping, "N·s/m")?;
        check_range("contact_margin", self.contact_margin, 0.0, 0.01, "m")?;
        // Explicit coupling on the proxy: keep ω·dt small (see `min_proxy_mass`).
        let omega_dt = (self.coupling.stiffness / self.proxy_mass).sqrt() * self.dt;
        if omega_dt > 0.2 {
            return Err(ParameterError::Inconsistent(format!(
                "proxy_mass = {} kg is too light for coupling_stiffness = {} N/m at dt = {} s: \
                 √(K_c/m)·dt = {omega_dt:.3} must be ≤ 0.2; use ≥ {:.4} kg",
                self.proxy_mass,
                self.coupling.stiffness,
                self.dt,
                Self::min_proxy_mass(self.coupling.stiffness, self.dt)
            )));
        }
        for g in self.gravity {
            check_range("gravity", g, -50.0, 50.0, "m/s²")?;
        }
        for p in self.proxy_start {
            check_range("proxy_start", p, -5.0, 5.0, "m")?;
        }
        if let Some(z) = self.planar {
            check_range("planar", z, -5.0, 5.0, "m")?;
        }
        Ok(())
    }
}

/// A collider's shape, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    /// A box with half extents.
    Cuboid {
        /// Half extents, m.
        half_extents: [f64; 3],
    },
    /// An upright (z-axis) cylinder.
    Cylinder {
        /// Half height, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
    },
    /// A sphere.
    Ball {
        /// Radius, m.
        radius: f64,
    },
}

impl ObstacleShape {
    pub(super) fn validate(&self) -> Result<(), ParameterError> {
        match *self {
            Self::Cuboid { half_extents } => {
                for h in half_extents {
                    check_range("half_extents", h, 1e-4, 10.0, "m")?;
                }
            }
            Self::Cylinder {
                half_height,
                radius,
            } => {
                check_range("half_height", half_height, 1e-4, 10.0, "m")?;
                check_range("radius", radius, 1e-4, 10.0, "m")?;
            }
            Self::Ball { radius } => {
                check_range("radius", radius, 1e-4, 10.0, "m")?;
            }
        }
        Ok(())
    }

    pub(super) fn collider(&self) -> ColliderBuilder {
        match *self {
            Self::Cuboid { half_extents: h } => ColliderBuilder::cuboid(h[0], h[1], h[2]),
            // rapier's cylinders stand on y; ours stand on z.
            Self::Cylinder {
                half_height,
                radius,
            } => ColliderBuilder::cylinder(half_height, radius).rotation(Vector::new(
                std::f64::consts::FRAC_PI_2,
                0.0,
                0.0,
            )),
            Self::Ball { radius } => ColliderBuilder::ball(radius),
        }
    }
}

/// Which obstacle or object a contact is with (the order they were added, from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct BodyId(pub u32);

/// A contact at the proxy (or at the object it holds) as a plane in handle coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactPlane {
    /// Unit normal into free space.
    pub normal: [f64; 3],
    /// Offset, m: the hand is inside when `normal·x < offset`.
    pub offset: f64,
    /// Stiffness the device renders, N/m.
    pub stiffness: f64,
    /// What is touched.
    pub body: BodyId,
    /// Signed gap at the proxy (negative: penetration), m.
    pub gap: f64,
}

/// What one step produces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HapticFrame {
    /// Step number (from 1).
    pub step: u64,
    /// Proxy position after the step, m.
    pub proxy_position: [f64; 3],
    /// Proxy velocity after the step, m/s.
    pub proxy_velocity: [f64; 3],
    /// The coupling gains for the device.
    pub coupling: VirtualCoupling,
    /// The force the coupling applied to the proxy during this step, N (the device renders the
    /// opposite on the hand, from its own fresher position).
    pub coupling_force_on_proxy: [f64; 3],
    /// Contact planes (the first `plane_count`).
    pub planes: [ContactPlane; MAX_CONTACT_PLANES],
    /// Planes in use.
    pub plane_count: usize,
}

impl HapticFrame {
    /// The planes in use.
    pub fn planes(&self) -> &[ContactPlane] {
        &self.planes[..self.plane_count.min(MAX_CONTACT_PLANES)]
    }

    /// The same frame seen in a world mirrored about the plane x = 0 (left-arm play of a scene
    /// built for the right arm): x of positions, velocities, forces and normals negated; plane
    /// offsets are unchanged (n·x is invariant when both flip).
    pub fn mirrored_x(&self) -> Self {
        let mut m = *self;
        m.proxy_position[0] = -m.proxy_position[0];
        m.proxy_velocity[0] = -m.proxy_velocity[0];
        m.coupling_force_on_proxy[0] = -m.coupling_force_on_proxy[0];
        for p in m.planes.iter_mut() {
            p.normal[0] = -p.normal[0];
        }
        m
    }

    /// The force the device would render at `hand` (coupling + planes), N: what the patient
    /// feels, for tests and for logging; the device computes it itself.
    pub fn force_on_hand(&self, hand: &HandleMotion) -> [f64; 3] {
        let mut f = self.coupling.force_on_device(
            &hand.position,
            &hand.velocity,
            &self.proxy_position,
            &self.proxy_velocity,
        );
        for p in self.planes() {
            let depth = p.offset - dot(&p.normal, &hand.position);
            if depth > 0.0 {
                for (fi, ni) in f.iter_mut().zip(p.normal) {
                    *fi += p.stiffness * depth * ni;
                }
            }
        }
        f
    }
}

/// The device's handle as the world last heard of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandleMotion {
    /// Position, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
}

/// A dynamic object's description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectSpec {
    /// Shape.
    pub shape: ObstacleShape,
    /// Initial position of its centre, m.
    pub position: [f64; 3],
    /// Mass, kg (0.001–10).
    pub mass: f64,
    /// Friction coefficient (0–2).
    pub friction: f64,
    /// Stiffness the hand feels when the object touches something while held, or when the proxy
    /// pushes it, N/m.
    pub stiffness: f64,
}

/// A dynamic object's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectState {
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Orientation as a unit quaternion (x, y, z, w).
    pub rotation: [f64; 4],
    /// The object's z axis in world coordinates (a unit vector; (0, 0, 1) when upright).
    pub axis: [f64; 3],
    /// Angle between the object's z axis and the world's z axis, rad (tilt).
    pub tilt: f64,
}

impl Default for ObjectState {
    /// At rest at the origin, upright.
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            velocity: [0.0; 3],
            rotation: [0.0, 0.0, 0.0, 1.0],
            axis: [0.0, 0.0, 1.0],
            tilt: 0.0,
        }
    }
}
