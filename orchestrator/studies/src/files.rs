//! The one file error of the studies: which file, what was being done to it, and the
//! system's reason, so the message says where to look.

use std::path::{Path, PathBuf};

/// A file or folder the study could not read, create, open or write.
#[derive(Debug, thiserror::Error)]
#[error("cannot {action} {}: {source}", path.display())]
pub struct FileError {
    /// `read`, `create`, `open` or `write`.
    pub action: &'static str,
    /// The file or folder.
    pub path: PathBuf,
    /// The system's reason.
    #[source]
    pub source: std::io::Error,
}

impl FileError {
    /// A closure for `map_err`: the error of doing `action` to `path`.
    pub fn on(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> FileError {
        let path = path.to_path_buf();
        move |source| FileError { action, path, source }
    }
}
