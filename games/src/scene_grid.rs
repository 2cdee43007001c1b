//! A scene's positions and lengths on the binary grid of 2⁻²⁰ m ([`rehab_physics::grid`]): what
//! the app draws, records and verifies. Nobody sees a micrometre; a recording of 60 scenes a
//! second, and Foxglove's copy of them, compress to half once the floats' noisy low bits are gone
//! (BENCHMARKS.md, issue 20).

use crate::scene::{Scene, Shape};
use rehab_physics::grid::{POSITION_PLACES, all_on_grid, on_grid};

fn point(p: &mut [f64; 3]) {
    all_on_grid(p, POSITION_PLACES);
}

fn length(x: &mut f64) {
    *x = on_grid(*x, POSITION_PLACES);
}

impl Scene {
    /// This scene with every position, length and axis on the grid.
    pub fn on_grid(mut self) -> Self {
        for item in &mut self.items {
            point(&mut item.position);
            match &mut item.shape {
                Shape::Sphere { radius } => length(radius),
                Shape::Segment { from, to, width } => {
                    point(from);
                    point(to);
                    length(width);
                }
                Shape::Cuboid { half_extents } => point(half_extents),
                Shape::Cylinder {
                    half_height,
                    radius,
                    axis,
                } => {
                    length(half_height);
                    length(radius);
                    point(axis);
                }
                Shape::Mesh { .. } => {}
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    #[test]
    fn a_scene_on_the_grid_moves_nothing_by_more_than_half_a_step() {
        let scene = Scene::idle([0.123_456_7, -0.098_765_4, 0.011_111_1]);
        let on = scene.clone().on_grid();
        let step = 2f64.powi(-20);
        assert_eq!(scene.items.len(), on.items.len());
        for (a, b) in scene.items.iter().zip(&on.items) {
            for (x, y) in a.position.iter().zip(&b.position) {
                assert!((x - y).abs() <= step / 2.0, "{} moved {x} → {y}", a.name);
                assert_eq!((y / step).fract(), 0.0, "{} is off the grid", a.name);
            }
        }
        assert_eq!(on.clone().on_grid(), on, "on the grid twice is once");
    }
}
