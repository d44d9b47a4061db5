//! Why a recording could not be written or read.

use std::path::PathBuf;

/// A failure of recording or of reading a recording back, described for a user.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created or its header written.
    #[error("cannot write --record {}: {reason}", path.display())]
    Create {
        /// The file asked for.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Writing a tick or closing the file failed (nothing was left at the path).
    #[error("cannot write --record {}: {reason}; nothing was written", path.display())]
    Write {
        /// The file asked for.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file was refused (a link, a device...) or could not be put in place.
    #[error(transparent)]
    Output(#[from] swarm_orchestrator::files::OutputError),
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// No regular file, or over the size limit of a recording.
    #[error("cannot read {0}")]
    Input(#[from] swarm_protocol::files::ReadError),
    /// The bytes are not a complete recording of this program.
    #[error("not a complete swarm recording (MCAP): {0}")]
    Corrupt(String),
    /// One of the errors above, in the file at `path`.
    #[error("{}: {error}", path.display())]
    In {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        error: Box<RecordError>,
    },
}
