//! Owner-only files: every file and directory of a run belongs to the user who started
//! it and is open to nobody else (see docs/IPC.md, trust model).
//!
//! - The run's root directory (node and service files, event sockets) lives in a
//!   per-user directory, `/dev/shm/sw-u<uid>/`, mode 0700, so other users cannot even
//!   list its names. It is created if missing and refused if it is not ours or not 0700.
//! - iceoryx2 places every shared-memory segment (`shm_open`) in /dev/shm itself; its
//!   configuration has no other place for them. Their names stay visible there; their
//!   contents are 0600 (iceoryx2 creates them write-only and `fchmod`s them to 0600 once
//!   initialised).
//! - One exception in iceoryx2 0.10: the per-prefix global management segment (its node
//!   counter) is made 0666 (`enable_global_access`), by `fchmod`, so no umask helps.
//!   [`owner_only_mgmt_segment`] therefore creates it before iceoryx2 does: 0600 from
//!   the start, its content copied from a template iceoryx2 made under a scratch prefix.
//!   iceoryx2 then only opens it.
//! - iceoryx2 makes its directories 0750 and re-applies that mode after `mkdir`, so no
//!   umask helps there: the launcher creates the run's root, `nodes/` and `services/`
//!   0700 itself, and [`super::services::make_node`] sets each node's own directory to
//!   0700 right after creating the node. The children run with umask 077 for anything
//!   else.

use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use iceoryx2::prelude::*;

use super::error::IpcError;

/// The file system iceoryx2's segments live in.
pub const SHM_DIR: &str = "/dev/shm";

fn euid() -> u32 {
    // SAFETY: a plain syscall without arguments.
    unsafe { libc::geteuid() }
}

/// This user's directory for the runs' roots: `/dev/shm/sw-u<uid>` (or under the
/// temporary directory where /dev/shm does not exist).
pub fn user_dir() -> PathBuf {
    let shm = Path::new(SHM_DIR);
    let base = if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() };
    base.join(format!("sw-u{}", euid()))
}

fn not_private(path: &Path, why: impl Into<String>) -> IpcError {
    IpcError::NotPrivate { path: path.to_path_buf(), why: why.into() }
}

/// Creates this user's directory if it is missing, and checks that it is ours and 0700:
/// anyone can create a name in /dev/shm, so one planted there first must be refused.
pub fn ensure_user_dir() -> Result<PathBuf, IpcError> {
    let dir = user_dir();
    match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
        // a umask stricter than 077 would leave it unusable
        Ok(()) => std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700))
            .map_err(|e| not_private(&dir, format!("cannot set its mode: {e}")))?,
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(not_private(&dir, format!("cannot create it: {e}"))),
    }
    check_private_dir(&dir)?;
    Ok(dir)
}

/// A directory that is ours, not a symbolic link, and mode 0700.
pub fn check_private_dir(dir: &Path) -> Result<(), IpcError> {
    let m = std::fs::symlink_metadata(dir).map_err(|e| not_private(dir, e.to_string()))?;
    if !m.file_type().is_dir() {
        return Err(not_private(dir, "it is not a directory (a symbolic link or a file)"));
    }
    if m.uid() != euid() {
        return Err(not_private(
            dir,
            format!("it belongs to uid {}, not to this user (uid {})", m.uid(), euid()),
        ));
    }
    if m.mode() & 0o777 != 0o700 {
        return Err(not_private(
            dir,
            format!(
                "its mode is {:04o}, not 0700 (`chmod 700 {}` if it is yours)",
                m.mode() & 0o777,
                dir.display()
            ),
        ));
    }
    Ok(())
}

/// Creates the run's root directory (which must not exist) and then `subdirs`, 0700, in
/// [`ensure_user_dir`]: iceoryx2 would make them 0750.
pub fn create_run_dirs(root: &Path, subdirs: &[PathBuf]) -> Result<(), IpcError> {
    for dir in std::iter::once(root).chain(subdirs.iter().map(PathBuf::as_path)) {
        std::fs::DirBuilder::new()
            .mode(0o700)
            .create(dir)
            .map_err(|e| not_private(dir, format!("cannot create the run's directory: {e}")))?;
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700))
            .map_err(|e| not_private(dir, format!("cannot set its mode: {e}")))?;
    }
    Ok(())
}

/// The run's entries in /dev/shm itself (its shared-memory segments), whose names other
/// users can see.
pub fn shm_entries(prefix: &str) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(SHM_DIR) else { return Vec::new() };
    rd.flatten().filter(|e| e.file_name().to_string_lossy().starts_with(prefix)).map(|e| e.path()).collect()
}

