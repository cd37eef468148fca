//! The one error of a parameter out of range, for every file the crate reads: a world, an
//! experiment, the EA's and the network's settings.

use std::fmt;

/// A parameter out of range: its key as a file writes it (`right_wall.friction`,
/// `arms.islands.size`), its value as given, and what it must be.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{key} = {value}: {expected}")]
pub struct ParamError {
    pub key: String,
    pub value: String,
    pub expected: String,
}

impl ParamError {
    pub fn new(
        key: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        ParamError {
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// The same error with its key under `prefix`, as a larger file writes it (`world.`,
    /// `ea.`, `arms.islands.`).
    pub(crate) fn under(mut self, prefix: &str) -> Self {
        self.key.insert_str(0, prefix);
        self
    }
}
