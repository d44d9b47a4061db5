//! The raw per-trial data: one CSV row per finished trial, appended and flushed the moment
//! the trial ends, so an interrupted campaign loses nothing it finished.
//!
//! Tidy for pandas: the scenario key (`d0/lpf-constrained-n10/tp/0.1`) comes with its parts
//! in columns of their own ([`KeyColumns`]), and lists inside a field (per-slot resources,
//! afflicted slots, deltas) are JSON arrays in a quoted field (`"[3,11,6]"`), so
//! `df.resources_per_slot.map(json.loads)` gives them back. A torn last line (the process
//! killed mid-write) is dropped when the file is opened again.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use crate::files::FileError;
use swarm_orchestrator::results::TrialResults;
use swarm_world::FaultKind;

/// The raw data file's name inside `--out`.
pub const TRIALS_CSV: &str = "trials.csv";

/// The header line.
pub const HEADER: &str = "key,experiment,algorithm,arena,robots,variant,d0,seed,total_resources,resources_per_slot,afflicted,motor_deltas,sensor_deltas,detections,false_detections,repairs,strandings,shutdowns,removals,replacements";

/// The header of the layout before [`KeyColumns`] (one packed key, space-separated lists),
/// recognised only to refuse it by name.
pub const OLD_HEADER: &str = "key,seed,total_resources,resources_per_slot,afflicted,motor_deltas,sensor_deltas,detections,false_detections,repairs,strandings,shutdowns,removals,replacements";

/// The columns of the header, in order.
pub const COLUMNS: usize = 20;

/// The parts of a scenario key, each its own column of `trials.csv`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyColumns {
    /// The key's first part: `bases`, `d0`, `aapd` or `sizes`.
    pub experiment: String,
    /// `gpf` or `lpf`.
    pub algorithm: String,
    /// `open` or `constrained`.
    pub arena: String,
    /// N.
    pub robots: u32,
    /// What else the key names, `/`-separated: the faults (`motor-40`), the resolution
    /// (`tp`, `tr/heard`) or suppression, exchange and condition (`sum/global/degrading`).
    pub variant: String,
    /// The ideal detector's threshold of a d0-sweep key (the text of the key, `0.1`).
    pub d0: Option<String>,
}

impl KeyColumns {
    /// The columns of `key` (`None`: not a key of the campaign's form, no `ALG-ARENA-nN`
    /// part).
    pub fn of(key: &str) -> Option<Self> {
        let parts: Vec<&str> = key.split('/').collect();
        let (experiment, rest) = parts.split_first()?;
        let at = rest.iter().position(|p| setup_parts(p).is_some())?;
        let (algorithm, arena, robots) = setup_parts(rest[at])?;
        let mut others: Vec<&str> =
            rest.iter().enumerate().filter(|(i, _)| *i != at).map(|(_, p)| *p).collect();
        let d0 = match *experiment {
            "d0" => Some(others.pop()?.to_string()),
            _ => None,
        };
        Some(KeyColumns {
            experiment: experiment.to_string(),
            algorithm: algorithm.into(),
            arena: arena.into(),
            robots,
            variant: others.join("/"),
            d0,
        })
    }
}

/// `gpf-open-n5` as `("gpf", "open", 5)`.
fn setup_parts(s: &str) -> Option<(&str, &str, u32)> {
    let mut it = s.splitn(3, '-');
    let (alg, arena, n) = (it.next()?, it.next()?, it.next()?);
    let n = n.strip_prefix('n')?.parse().ok()?;
    (matches!(alg, "gpf" | "lpf") && matches!(arena, "open" | "constrained")).then_some((alg, arena, n))
}

/// The fields of one CSV line: split at commas outside double quotes, with quotes removed
/// (a doubled quote inside quotes is one quote). `None` for an unterminated quote.
pub fn csv_fields(line: &str) -> Option<Vec<String>> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut()?.push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut()?.push(c),
        }
    }
    (!quoted).then_some(fields)
}

/// A list as a quoted JSON array: `"[3,11,6]"`.
pub fn json_list<T: serde::Serialize>(v: &[T]) -> String {
    format!("\"{}\"", serde_json::to_string(v).expect("numbers serialise"))
}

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

