//! Writing outputs: results, recordings, figures, manifests and reports are replaced
//! whole, never half-written, never through a link or onto a device, and every output path
//! can be checked before a command starts its work.
//!
//! - [`check`]: the pre-flight checks ([`check_output`], [`check_output_dir`]);
//! - [`staged`]: a temporary file next to the target, renamed onto it ([`Staged`],
//!   [`write_atomically`]), and [`open_append`] for the logs appended to;
//! - [`error`]: [`OutputError`], a refusal (bad input) or a failed write.

pub mod check;
pub mod error;
pub mod staged;

pub use check::{check_output, check_output_dir, check_target};
pub use error::OutputError;
pub use staged::{open_append, write_atomically, Staged};

#[cfg(test)]
mod tests;
