//! The one error for a game's or exercise's configuration, naming the game, the field and what is
//! accepted. A value out of its range is checked by the project's one range check
//! ([`rehab_physics::OutOfRange`]) and carried here with the game that refused it.

use rehab_physics::OutOfRange;

/// A configuration value refused, naming the game and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{game} configuration: {field} = {value}: {message}")]
pub struct ConfigError {
    /// The game.
    pub game: &'static str,
    /// The field.
    pub field: &'static str,
    /// Its value, as written.
    pub value: String,
    /// What is accepted.
    pub message: String,
}

impl ConfigError {
    /// `Ok` when `value` is finite and in `[lo, hi]`, else the error naming `game` and `field`.
    pub fn check_range(
        game: &'static str,
        field: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    ) -> Result<(), Self> {
        OutOfRange::check(field, value, lo, hi, "")
            .map(|_| ())
            .map_err(|e| Self::out_of_range(game, field, &e))
    }

    /// The range error `e` of `game`'s `field` (the field's name is the configuration's, not the
    /// physics parameter's where a game hands a value on), in the games' words: "expected 0.02 to
    /// 0.4".
    pub fn out_of_range(game: &'static str, field: &'static str, e: &OutOfRange) -> Self {
        Self {
            game,
            field,
            value: e.value.to_string(),
            message: format!("expected {} to {}", e.min, e.max),
        }
    }
}
