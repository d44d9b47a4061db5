//! The raw per-trial data: one CSV row per finished trial, appended and flushed the moment
//! the trial ends, so an interrupted campaign loses nothing it finished.
//!
//! Lists inside a field (per-slot resources, deltas) are separated by spaces. A torn last
//! line (the process killed mid-write) is dropped when the file is opened again.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use crate::files::FileError;
use swarm_orchestrator::results::TrialResults;
use swarm_world::FaultKind;

/// The raw data file's name inside `--out`.
pub const TRIALS_CSV: &str = "trials.csv";

/// The header line.
pub const HEADER: &str = "key,seed,total_resources,resources_per_slot,afflicted,motor_deltas,sensor_deltas,detections,false_detections,repairs,strandings,shutdowns,removals,replacements";

/// What a campaign keeps of one trial.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRow {
    /// Scenario key.
    pub key: String,
    /// Seed.
    pub seed: u64,
    /// Swarm total.
    pub total_resources: u32,
    /// Resources per slot.
    pub resources: Vec<u32>,
    /// Afflicted slots (Table Bases' `R*`).
    pub afflicted: Vec<bool>,
    /// Delta of every motor detection.
    pub motor_deltas: Vec<f64>,
    /// Delta of every sensor detection.
    pub sensor_deltas: Vec<f64>,
    /// Detections, false detections, repairs, strandings, shutdowns, removals,
    /// replacements.
    pub counts: [u64; 7],
}

fn join<T: ToString>(v: &[T]) -> String {
    v.iter().map(T::to_string).collect::<Vec<_>>().join(" ")
}

fn split<T: std::str::FromStr>(s: &str) -> Option<Vec<T>> {
    s.split_whitespace().map(|t| t.parse().ok()).collect()
}

impl TrialRow {
    /// The row of a finished trial.
    pub fn from_results(key: &str, r: &TrialResults) -> Self {
        let deltas =
            |kind: FaultKind| r.detections.iter().filter(|d| d.kind == kind).map(|d| d.delta).collect();
        let c = &r.resolution;
        TrialRow {
            key: key.to_string(),
            seed: r.seed,
            total_resources: r.total_resources,
            resources: r.resources_per_slot.clone(),
            afflicted: r.robots.iter().map(|x| x.afflicted).collect(),
            motor_deltas: deltas(FaultKind::Motor),
            sensor_deltas: deltas(FaultKind::Sensor),
            counts: [
                c.detections,
                c.false_detections,
                c.repairs,
                c.strandings,
                c.shutdowns,
                c.removals,
                c.replacements,
            ],
        }
    }

    /// The CSV line, without its newline.
    pub fn to_line(&self) -> String {
        let afflicted: Vec<u8> = self.afflicted.iter().map(|&a| a as u8).collect();
        format!(
            "{},{},{},{},{},{},{},{}",
            self.key,
            self.seed,
            self.total_resources,
            join(&self.resources),
            join(&afflicted),
            join(&self.motor_deltas),
            join(&self.sensor_deltas),
            join(&self.counts).replace(' ', ",")
        )
    }

    /// Parses a CSV line; `None` if it is not a complete row.
    pub fn parse(line: &str) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 14 {
            return None;
        }
        let mut counts = [0u64; 7];
        for (c, s) in counts.iter_mut().zip(&f[7..]) {
            *c = s.parse().ok()?;
        }
        let afflicted: Vec<u8> = split(f[4])?;
        Some(TrialRow {
            key: f[0].to_string(),
            seed: f[1].parse().ok()?,
            total_resources: f[2].parse().ok()?,
            resources: split(f[3])?,
            afflicted: afflicted.into_iter().map(|a| a == 1).collect(),
            motor_deltas: split(f[5])?,
            sensor_deltas: split(f[6])?,
            counts,
        })
    }
}

/// Why the trials on record cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The trials file could not be read, opened or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// Two rows of one trial disagree: the folders merged ran different code or scenarios.
    #[error("{}: trial {key} seed {seed} recorded twice with different results", file.display())]
    Conflict {
        /// The file the second row came from.
        file: std::path::PathBuf,
        /// The trial's scenario key.
        key: String,
        /// Its seed.
        seed: u64,
    },
}

/// Every trial on record, by (key, seed).
pub type Rows = BTreeMap<(String, u64), TrialRow>;

/// Reads a trials file (absent: empty). Lines that do not parse (a torn last line) are
/// skipped; a (key, seed) recorded twice must agree.
pub fn read(path: &Path) -> Result<Rows, StoreError> {
    let mut rows = Rows::new();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(rows),
        Err(e) => return Err(FileError::on("read", path)(e).into()),
    };
    for line in text.lines().skip(1) {
        if let Some(row) = TrialRow::parse(line) {
            add(&mut rows, row, path)?;
        }
    }
    Ok(rows)
}

/// Adds `row`, refusing a different row for the same trial.
pub fn add(rows: &mut Rows, row: TrialRow, from: &Path) -> Result<(), StoreError> {
    let id = (row.key.clone(), row.seed);
    if let Some(old) = rows.get(&id) {
        if *old != row {
            return Err(StoreError::Conflict { file: from.to_path_buf(), key: row.key, seed: row.seed });
        }
        return Ok(());
    }
    rows.insert(id, row);
    Ok(())
}

/// Opens the trials file for appending (never through a link: see
/// [`swarm_orchestrator::files::open_append`]): writes the header if new, cuts a torn last
/// line.
pub fn open_append(path: &Path) -> Result<std::fs::File, FileError> {
    let mut f = swarm_orchestrator::files::open_append(path)?;
    let io = FileError::on("write", path);
    let bytes = std::fs::read(path).map_err(FileError::on("read", path))?;
    if !bytes.is_empty() && !bytes.ends_with(b"\n") {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        f.set_len(keep as u64).map_err(FileError::on("write", path))?;
    }
    if f.metadata().map_err(FileError::on("read", path))?.len() == 0 {
        writeln!(f, "{HEADER}").map_err(io)?;
    }
    Ok(f)
}

/// Appends one row and flushes it to the OS at once.
pub fn append(f: &mut std::fs::File, row: &TrialRow) -> std::io::Result<()> {
    f.write_all(format!("{}\n", row.to_line()).as_bytes())?;
    f.flush()
}

/// Rewrites the file with every row in canonical order (by key, then seed), so that a
/// resumed, sharded or parallel campaign ends with the same bytes as a serial one.
pub fn write_sorted(path: &Path, rows: &Rows) -> Result<(), StoreError> {
    let mut text = String::from(HEADER);
    text.push('\n');
    for row in rows.values() {
        text.push_str(&row.to_line());
        text.push('\n');
    }
    swarm_orchestrator::files::write_atomically(path, text.as_bytes()).map_err(FileError::from)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let row = TrialRow {
            key: "d0/gpf-open-n5/tp/0.7".into(),
            seed: 3,
            total_resources: 12,
            resources: vec![3, 4, 5, 0, 0],
            afflicted: vec![true, false, true, true, true],
            motor_deltas: vec![0.63, 0.41],
            sensor_deltas: vec![],
            counts: [2, 0, 1, 1, 0, 0, 0],
        };
        assert_eq!(TrialRow::parse(&row.to_line()), Some(row.clone()));
        assert_eq!(TrialRow::parse("d0/gpf-open-n5/tp/0.7,3,12,3 4"), None);
    }
}
