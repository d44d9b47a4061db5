//! `swarm merge`: the shards of one campaign into one folder, with the outputs of an
//! unsharded run, once their descriptions agree (experiments, replicates, trial length,
//! version and commit, shard count) and their rows cover every trial of the campaign exactly once.
//! With `allow_partial`, missing trials are allowed and the report's first line counts
//! them; duplicates and malformed rows never are.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::error::{CampaignError, InputError, MergeError, RunError};
use super::experiments::{self, canonical, Job};
use super::manifest::{Manifest, MANIFEST};
use super::outputs::write_outputs;
use super::rows::read_strict;
use super::shard::{parse_shard, Shard};
use super::store;
use crate::files::FileError;

/// What a merge wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Merged {
    /// Trials merged.
    pub trials: usize,
    /// Trials of the campaign in none of the folders (0 unless `allow_partial`).
    pub missing: usize,
    /// Trials of the whole campaign.
    pub total: usize,
}

/// A folder to merge: its manifest, and the manifest's text for line numbers.
struct Folder {
    dir: PathBuf,
    manifest: Manifest,
    text: String,
    shard: Option<Shard>,
}

impl Folder {
    fn file(&self) -> PathBuf {
        self.dir.join(MANIFEST)
    }

    /// The line (from 1) of `field` in the manifest.
    fn line_of(&self, field: &str) -> usize {
        let quoted = format!("\"{field}\"");
        self.text.lines().position(|l| l.contains(&quoted)).map_or(1, |i| i + 1)
    }
}

fn read_folder(dir: &Path) -> Result<Folder, InputError> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| InputError::NotACampaign(dir.into()))?;
    let file = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&file).map_err(|source| MergeError::Read { file, source })?;
    if manifest.git_commit.is_none() {
        return Err(InputError::BeforeProvenance { dir: dir.into(), writer: manifest.writer() });
    }
    let mut folder = Folder { dir: dir.into(), manifest, text, shard: None };
    if let Some(spec) = &folder.manifest.shard {
        let line = folder.line_of("shard");
        folder.shard = Some(parse_shard(spec).map_err(|e| {
            InputError::from(MergeError::Row { file: folder.file(), line, what: format!("`shard` {e}") })
        })?);
    }
    Ok(folder)
}

