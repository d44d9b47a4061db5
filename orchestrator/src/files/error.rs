//! Why an output was refused, or could not be written.

use std::path::{Path, PathBuf};

/// An output refused before anything was written (bad input: the CLI exits 2), or a write
/// that failed (the CLI exits 1). Every variant names the path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target is a symbolic link. Outputs never follow one: a link planted in a shared
    /// folder must not redirect a write onto another file.
    #[error(
        "refusing to write {}: it is a symbolic link (to {}); outputs never follow one, name the file itself",
        path.display(),
        to.display()
    )]
    Symlink {
        /// The output asked for.
        path: PathBuf,
        /// Where the link points.
        to: PathBuf,
    },
    /// The target exists and is not a regular file (a device, a directory, a fifo...).
    #[error("refusing to write {}: it is {what}; accepted: a regular file or a new name", path.display())]
    NotAFile {
        /// The output asked for.
        path: PathBuf,
        /// What it is, e.g. "a character device".
        what: &'static str,
    },
    /// The path names no file (`/`, `..`, empty).
    #[error("refusing to write {}: not a file name", path.display())]
    NoFileName {
        /// The output asked for.
        path: PathBuf,
    },
    /// The folder that would hold the output does not exist.
    #[error("cannot write {}: the folder {} does not exist", path.display(), folder.display())]
    NoFolder {
        /// The output asked for.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// What would hold the output is not a folder (`somefile/out.json`).
    #[error("cannot write {}: {} is not a folder", path.display(), folder.display())]
    NotAFolder {
        /// The output asked for.
        path: PathBuf,
        /// What should have been its folder.
        folder: PathBuf,
    },
    /// No file can be created in the output's folder (read-only, no permission, /proc).
    #[error("cannot write {}: cannot create a file in {}: {source}", path.display(), folder.display())]
    Unwritable {
        /// The output asked for.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
    /// Writing failed (no space left, an I/O error): the temporary file was removed and
    /// the target, if it existed, is unchanged.
    #[error("cannot write {}: {source}; nothing was written", path.display())]
    Write {
        /// The output asked for.
        path: PathBuf,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
}

impl OutputError {
    /// True when the output was refused before anything was written (a bad path, exit 2);
    /// false for a write that failed (exit 1).
    pub fn is_refusal(&self) -> bool {
        !matches!(self, OutputError::Write { .. })
    }

    /// The output the error is about.
    pub fn path(&self) -> &Path {
        match self {
            OutputError::Symlink { path, .. }
            | OutputError::NotAFile { path, .. }
            | OutputError::NoFileName { path }
            | OutputError::NoFolder { path, .. }
            | OutputError::NotAFolder { path, .. }
            | OutputError::Unwritable { path, .. }
            | OutputError::Write { path, .. } => path,
        }
    }

    /// A failed write of `path`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError {
        let path = path.to_path_buf();
        move |e| OutputError::Write { path, source: plain(e) }
    }
}

/// The system's error without the path `tempfile` appends to it (" at path ..."; every
/// message here names the path already), so it reads "No space left on device (os error 28)".
pub(crate) fn plain(e: std::io::Error) -> std::io::Error {
    if e.raw_os_error().is_some() {
        return e;
    }
    let text = e.to_string();
    match text.split_once(" at path ") {
        Some((reason, _)) => std::io::Error::new(e.kind(), reason.to_string()),
        None => e,
    }
}
