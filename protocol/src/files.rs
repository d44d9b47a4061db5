//! Reading an input file with a bound: only a regular file, and only up to a size limit.
//!
//! Every file a user names as an input (a scenario, learned repertoires, a recording) goes
//! through here, so that `/dev/zero`, a fifo or a directory is refused at once with the
//! path, instead of hanging or growing without end, and a file far larger than its kind
//! can be is refused with its size and the limit.

use std::io::Read;
use std::path::{Path, PathBuf};

/// One kibibyte.
pub const KIB: u64 = 1 << 10;
/// One mebibyte.
pub const MIB: u64 = 1 << 20;
/// One gibibyte.
pub const GIB: u64 = 1 << 30;

/// Why an input file was not read. The message starts with the path (a caller says
/// which input it is: "cannot read --config {error}").
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be opened or read (missing, no permission, ...).
    #[error("{}: {source}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A directory, device, fifo or socket: reading it could block or never end.
    #[error("{}: it is a {kind}, not a regular file", path.display())]
    NotRegular {
        /// The path given.
        path: PathBuf,
        /// What it is instead: `directory`, `character device`, ...
        kind: &'static str,
    },
    /// Larger than any file of its kind can be.
    #[error("{}: {size} bytes, over the limit of {limit} bytes", path.display())]
    TooLarge {
        /// The path given.
        path: PathBuf,
        /// Its size, bytes (at least `limit + 1` if it grew while being read).
        size: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// Not UTF-8 text.
    #[error("{}: not UTF-8 text", path.display())]
    NotUtf8 {
        /// The path given.
        path: PathBuf,
    },
}

impl ReadError {
    /// The path the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ReadError::Io { path, .. }
            | ReadError::NotRegular { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::NotUtf8 { path } => path,
        }
    }
}

/// The bytes of the regular file at `path`, if it holds at most `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io { path: path.into(), source };
    // Checked before opening: opening a fifo for reading blocks until a writer comes.
    check_regular(path, &std::fs::metadata(path).map_err(io)?)?;
    let file = std::fs::File::open(path).map_err(io)?;
    // Checked again on the open file, in case the name was swapped in between.
    let meta = file.metadata().map_err(io)?;
    check_regular(path, &meta)?;
    let too_large = |size| ReadError::TooLarge { path: path.into(), size, limit };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    // Bounded again while reading: a file that grows meanwhile stops at limit + 1 bytes.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The UTF-8 text of the regular file at `path`, if it holds at most `limit` bytes.
pub fn read_to_string_bounded(path: &Path, limit: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bounded(path, limit)?).map_err(|_| ReadError::NotUtf8 { path: path.into() })
}

fn check_regular(path: &Path, meta: &std::fs::Metadata) -> Result<(), ReadError> {
    if meta.is_file() {
        return Ok(());
    }
    Err(ReadError::NotRegular { path: path.into(), kind: kind_of(meta.file_type()) })
}

fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
        if t.is_fifo() {
            return "fifo";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if t.is_dir() {
        "directory"
    } else {
        "special file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("swarm-protocol-files-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_within_the_limit_is_read() {
        let dir = scratch("ok");
        let f = dir.join("a.toml");
        std::fs::write(&f, "x = 1\n").unwrap();
        assert_eq!(read_to_string_bounded(&f, 6).unwrap(), "x = 1\n");
        let e = read_to_string_bounded(&f, 5).unwrap_err();
        assert!(matches!(e, ReadError::TooLarge { size: 6, limit: 5, .. }), "{e}");
        assert!(e.to_string().contains("a.toml") && e.to_string().contains("limit of 5 bytes"), "{e}");
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(matches!(read_to_string_bounded(&f, 6), Err(ReadError::NotUtf8 { .. })));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn devices_directories_and_missing_files_are_refused_at_once() {
        let e = read_bounded(Path::new("/dev/zero"), MIB).unwrap_err();
        assert!(matches!(e, ReadError::NotRegular { kind: "character device", .. }), "{e}");
        assert_eq!(e.path(), Path::new("/dev/zero"));
        let dir = scratch("dir");
        let e = read_bounded(&dir, MIB).unwrap_err();
        assert!(matches!(e, ReadError::NotRegular { kind: "directory", .. }), "{e}");
        let e = read_bounded(&dir.join("missing"), MIB).unwrap_err();
        assert!(matches!(e, ReadError::Io { .. }) && e.to_string().contains("missing"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
