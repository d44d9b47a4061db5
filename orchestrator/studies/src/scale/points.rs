//! `points.jsonl`: every finished grid point, one JSON line each, appended as it finishes
//! so that an interrupted study keeps it and a rerun skips it.

use std::io::Write;
use std::path::Path;

use super::measure::Point;
use crate::files::FileError;

/// The points already in `path` (lines that do not parse are skipped and reported).
pub fn read_points(path: &Path) -> Result<Vec<Point>, FileError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(FileError::on("read", path)(e)),
    };
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        match serde_json::from_str::<Point>(line) {
            Ok(p) => out.push(p),
            Err(e) => eprintln!("warning: {}:{}: not a grid point, skipped ({e})", path.display(), i + 1),
        }
    }
    Ok(out)
}

/// `points.jsonl` open for appending.
pub struct PointLog {
    file: std::fs::File,
    path: std::path::PathBuf,
}

impl PointLog {
    /// Opens (or creates) the log at `path`.
    pub fn open(path: &Path) -> Result<PointLog, FileError> {
        let file = swarm_orchestrator::files::open_append(path)?;
        Ok(PointLog { file, path: path.to_path_buf() })
    }

    /// Appends `p` and flushes it, so a study killed right after still has it.
    pub fn append(&mut self, p: &Point) -> Result<(), FileError> {
        let line = serde_json::to_string(p).expect("a point serialises");
        writeln!(self.file, "{line}").map_err(FileError::on("write", &self.path))?;
        self.file.flush().map_err(FileError::on("write", &self.path))
    }
}
