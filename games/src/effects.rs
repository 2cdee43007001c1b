//! Motion that answers the patient, as scene items computed from a game's own clock (so a replay
//! draws the same frames): the next target pulsing, a burst where a target was reached, a lit
//! wall where the hand touches it. Chosen timings (no seed gives them): a pulse of 1.2 Hz and
//! ±15 % of the radius, a burst of 0.6 s expanding to 4 radii, a wall's light fading over 0.5 s.

use crate::scene::{Colour, SceneItem, Shape};

/// The pulse's frequency, Hz.
pub const PULSE_FREQUENCY: f64 = 1.2;
/// The pulse's depth, a fraction of the radius.
pub const PULSE_DEPTH: f64 = 0.15;
/// How long a burst lasts, s.
pub const BURST_DURATION: f64 = 0.6;
/// Sparks in a burst.
pub const BURST_SPARKS: usize = 8;
/// How long a touched wall stays lit after the touch, s.
pub const WALL_GLOW_DURATION: f64 = 0.5;

/// The radius (m) of a target of `radius` (m) shown `since` s ago: it swells and shrinks while it
/// waits, starting from its own size.
pub fn pulse(radius: f64, since: f64) -> f64 {
    if since < 0.0 {
        return radius;
    }
    radius * (1.0 + PULSE_DEPTH * (std::f64::consts::TAU * PULSE_FREQUENCY * since).sin())
}

/// The sparks (`fx_burst_…`) of a target of `radius` (m) at `centre` (m) reached `since` s ago,
/// flying out in the plane `plane` (0: xy, seen from above; 1: xz, seen from the front) and
/// fading; none once the burst is over.
pub fn burst(centre: [f64; 3], radius: f64, since: f64, plane: usize) -> Vec<SceneItem> {
    if !(0.0..BURST_DURATION).contains(&since) {
        return Vec::new();
    }
    let t = since / BURST_DURATION;
    // Out fast, then slowing (ease-out), from the target's rim to 4 radii.
    let distance = radius * (1.0 + 3.0 * (1.0 - (1.0 - t).powi(2)));
    let mut colour = Colour::GOAL.mix(Colour::TARGET, 0.5);
    colour.0[3] = (1.0 - t) as f32;
    (0..BURST_SPARKS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / BURST_SPARKS as f64;
            let (c, s) = (a.cos() * distance, a.sin() * distance);
            let offset = if plane == 0 { [c, s, 0.0] } else { [c, 0.0, s] };
            SceneItem {
                name: format!("fx_burst_{k}"),
                shape: Shape::Sphere {
                    radius: radius * 0.25 * (1.0 - 0.5 * t),
                },
                position: [
                    centre[0] + offset[0],
                    centre[1] + offset[1],
                    centre[2] + offset[2],
                ],
                colour,
                material: Default::default(),
            }
        })
        .collect()
}

/// A wall's colour when the hand last touched it `since` s ago: lit, fading back to `base`.
pub fn wall_glow(base: Colour, since: f64) -> Colour {
    if !(0.0..WALL_GLOW_DURATION).contains(&since) {
        return base;
    }
    Colour::WALL_LIT.mix(base, since / WALL_GLOW_DURATION)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pulse_swells_and_shrinks_about_the_radius() {
        assert_eq!(pulse(0.02, 0.0), 0.02);
        let quarter = 0.25 / PULSE_FREQUENCY;
        assert!((pulse(0.02, quarter) - 0.023).abs() < 1e-12);
        assert!((pulse(0.02, 3.0 * quarter) - 0.017).abs() < 1e-12);
        assert_eq!(pulse(0.02, -1.0), 0.02);
    }

    #[test]
    fn a_burst_flies_out_fades_and_ends() {
        let early = burst([0.1, 0.0, 0.0], 0.02, 0.05, 0);
        let late = burst([0.1, 0.0, 0.0], 0.02, 0.5, 0);
        assert_eq!(early.len(), BURST_SPARKS);
        let reach = |items: &[SceneItem]| (items[0].position[0] - 0.1).abs();
        assert!(reach(&late) > reach(&early));
        assert!(late[0].colour.0[3] < early[0].colour.0[3]);
        assert!(burst([0.0; 3], 0.02, BURST_DURATION, 0).is_empty());
        assert!(burst([0.0; 3], 0.02, -0.1, 0).is_empty());
        // Seen from the front, the sparks fly in x and z.
        let front = burst([0.0; 3], 0.02, 0.2, 1);
        assert!(front.iter().all(|i| i.position[1] == 0.0));
        assert!(front.iter().any(|i| i.position[2].abs() > 0.02));
    }

    #[test]
    fn a_touched_wall_lights_and_fades_back() {
        assert_eq!(wall_glow(Colour::WALL, 0.0), Colour::WALL_LIT);
        let half = wall_glow(Colour::WALL, WALL_GLOW_DURATION / 2.0);
        assert_ne!(half, Colour::WALL);
        assert_ne!(half, Colour::WALL_LIT);
        assert_eq!(wall_glow(Colour::WALL, WALL_GLOW_DURATION), Colour::WALL);
        assert_eq!(wall_glow(Colour::WALL, f64::INFINITY), Colour::WALL);
    }
}