/// What is wrong with a file of a run, if anything: another owner, or a mode open to
/// group or others.
pub fn loose(path: &Path) -> Option<String> {
    let m = std::fs::symlink_metadata(path).ok()?;
    let mode = m.mode() & 0o7777;
    if m.uid() != euid() {
        Some(format!("{} (owner uid {})", path.display(), m.uid()))
    } else if mode & 0o077 != 0 {
        Some(format!("{} (mode {mode:04o})", path.display()))
    } else {
        None
    }
}

/// Takes group and other bits off `path` (a file of ours).
pub fn tighten(path: &Path) {
    if let Ok(m) = std::fs::symlink_metadata(path) {
        if !m.file_type().is_symlink() {
            let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(m.mode() & 0o700));
        }
    }
}

fn scratch_prefix(prefix: &str) -> String {
    format!("{prefix}t_")
}

/// Creates the global management segment of `cfg`'s prefix, owner-only, before any node
/// of the run exists; refuses one that exists already and is not ours or is open to
/// others (planted by someone who guessed the run id).
pub fn owner_only_mgmt_segment(cfg: &Config) -> Result<(), IpcError> {
    // what follows the prefix in its name: the same for every run of this iceoryx2
    static SUFFIX: std::sync::OnceLock<(String, Vec<u8>)> = std::sync::OnceLock::new();
    let (suffix, bytes) = match SUFFIX.get() {
        Some(t) => t,
        None => {
            let t = template(cfg)?;
            SUFFIX.get_or_init(|| t)
        }
    };
    let path = Path::new(SHM_DIR).join(format!("{}{suffix}", cfg.global.prefix));
    // write-only first, as iceoryx2 does: it opens only a readable segment and waits for
    // one that is not (yet)
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o200)
        .custom_flags(libc::O_NOFOLLOW)
        .open(&path);
    let mut file = match file {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return check_segment(&path),
        Err(e) => return Err(IpcError::shared_memory("the run's management segment", e)),
    };
    let written =
        file.write_all(bytes).and_then(|_| file.set_permissions(std::fs::Permissions::from_mode(0o600)));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&path);
        return Err(IpcError::shared_memory("the run's management segment", e));
    }
    Ok(())
}

fn check_segment(path: &Path) -> Result<(), IpcError> {
    let m = std::fs::symlink_metadata(path).map_err(|e| not_private(path, e.to_string()))?;
    if !m.file_type().is_file() {
        return Err(not_private(path, "the run's management segment is not a regular file"));
    }
    match loose(path) {
        Some(why) => Err(not_private(path, format!("the run's management segment is open to others: {why}"))),
        None => Ok(()),
    }
}

/// The name (after the prefix) and content iceoryx2 gives a new management segment: a
/// node created under a scratch prefix makes one (0666, but only for a moment and
/// never used), which is read and removed with everything else of the scratch node.
/// Finding it lists /dev/shm, once per process.
fn template(cfg: &Config) -> Result<(String, Vec<u8>), IpcError> {
    let err = |what: &str, e: &dyn std::fmt::Debug| IpcError::shared_memory(what, format!("{e:?}"));
    let prefix = scratch_prefix(&cfg.global.prefix.to_string());
    let root = PathBuf::from(cfg.global.root_path().to_string()).join("template");
    let mut scratch = cfg.clone();
    scratch.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| err("template prefix", &e))?;
    let root_text = format!("{}/", root.display());
    scratch.global.set_root_path(
        &iceoryx2::prelude::Path::new(root_text.as_bytes()).map_err(|e| err("template root", &e))?,
    );
    let node = NodeBuilder::new()
        .config(&scratch)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>();
    let suffix = scratch.global.node.global_mgmt_suffix.to_string();
    let found = node.as_ref().ok().and_then(|_| {
        std::fs::read_dir(SHM_DIR)
            .ok()?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .find(|n| n.starts_with(&prefix) && n.ends_with(&suffix))
    });
    let bytes = found.as_ref().map(|name| std::fs::read(Path::new(SHM_DIR).join(name)));
    let node = node.map(drop);
    // SAFETY: the scratch prefix is this call's own; its one node has just been dropped.
    let _ = unsafe { iceoryx2::testing::remove_global_mgmt_segment::<ipc::Service>(&scratch) };
    let _ = std::fs::remove_dir_all(&root);
    for e in std::fs::read_dir(SHM_DIR).into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    node.map_err(|e| err("the management segment's template node", &e))?;
    match (found, bytes) {
        (Some(name), Some(Ok(bytes))) if !bytes.is_empty() => Ok((name[prefix.len()..].to_string(), bytes)),
        (_, Some(Err(e))) => Err(err("reading the management segment's template", &e)),
        _ => Err(err("the management segment's template", &"iceoryx2 made none")),
    }
}
