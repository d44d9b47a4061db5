//! Configuration errors: each names the offending field and what it accepts.

use std::fmt;

/// A scenario value that is missing, malformed or out of range.
///
/// The message always names the field (in the TOML's dotted form, e.g. `trial.robots`)
/// and the accepted values, so the user can fix it without reading the source.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted path of the field, e.g. `degradation.faults.p`.
    pub field: String,
    /// What the field accepts, e.g. `an integer in [1, 1000]`.
    pub accepted: String,
    /// What was given, as the user wrote it (or a parser's description).
    pub got: String,
}

impl ConfigError {
    /// Builds an error for `field`, which accepts `accepted` but was given `got`.
    pub fn new(field: impl Into<String>, accepted: impl Into<String>, got: impl fmt::Display) -> Self {
        Self { field: field.into(), accepted: accepted.into(), got: got.to_string() }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid value for `{}`: got {}; accepted: {}", self.field, self.got, self.accepted)
    }
}

impl std::error::Error for ConfigError {}
