//! Output flags: `-` means standard output.

use std::path::{Path, PathBuf};

/// The file name that means standard output in an output flag (`--out -`).
pub const STDOUT: &str = "-";

/// Whether an output flag's path means standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == STDOUT
}

/// The path of an output flag, `-` (standard output) included: an empty name is refused
/// at parse time (exit 2), as no file can have it.
pub fn out_path(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        Err("got an empty name; accepted: a file path, or - for standard output".into())
    } else {
        Ok(PathBuf::from(s))
    }
}
