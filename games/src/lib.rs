//! Therapy games and what is measured while they are played.
//!
//! # What belongs here
//! - Games (clock, maze, activities of daily living such as the drinking task): their rules and
//!   state, stepped on a fixed time step from the haptic state, a render-agnostic description of
//!   what to draw, what the haptic world contains, and the events they emit.
//! - Exercises and session structure, movement metrics (segmentation, smoothness, indicators) and
//!   difficulty adaptation.
//!
//! # What does not
//! Rendering (wgpu, egui), networking (zenoh) and hardware. A game never knows how it is drawn.
//! Every game and exercise type implements [`game::Game`]. Depends on
//! `rehab-physics`, and on `rustfft` for spectra.

pub mod activity;
pub mod block;
pub mod body;
pub mod bricks;
pub mod circle;
pub mod clock;
mod config_error;
pub mod cue;
pub mod drinking;
pub mod effects;
pub mod event;
pub mod exercise;
pub mod game;
pub mod gates;
pub mod language;
pub mod maze;
pub mod metrics;
pub mod parameters;
pub mod plan;
pub mod scene;
mod scene_grid;
pub mod slosh;
pub mod therapy;
pub mod wiping;
mod world;

/// The control core this crate builds on, re-exported so games name one path.
pub use rehab_physics as physics;