/// The fields two shards of one campaign share, as text for a message.
fn description(f: &Folder) -> [(&'static str, String); 6] {
    let m = &f.manifest;
    let mut experiments = m.experiments.clone();
    experiments.sort();
    [
        ("experiments", experiments.join(" ")),
        ("replicates", m.replicates.to_string()),
        ("duration_s", m.duration_s.to_string()),
        (
            "swarm_version",
            m.swarm_version
                .clone()
                .unwrap_or_else(|| "absent (written before versions were recorded)".into()),
        ),
        ("git_commit", m.git_commit.clone().unwrap_or_else(|| "absent".into())),
        ("shard", f.shard.map_or("absent (not a shard)".into(), |s| format!("of {} shards", s.count))),
    ]
}

/// Every folder describes the first one's campaign, and no shard is given twice.
fn agree(folders: &[Folder]) -> Result<(), InputError> {
    let first = &folders[0];
    let want = description(first);
    let mut seen: HashMap<u32, &Folder> = HashMap::new();
    for f in folders {
        for ((field, want), (_, got)) in want.iter().zip(description(f)) {
            if *want != got {
                return Err(MergeError::Disagree {
                    file: f.file(),
                    line: f.line_of(field),
                    field,
                    got,
                    first_file: first.file(),
                    first_line: first.line_of(field),
                    want: want.clone(),
                }
                .into());
            }
        }
        if let Some(s) = f.shard {
            if let Some(other) = seen.insert(s.index, f) {
                return Err(MergeError::Row {
                    file: f.file(),
                    line: f.line_of("shard"),
                    what: format!(
                        "shard {}/{} is given twice (also {})",
                        s.index,
                        s.count,
                        other.file().display()
                    ),
                }
                .into());
            }
        }
    }
    Ok(())
}

/// The rows of every folder, each trial once, each in its folder's shard.
fn collect(folders: &[Folder], jobs: &[Job]) -> Result<store::Rows, InputError> {
    let robots: HashMap<String, usize> =
        jobs.iter().map(|j| (j.key.clone(), j.scenario.trial.robots as usize)).collect();
    let index: HashMap<(&str, u64), usize> =
        jobs.iter().enumerate().map(|(i, j)| ((j.key.as_str(), j.seed), i)).collect();
    let replicates = folders[0].manifest.replicates;
    let mut rows = store::Rows::new();
    let mut at: HashMap<(String, u64), (PathBuf, usize)> = HashMap::new();
    for f in folders {
        let file = f.dir.join(store::TRIALS_CSV);
        for (line, row) in read_strict(&file, &robots, replicates)? {
            let i = index[&(row.key.as_str(), row.seed)];
            if let Some(s) = f.shard.filter(|s| (i as u64 % s.count as u64) as u32 + 1 != s.index) {
                let what = format!(
                    "trial {} seed {} belongs to shard {}/{}, but this folder is shard {}/{}",
                    row.key,
                    row.seed,
                    i as u64 % s.count as u64 + 1,
                    s.count,
                    s.index,
                    s.count
                );
                return Err(MergeError::Row { file, line, what }.into());
            }
            let id = (row.key.clone(), row.seed);
            if let Some((first_file, first_line)) = at.get(&id) {
                return Err(MergeError::Duplicate {
                    file,
                    line,
                    key: row.key,
                    seed: row.seed,
                    first_file: first_file.clone(),
                    first_line: *first_line,
                }
                .into());
            }
            at.insert(id.clone(), (file.clone(), line));
            rows.insert(id, row);
        }
    }
    Ok(rows)
}

/// What is missing, for the message: the shards not given and the first trials.
fn missing_detail(folders: &[Folder], missing: &[&Job]) -> String {
    let mut parts = Vec::new();
    if let Some(count) = folders[0].shard.map(|s| s.count) {
        let absent: Vec<String> = (1..=count)
            .filter(|k| !folders.iter().any(|f| f.shard.is_some_and(|s| s.index == *k)))
            .map(|k| format!("{k}/{count}"))
            .collect();
        if !absent.is_empty() {
            parts.push(format!("shards not given: {}", absent.join(", ")));
        }
    }
    let first: Vec<String> = missing.iter().take(3).map(|j| format!("{} seed {}", j.key, j.seed)).collect();
    let more = if missing.len() > 3 { ", ..." } else { "" };
    parts.push(format!("e.g. {}{more}", first.join(", ")));
    parts.join("; ")
}

/// `swarm merge`: checks `dirs` (see the module doc) and writes the merged campaign into
/// `out`.
pub fn merge(dirs: &[PathBuf], out: &Path, allow_partial: bool) -> Result<Merged, CampaignError> {
    if dirs.is_empty() {
        return Err(InputError::NothingToMerge.into());
    }
    let folders = dirs.iter().map(|d| read_folder(d)).collect::<Result<Vec<_>, _>>()?;
    agree(&folders)?;
    let mut m = folders[0].manifest.clone();
    let experiments = canonical(&m.experiments().map_err(InputError::from)?);
    let jobs = experiments::jobs(&experiments, m.replicates, Some(m.duration_s));
    let rows = collect(&folders, &jobs)?;
    let missing: Vec<&Job> = jobs.iter().filter(|j| !rows.contains_key(&(j.key.clone(), j.seed))).collect();
    let merged = Merged { trials: rows.len(), missing: missing.len(), total: jobs.len() };
    if merged.missing > 0 && !allow_partial {
        let detail = missing_detail(&folders, &missing);
        return Err(InputError::from(MergeError::Missing {
            missing: merged.missing,
            total: merged.total,
            detail,
        })
        .into());
    }
    m.experiments = experiments.iter().map(|e| e.name().to_string()).collect();
    m.shard = None;
    std::fs::create_dir_all(out).map_err(|e| RunError::File(FileError::on("create", out)(e)))?;
    m.write(out).map_err(RunError::Manifest)?;
    store::write_sorted(&out.join(store::TRIALS_CSV), &rows).map_err(RunError::Store)?;
    let preface = (merged.missing > 0).then(|| {
        format!(
            "> **Partial campaign: {} of {} trials missing** (merged with `--allow-partial`); every \
             number below pools only the {} trials on record.\n\n",
            merged.missing, merged.total, merged.trials
        )
    });
    write_outputs(out, &rows, &m, preface.as_deref())?;
    Ok(merged)
}