fn list<T: serde::de::DeserializeOwned>(s: &str) -> Option<Vec<T>> {
    serde_json::from_str(s).ok()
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

    /// The CSV line, without its newline (the key's columns are empty for a key not of
    /// the campaign's form).
    pub fn to_line(&self) -> String {
        let k = KeyColumns::of(&self.key);
        let counts: Vec<String> = self.counts.iter().map(u64::to_string).collect();
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.key,
            k.as_ref().map_or("", |k| &k.experiment),
            k.as_ref().map_or("", |k| &k.algorithm),
            k.as_ref().map_or("", |k| &k.arena),
            k.as_ref().map_or(String::new(), |k| k.robots.to_string()),
            k.as_ref().map_or("", |k| &k.variant),
            k.as_ref().and_then(|k| k.d0.as_deref()).unwrap_or(""),
            self.seed,
            self.total_resources,
            json_list(&self.resources),
            json_list(&self.afflicted),
            json_list(&self.motor_deltas),
            json_list(&self.sensor_deltas),
            counts.join(",")
        )
    }

    /// Parses a CSV line; `None` if it is not a complete row (the key's columns are
    /// derived from the key, and not read).
    pub fn parse(line: &str) -> Option<Self> {
        let f = csv_fields(line)?;
        if f.len() != COLUMNS {
            return None;
        }
        let mut counts = [0u64; 7];
        for (c, s) in counts.iter_mut().zip(&f[13..]) {
            *c = s.parse().ok()?;
        }
        Some(TrialRow {
            key: f[0].to_string(),
            seed: f[7].parse().ok()?,
            total_resources: f[8].parse().ok()?,
            resources: list(&f[9])?,
            afflicted: list(&f[10])?,
            motor_deltas: list(&f[11])?,
            sensor_deltas: list(&f[12])?,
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
    /// The trials file has the layout of an older version (one packed key, space-separated
    /// lists): appending to it would mix two layouts in one file.
    #[error("{}: written by an older swarm (the header is `key,seed,total_resources,...`, one packed key and space-separated lists); this version writes the key's parts in columns and lists as JSON arrays: move the file away, or use another output folder", file.display())]
    OldLayout {
        /// The file.
        file: std::path::PathBuf,
    },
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
/// skipped; a (key, seed) recorded twice must agree; a file of the old layout is refused.
pub fn read(path: &Path) -> Result<Rows, StoreError> {
    let mut rows = Rows::new();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(rows),
        Err(e) => return Err(FileError::on("read", path)(e).into()),
    };
    if text.lines().next() == Some(OLD_HEADER) {
        return Err(StoreError::OldLayout { file: path.to_path_buf() });
    }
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
        let line = row.to_line();
        assert!(
            line.starts_with("d0/gpf-open-n5/tp/0.7,d0,gpf,open,5,tp,0.7,3,12,\"[3,4,5,0,0]\",\"[true,false,true,true,true]\",\"[0.63,0.41]\",\"[]\",2,"),
            "{line}"
        );
        assert_eq!(TrialRow::parse(&line), Some(row.clone()));
        assert_eq!(TrialRow::parse("d0/gpf-open-n5/tp/0.7,3,12,3 4"), None);
    }

    #[test]
    fn keys_split_into_their_columns() {
        let k = |key: &str| {
            let c = KeyColumns::of(key).unwrap();
            (c.experiment, c.algorithm, c.arena, c.robots, c.variant, c.d0)
        };
        let s = |x: &str| x.to_string();
        assert_eq!(
            k("bases/lpf-constrained-n20/motor-40"),
            (s("bases"), s("lpf"), s("constrained"), 20, s("motor-40"), None)
        );
        assert_eq!(
            k("d0/lpf-constrained-n10/tp/0.1"),
            (s("d0"), s("lpf"), s("constrained"), 10, s("tp"), Some(s("0.1")))
        );
        assert_eq!(k("aapd/gpf-open-n5/tr/heard"), (s("aapd"), s("gpf"), s("open"), 5, s("tr/heard"), None));
        assert_eq!(
            k("sizes/sum/local-3/gpf-open-n50/degrading"),
            (s("sizes"), s("gpf"), s("open"), 50, s("sum/local-3/degrading"), None)
        );
        assert_eq!(KeyColumns::of("k"), None);
        assert_eq!(csv_fields("a,\"[1,2]\",,\"x\"\"y\""), Some(vec![s("a"), s("[1,2]"), s(""), s("x\"y")]));
        assert_eq!(csv_fields("a,\"[1,2"), None);
    }
}
