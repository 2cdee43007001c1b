//! What a game's step asks of the device, as the protocol's commands: the proxy and its contact
//! planes (`cmd/proxy`) and the assistance about a moving reference (`cmd/assistance`). The game
//! itself is a `Box<dyn Game>` built by `rehab_games::exercise::Exercise::start`; nothing here
//! knows a game by name.

use rehab_device::control_loop::{AssistanceCommand, ProxyCommand};
use rehab_device::profile::MAX_DOF;
pub use rehab_games::game::{AssistanceSpec, Game, GameOutput};

/// The proxy command for the device, if the step rendered a haptic frame.
pub fn proxy_command(output: &GameOutput, sequence: u64) -> Option<ProxyCommand> {
    output
        .frame
        .as_ref()
        .map(|f| ProxyCommand::from_haptic_frame(f, sequence))
}

/// A game's assistance as the device's command (the game's three axes, the rest zero).
pub fn assistance_command(spec: &AssistanceSpec) -> AssistanceCommand {
    fn six(v: [f64; 3]) -> [f64; MAX_DOF] {
        let mut out = [0.0; MAX_DOF];
        out[..3].copy_from_slice(&v);
        out
    }
    AssistanceCommand {
        sequence: 0,
        reference_position: six(spec.reference_position),
        reference_velocity: six(spec.reference_velocity),
        start: six(spec.start),
        target: six(spec.target),
        stiffness: spec.stiffness,
        damping: spec.damping,
        side_stiffness: six(spec.side_stiffness),
    }
}

#[cfg(test)]
mod tests {
    use rehab_games::exercise::Exercise;
    use rehab_games::game::HandState;
    use std::path::Path;

    #[test]
    fn every_shipped_preset_builds_a_game_that_steps() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/exercises");
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let exercise = Exercise::from_file(&path).unwrap();
            let mut game = exercise.start().unwrap();
            let mut events = Vec::new();
            let hand = HandState::default();
            for _ in 0..10 {
                game.step(&hand, &mut events);
            }
            assert!(!game.scene(&hand).items.is_empty(), "{path:?}");
            assert!(!events.is_empty(), "{path:?} emitted nothing");
        }
    }
}
