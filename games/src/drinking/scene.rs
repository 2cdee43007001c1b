//! What the drinking task draws: the table and the glass's place on it, the glass and its liquid,
//! the mouth and the rest position, the hand, and the phase's instruction with its timers.

use super::*;
use crate::language::Phrase;

/// The water in the glass (translucent).
const WATER: Colour = Colour([0.3, 0.55, 0.95, 0.7]);

impl DrinkingTask {
    /// What to draw: the table, the glass (tilted as it is, with its liquid level), the place
    /// mark, the mouth target, the hand, and the instruction for this phase.
    pub fn scene(&self) -> Scene {
        let c = &self.config;
        let glass = self.world.object_state(self.glass).unwrap_or_default();
        let axis = glass.axis;
        let mut items = vec![
            SceneItem {
                name: "table".into(),
                shape: Shape::Cuboid {
                    half_extents: [0.35, 0.3, 0.02],
                },
                position: [0.0, 0.0, c.table_height - 0.02],
                colour: Colour::TABLE,
                material: Material::WOOD,
            },
            SceneItem {
                name: "place".into(),
                shape: Shape::Cylinder {
                    half_height: 0.001,
                    radius: c.glass_radius + c.place_tolerance,
                    axis: [0.0, 0.0, 1.0],
                },
                position: [
                    c.glass_position()[0],
                    c.glass_position()[1],
                    c.table_height + 0.001,
                ],
                colour: if self.phase == DrinkingPhase::ReturnGlass {
                    Colour::GOAL
                } else {
                    Colour::INACTIVE
                },
                material: Default::default(),
            },
            SceneItem {
                name: "glass".into(),
                shape: Shape::Cylinder {
                    half_height: c.glass_height / 2.0,
                    radius: c.glass_radius,
                    axis,
                },
                position: glass.position,
                colour: Colour::GLASS,
                material: Material::GLASS,
            },
        ];
        let level = c.glass_height * c.fill * self.slosh.remaining();
        items.push(SceneItem {
            name: "liquid".into(),
            shape: Shape::Cylinder {
                half_height: level / 2.0,
                radius: c.glass_radius * 0.92,
                axis,
            },
            position: [
                glass.position[0] + axis[0] * (level - c.glass_height) / 2.0,
                glass.position[1] + axis[1] * (level - c.glass_height) / 2.0,
                glass.position[2] + axis[2] * (level - c.glass_height) / 2.0,
            ],
            colour: WATER,
            material: Material::GLASS,
        });
        // The free surface, moving with the sloshing model: a thin disc on top of the water,
        // normal to its slope.
        let [sx, sy] = self.slosh.surface_slope();
        let n = (sx * sx + sy * sy + 1.0).sqrt();
        if level > 0.0 {
            items.push(SceneItem {
                name: "liquid_surface".into(),
                shape: Shape::Cylinder {
                    half_height: 0.0008,
                    radius: c.glass_radius * 0.92,
                    axis: [-sx / n, -sy / n, 1.0 / n],
                },
                position: [
                    glass.position[0] + axis[0] * (level - c.glass_height / 2.0),
                    glass.position[1] + axis[1] * (level - c.glass_height / 2.0),
                    glass.position[2] + axis[2] * (level - c.glass_height / 2.0),
                ],
                colour: WATER.mix(Colour::WINDOW, 0.4),
                material: Default::default(),
            });
        }
        if matches!(
            self.phase,
            DrinkingPhase::CarryToMouth | DrinkingPhase::Drink
        ) {
            items.push(SceneItem {
                name: "mouth".into(),
                shape: Shape::Sphere {
                    radius: c.mouth_tolerance,
                },
                position: c.arm.mouth(),
                colour: Colour::TARGET,
                material: Material::PLASTIC,
            });
        }
        if self.phase == DrinkingPhase::ReturnToRest {
            items.push(SceneItem {
                name: "rest".into(),
                shape: Shape::Sphere {
                    radius: c.rest_tolerance,
                },
                position: c.rest_position(),
                colour: Colour::TARGET,
                material: Material::PLASTIC,
            });
        }
        items.push(SceneItem {
            name: "hand".into(),
            shape: Shape::Sphere {
                radius: c.proxy_radius,
            },
            position: self.world.proxy_position(),
            colour: Colour::HAND,
            material: Material::PLASTIC,
        });
        let mut text = vec![Phrase::new(self.phase.instruction())];
        if self.phase == DrinkingPhase::Drink {
            let held = self.dwell_since.map_or(0.0, |t| self.time - t);
            text.push(Phrase::new("seconds-left").number(
                "seconds",
                (c.drink_time - held).max(0.0).ceil(),
                0,
            ));
        }
        if let Some(o) = &self.outcome
            && o.completed
        {
            text.push(
                Phrase::new("drinking-score")
                    .number("score", o.score * 100.0, 0)
                    .number("kept", o.remaining * 100.0, 0),
            );
        }
        Scene {
            items,
            text,
            camera: CameraPreset::Perspective,
        }
    }
}
