//! Writing outputs: results, manifests and reports are replaced whole, never half-written.

use std::path::Path;

/// Writes `bytes` to `path` through a temporary file and a rename, so a reader never sees
/// half a file.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("swarm-doc-files-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("out.json");
/// swarm_orchestrator::files::write_atomically(&path, b"{}").unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"{}");
/// std::fs::remove_dir_all(dir).unwrap();
/// ```
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
