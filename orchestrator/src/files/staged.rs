//! Writing an output through a temporary file next to it: created with a random name and
//! `O_CREAT | O_EXCL` (so a name planted in a shared folder, a link included, is never
//! opened), written, fsynced, and renamed onto the target only if the target is still a
//! regular file or a missing name. On any failure the temporary file is removed and the
//! target is untouched.

use std::fs::{File, OpenOptions, Permissions};
use std::io::Write;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use super::check::{check_folder, check_target, folder_of};
use super::error::{plain, OutputError};

/// An output being written: a temporary file in the target's folder, with the target's
/// extension (for writers that pick the format from the name). [`Staged::commit`] puts it
/// in place; dropping it uncommitted removes it.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    temp: NamedTempFile,
}

impl Staged {
    /// Checks `target` (a regular file or a new name, in a folder that exists) and creates
    /// the temporary file beside it.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        check_target(target)?;
        check_folder(target)?;
        let folder = folder_of(target);
        let name = target.file_name().expect("check_target refuses a path without a name");
        let suffix = match target.extension() {
            Some(ext) => format!(".tmp.{}", ext.to_string_lossy()),
            None => ".tmp".into(),
        };
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{}.", name.to_string_lossy()))
            .suffix(&suffix)
            // what a plain create would give (the umask applies); a replaced file keeps its mode
            .permissions(Permissions::from_mode(0o666))
            .tempfile_in(folder)
            .map_err(|e| OutputError::Unwritable {
                path: target.into(),
                folder: folder.into(),
                source: plain(e),
            })?;
        if let Ok(m) = std::fs::symlink_metadata(target) {
            temp.as_file().set_permissions(m.permissions()).map_err(OutputError::write(target))?;
        }
        Ok(Staged { target: target.into(), temp })
    }

    /// The temporary file's path, for writers that open a path themselves.
    pub fn path(&self) -> &Path {
        self.temp.path()
    }

    /// The temporary file, open for writing.
    pub fn file(&mut self) -> &mut File {
        self.temp.as_file_mut()
    }

    /// The output's final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes the temporary file to disk and renames it onto the target, after checking
    /// again that the target is a regular file or a missing name.
    pub fn commit(self) -> Result<(), OutputError> {
        let fail = OutputError::write(&self.target);
        self.temp.as_file().sync_all().map_err(fail)?;
        check_target(&self.target)?;
        // rename(2) replaces the name itself: it never writes through a link or a device
        self.temp.persist(&self.target).map_err(|e| OutputError::write(&self.target)(e.error))?;
        // the rename itself survives a crash only once the folder is synced
        if let Ok(dir) = File::open(folder_of(&self.target)) {
            let _ = dir.sync_all();
        }
        Ok(())
    }
}

/// Writes `bytes` to `path` whole or not at all (see the module doc): a reader never sees
/// half a file, a link or device at `path` is refused, and a failed write leaves nothing.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("out.json");
/// swarm_orchestrator::files::write_atomically(&path, b"{}").unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"{}");
/// assert!(swarm_orchestrator::files::write_atomically(dir.path(), b"{}").is_err());
/// ```
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut staged = Staged::new(path)?;
    staged.file().write_all(bytes).map_err(OutputError::write(path))?;
    staged.commit()
}

/// Opens `path` for appending (created if missing), refusing a link (`O_NOFOLLOW`), a
/// device, a fifo or a directory: the logs a campaign appends each trial to.
pub fn open_append(path: &Path) -> Result<File, OutputError> {
    check_target(path)?;
    check_folder(path)?;
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .mode(0o666)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| match e.raw_os_error() {
            // a link planted between the check and the open
            Some(libc::ELOOP) => {
                OutputError::Symlink { path: path.into(), to: std::fs::read_link(path).unwrap_or_default() }
            }
            _ => OutputError::write(path)(e),
        })?;
    let m = file.metadata().map_err(OutputError::write(path))?;
    if !m.is_file() {
        return Err(OutputError::NotAFile { path: path.into(), what: "not a regular file" });
    }
    Ok(file)
}
