//! Configuration errors: each names the offending field and what it accepts.

use std::fmt;

/// Where in a TOML text: 1-based line and column (in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `text` (clamped to its end).
    pub fn of(text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location { line: before.matches('\n').count() + 1, column: before[line_start..].chars().count() + 1 }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// A scenario value that is missing, malformed or out of range.
///
/// The message always names the field (in the TOML's dotted form, e.g. `trial.robots`)
/// and the accepted values, so the user can fix it without reading the source. An error
/// found in a TOML text also says where ([`ConfigError::at`]), which the message leaves
/// out so that a caller can put the file's name in front (`file.toml:3:10: ...`).
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted path of the field, e.g. `degradation.faults.p`.
    pub field: String,
    /// What the field accepts, e.g. `an integer in [1, 10000]`.
    pub accepted: String,
    /// What was given, as the user wrote it (or a parser's description).
    pub got: String,
    /// Where the offending value (or key) is in the TOML text it came from, if it came
    /// from one.
    pub at: Option<Location>,
}

impl ConfigError {
    /// Builds an error for `field`, which accepts `accepted` but was given `got`.
    pub fn new(field: impl Into<String>, accepted: impl Into<String>, got: impl fmt::Display) -> Self {
        Self { field: field.into(), accepted: accepted.into(), got: got.to_string(), at: None }
    }

    /// The same error, located at `at`.
    pub fn at(self, at: Option<Location>) -> Self {
        Self { at, ..self }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid value for `{}`: got {}; accepted: {}", self.field, self.got, self.accepted)
    }
}

impl std::error::Error for ConfigError {}
