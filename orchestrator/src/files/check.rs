//! The pre-flight checks of an output: what the target is, whether its folder exists and
//! takes a new file. A command runs them for every output before its work starts, so a bad
//! path costs nothing.

use std::fs::{FileType, Metadata};
use std::io::ErrorKind;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use super::error::{plain, OutputError};

/// What a file type is, for a message.
fn describe(t: FileType) -> &'static str {
    if t.is_dir() {
        "a directory"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_fifo() {
        "a fifo (named pipe)"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

fn classify(path: &Path, m: &Metadata) -> Result<(), OutputError> {
    let t = m.file_type();
    if t.is_symlink() {
        let to = std::fs::read_link(path).unwrap_or_default();
        return Err(OutputError::Symlink { path: path.into(), to });
    }
    if t.is_file() {
        return Ok(());
    }
    Err(OutputError::NotAFile { path: path.into(), what: describe(t) })
}

/// The folder that holds `path` (`.` for a bare name).
pub fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Refuses a target that exists and is not a regular file: a symbolic link (to anything),
/// a device, a directory, a fifo or a socket. A missing name is fine.
pub fn check_target(path: &Path) -> Result<(), OutputError> {
    if path.file_name().is_none() {
        return Err(OutputError::NoFileName { path: path.into() });
    }
    match std::fs::symlink_metadata(path) {
        Ok(m) => classify(path, &m),
        Err(e) if e.kind() == ErrorKind::NotFound => Ok(()),
        Err(e) if e.kind() == ErrorKind::NotADirectory => {
            Err(OutputError::NotAFolder { path: path.into(), folder: folder_of(path).into() })
        }
        Err(e) => {
            Err(OutputError::Unwritable { path: path.into(), folder: folder_of(path).into(), source: e })
        }
    }
}

/// The folder of `path` must exist and be a folder.
pub(crate) fn check_folder(path: &Path) -> Result<(), OutputError> {
    let folder = folder_of(path);
    let err = |e: std::io::Error| match e.kind() {
        ErrorKind::NotFound => OutputError::NoFolder { path: path.into(), folder: folder.into() },
        ErrorKind::NotADirectory => OutputError::NotAFolder { path: path.into(), folder: folder.into() },
        _ => OutputError::Unwritable { path: path.into(), folder: folder.into(), source: e },
    };
    match std::fs::metadata(folder) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(OutputError::NotAFolder { path: path.into(), folder: folder.into() }),
        Err(e) => Err(err(e)),
    }
}

/// Creates and removes a file in `folder`: the honest test of writability (permission
/// bits do not stop root; a read-only mount or /proc does).
fn probe(path: &Path, folder: &Path) -> Result<(), OutputError> {
    tempfile::Builder::new()
        .prefix(".swarm-probe.")
        .tempfile_in(folder)
        .map(drop)
        .map_err(|e| OutputError::Unwritable { path: path.into(), folder: folder.into(), source: plain(e) })
}

/// The pre-flight check of an output file: its folder exists and takes a new file, and the
/// target is a regular file or a new name (see [`check_target`]).
pub fn check_output(path: &Path) -> Result<(), OutputError> {
    check_target(path)?;
    check_folder(path)?;
    probe(path, folder_of(path))
}

/// The pre-flight check of an output folder that is created if missing: an existing one
/// must be a folder (not a link to one) that takes a new file; for a missing one, its
/// nearest existing ancestor must.
pub fn check_output_dir(dir: &Path) -> Result<(), OutputError> {
    let unwritable =
        |folder: &Path, e| OutputError::Unwritable { path: dir.into(), folder: folder.into(), source: e };
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.is_dir() => return probe(dir, dir),
        Ok(m) if m.file_type().is_symlink() => return classify(dir, &m),
        Ok(_) => return Err(OutputError::NotAFolder { path: dir.into(), folder: dir.into() }),
        Err(e) if e.kind() == ErrorKind::NotFound => {}
        Err(e) if e.kind() == ErrorKind::NotADirectory => {
            return Err(OutputError::NotAFolder { path: dir.into(), folder: nearest(dir) })
        }
        Err(e) => return Err(unwritable(dir, e)),
    }
    let ancestor = nearest(dir);
    match std::fs::metadata(&ancestor) {
        Ok(m) if m.is_dir() => probe(dir, &ancestor),
        Ok(_) => Err(OutputError::NotAFolder { path: dir.into(), folder: ancestor }),
        Err(e) => Err(unwritable(&ancestor, e)),
    }
}

/// The nearest ancestor of `dir` that exists (as anything).
fn nearest(dir: &Path) -> PathBuf {
    dir.ancestors()
        .skip(1)
        .map(|a| if a.as_os_str().is_empty() { Path::new(".") } else { a })
        .find(|a| std::fs::symlink_metadata(a).is_ok())
        .unwrap_or(Path::new("/"))
        .to_path_buf()
}
