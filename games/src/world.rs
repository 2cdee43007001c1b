//! Building the haptic worlds of the games: one proxy set-up, one way to report a world's error as
//! a configuration error of the game, and the table the daily-living tasks share.

use crate::clock::{ConfigError, HandState};
use rehab_physics::VirtualCoupling;
use rehab_physics::haptic_world::{
    BodyId, HandleMotion, HapticWorld, HapticWorldConfig, HapticWorldError, ObstacleShape,
};

/// Half extents of the table top, m (bigger than any workspace we ship).
const TABLE_HALF_EXTENTS: [f64; 3] = [0.5, 0.5, 0.02];
/// The lightest proxy a game uses, kg.
const MIN_PROXY_MASS: f64 = 0.05;

/// A haptic-world error as a configuration error of `game`.
pub(crate) fn world_error(game: &'static str) -> impl Fn(HapticWorldError) -> ConfigError {
    move |e| ConfigError {
        game,
        field: "haptic world",
        value: String::new(),
        message: e.to_string(),
    }
}

/// Where and how a game's proxy starts.
pub(crate) struct ProxySetup {
    /// Haptic step, s.
    pub dt: f64,
    /// Proxy radius, m.
    pub radius: f64,
    /// Coupling stiffness, N/m.
    pub coupling_stiffness: f64,
    /// Coupling damping, N·s/m.
    pub coupling_damping: f64,
    /// Planar games: the plane's height, m.
    pub planar: Option<f64>,
    /// Start, m.
    pub start: [f64; 3],
}

/// An empty world with the game's proxy, heavy enough for its coupling at its step.
pub(crate) fn proxy_world(game: &'static str, p: &ProxySetup) -> Result<HapticWorld, ConfigError> {
    HapticWorld::new(HapticWorldConfig {
        dt: p.dt,
        proxy_radius: p.radius,
        coupling: VirtualCoupling {
            stiffness: p.coupling_stiffness,
            damping: p.coupling_damping,
        },
        planar: p.planar,
        proxy_start: p.start,
        proxy_mass: HapticWorldConfig::min_proxy_mass(p.coupling_stiffness, p.dt)
            .max(MIN_PROXY_MASS),
        ..HapticWorldConfig::default()
    })
    .map_err(world_error(game))
}

/// Adds the table: its top at `height` (m), felt with `stiffness` (N/m).
pub(crate) fn add_table(
    world: &mut HapticWorld,
    game: &'static str,
    height: f64,
    stiffness: f64,
) -> Result<BodyId, ConfigError> {
    world
        .add_obstacle(
            ObstacleShape::Cuboid {
                half_extents: TABLE_HALF_EXTENTS,
            },
            [0.0, 0.0, height - TABLE_HALF_EXTENTS[2]],
            stiffness,
        )
        .map_err(world_error(game))
}

/// The hand on a one-axis robot as the haptic world's handle: its first axis along x, nothing
/// across (the other coordinates of a one-axis device are not measured).
pub(crate) fn first_axis_handle(hand: &HandState) -> HandleMotion {
    HandleMotion {
        position: [hand.position[0], 0.0, 0.0],
        velocity: [hand.velocity[0], 0.0, 0.0],
    }
}
