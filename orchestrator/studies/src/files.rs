//! The one file error of the studies: which file, what was being done to it, and the
//! system's reason, so the message says where to look; or an output the runtime's
//! [`swarm_orchestrator::files`] refused or failed to write.

use std::path::{Path, PathBuf};

use swarm_orchestrator::files::OutputError;

/// A file or folder the study could not read, create, open or write.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// Reading, creating or opening failed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// `read`, `create`, `open` or `write`.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
    /// An output was refused (a link, a device...) or its write failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl FileError {
    /// A closure for `map_err`: the error of doing `action` to `path`.
    pub fn on(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> FileError {
        let path = path.to_path_buf();
        move |source| FileError::Io { action, path, source }
    }
}
