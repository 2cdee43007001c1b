//! The one error for a game's or exercise's parameter out of its range, naming the game, the
//! field and what is accepted.

/// A configuration value out of range, naming the field.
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
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(Self {
                game,
                field,
                value: value.to_string(),
                message: format!("expected {lo} to {hi}"),
            })
        }
    }
}
