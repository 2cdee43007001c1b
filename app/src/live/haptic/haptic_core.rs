//! The pure part of the haptic thread ([`HapticCore`]): the game, pause and auto-play stepped
//! from the newest device state; no I/O, no clock, so tests run it tick by tick.

use super::*;

/// What one tick sends to the device.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickOutput {
    /// The game's output (none without a running game).
    pub output: GameOutput,
    /// Where the virtual patient should aim, when auto-playing and it changed.
    pub patient_aim: Option<[f64; 3]>,
}

/// The pure part of the haptic thread: game, pause, auto-play; no I/O, no clock.
#[derive(Debug, Default)]
pub struct HapticCore {
    game: Option<Box<dyn Game>>,
    pub(super) paused: bool,
    pub(super) auto_play: bool,
    last_aim: Option<[f64; 3]>,
    time: f64,
    events: Vec<GameEvent>,
    hand: HandState,
    rendered_force: [f64; 3],
    motor_force: [f64; 3],
}

impl HapticCore {
    /// Applies a command.
    pub fn apply(&mut self, command: HapticCommand) {
        match command {
            HapticCommand::Start(game) => {
                self.game = Some(game);
                self.paused = false;
                self.last_aim = None;
            }
            HapticCommand::Pause(p) => self.paused = p,
            HapticCommand::Stop => self.game = None,
            HapticCommand::AutoPlay(a) => {
                self.auto_play = a;
                self.last_aim = None;
            }
            HapticCommand::MarkViaPoint | HapticCommand::FinishTeaching => {
                let action = if matches!(command, HapticCommand::MarkViaPoint) {
                    TeachAction::MarkViaPoint
                } else {
                    TeachAction::Finish
                };
                if let Some(game) = self.game.as_mut() {
                    game.teach(action, self.time, &mut self.events);
                }
            }
            // The thread's business, not the core's.
            HapticCommand::Record(_) | HapticCommand::PatientLimbs(_) => {}
        }
    }

    /// One tick from the newest device state (`None`: none arrived yet). Events go to
    /// [`Self::take_events`].
    pub fn tick(&mut self, state: Option<&DeviceStateMsg>, dt: f64) -> TickOutput {
        self.time += dt;
        if let Some(s) = state {
            self.hand = HandState {
                position: [s.position[0], s.position[1], s.position[2]],
                velocity: [s.velocity[0], s.velocity[1], s.velocity[2]],
                force: [
                    s.measured_force[0],
                    s.measured_force[1],
                    s.measured_force[2],
                ],
            };
            self.rendered_force = [
                s.rendered_force[0],
                s.rendered_force[1],
                s.rendered_force[2],
            ];
            self.motor_force = [s.motor_force[0], s.motor_force[1], s.motor_force[2]];
        }
        let Some(game) = self.game.as_mut() else {
            return TickOutput::default();
        };
        if self.paused || state.is_none() {
            return TickOutput::default();
        }
        let output = game.step(&self.hand, &mut self.events);
        let mut patient_aim = None;
        if self.auto_play
            && let Some(aim) = game.patient_aim(&self.hand, self.time)
        {
            let moved = self.last_aim.is_none_or(|last| {
                (0..3)
                    .map(|i| (aim[i] - last[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    > 1e-3
            });
            if moved {
                self.last_aim = Some(aim);
                patient_aim = Some(aim);
            }
        }
        TickOutput {
            output,
            patient_aim,
        }
    }

    /// Haptic time, s (ticks × dt).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether the patient is exercising now: a game runs, not paused, over, or resting.
    pub fn exercising(&self) -> bool {
        !self.paused
            && self
                .game
                .as_ref()
                .is_some_and(|g| !g.is_done() && !g.resting())
    }

    /// The running game's progress as (done, total); (0, 0) without one.
    pub fn progress(&self) -> (usize, usize) {
        self.game.as_ref().map_or((0, 0), |g| g.progress())
    }

    /// The running game's repetitions as (finished, total), timed-out ones too; (0, 0) without.
    pub fn repetition(&self) -> (usize, usize) {
        self.game.as_ref().map_or((0, 0), |g| g.repetition())
    }

    /// The running game's waiting target's offset on the screen (m, − left, + right), from its
    /// scene ([`Scene::target_offset_x`]); builds the scene, so only for a rare event.
    pub fn target_offset_x(&self) -> Option<f64> {
        self.game.as_ref()?.scene(&self.hand).target_offset_x()
    }

    /// Whether a game runs and is over.
    pub fn game_done(&self) -> bool {
        self.game.as_ref().is_some_and(|g| g.is_done())
    }

    /// Moves the events of the last ticks out.
    pub fn take_events(&mut self) -> std::vec::Drain<'_, GameEvent> {
        self.events.drain(..)
    }

    /// The snapshot for the patient view (reads the game; changes nothing).
    pub fn snapshot(&self) -> Snapshot {
        let (scene, game, progress, done, resting) = match &self.game {
            Some(g) => (
                // On the grid: what is drawn, recorded and verified (SCENE_VERSION 4).
                g.scene(&self.hand).on_grid(),
                Some(g.kind()),
                g.progress(),
                g.is_done(),
                g.resting(),
            ),
            None => (Scene::default(), None, (0, 0), false, true),
        };
        Snapshot {
            time: self.time,
            scene: Arc::new(scene),
            hand: self.hand,
            rendered_force: self.rendered_force,
            motor_force: self.motor_force,
            game,
            progress,
            done,
            paused: self.paused,
            resting,
            arm: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rehab_games::event::EventKind;
    use rehab_games::exercise::Exercise;
    use rehab_games::therapy::TeachConfig;

    /// Teaching commands reach the teaching session; a refused mark comes back as a cue.
    #[test]
    fn via_points_are_marked_where_the_hand_is_and_refusals_become_cues() {
        let mut core = HapticCore::default();
        let game = Exercise::Teach(TeachConfig::default()).start().unwrap();
        core.apply(HapticCommand::Start(game));
        let at = |x: f64, y: f64| DeviceStateMsg {
            position: [x, y, 0.0, 0.0, 0.0, 0.0],
            ..DeviceStateMsg::default()
        };
        let mut marked = Vec::new();
        let mut cues = Vec::new();
        for (x, y) in [(0.0, 0.0), (0.002, 0.0), (0.05, 0.06)] {
            let out = core.tick(Some(&at(x, y)), 0.001);
            assert!(out.output.frame.is_none(), "teaching is transparent");
            core.apply(HapticCommand::MarkViaPoint);
            for e in core.take_events() {
                match e.kind {
                    EventKind::ViaPointMarked { position, .. } => marked.push(position),
                    EventKind::Feedback { cue } => cues.push(cue),
                    _ => {}
                }
            }
        }
        core.apply(HapticCommand::FinishTeaching);
        assert_eq!(marked, [[0.0, 0.0, 0.0], [0.05, 0.06, 0.0]]);
        assert!(cues.contains(&"via_point_too_close".to_owned()), "{cues:?}");
        assert!(core.game_done());
    }
}
