//! Why a campaign command failed: the input asked for something impossible (the CLI
//! exits 2) or running and writing failed (exit 1).

use std::path::PathBuf;

use super::figures::FigureError;
use super::manifest::{ManifestError, MANIFEST};
use super::store::StoreError;
use crate::files::FileError;

/// Why a campaign command failed.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// Bad input (exit 2): fix the arguments or pick another folder.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Failed while running or writing (exit 1).
    #[error(transparent)]
    Run(#[from] RunError),
}

/// What in a campaign command's input cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// `--duration` gives a scenario that does not validate.
    #[error("invalid value for `{field}` (--duration): got {got}; accepted: {accepted}")]
    Duration {
        /// The scenario field.
        field: String,
        /// Its value.
        got: String,
        /// What it accepts.
        accepted: String,
    },
    /// `--out` holds a campaign of another trial length or shard.
    #[error(
        "{} holds a campaign of {old_duration_s} s trials (shard {old_shard:?}); this one asks for \
         {duration_s} s (shard {shard:?}): use another --out",
        out.display()
    )]
    OtherCampaign {
        /// The folder.
        out: PathBuf,
        /// Its trial length.
        old_duration_s: f64,
        /// Its shard.
        old_shard: Option<String>,
        /// The asked trial length.
        duration_s: f64,
        /// The asked shard.
        shard: Option<String>,
    },
    /// `--out` holds a campaign written by another build of the program.
    #[error("{} holds a campaign of {old}; this is {new}: use another --out", out.display())]
    OtherVersion {
        /// The folder.
        out: PathBuf,
        /// The version and commit that wrote it.
        old: String,
        /// This build's.
        new: String,
    },
    /// A campaign folder written before provenance was recorded: its `trials.csv` has the
    /// old layout (one packed `key`, space-separated lists).
    #[error(
        "{} holds a campaign of {writer}, written before campaign.json recorded `git_commit` and trials.csv split the key into columns: this version cannot resume or merge it; run the campaign again into a new folder",
        dir.display()
    )]
    BeforeProvenance {
        /// The folder.
        dir: PathBuf,
        /// Its manifest's writer, as [`super::Manifest::writer`] gives it.
        writer: String,
    },
    /// A folder to merge holds no manifest.
    #[error("{} holds no {MANIFEST}: not a campaign folder", .0.display())]
    NotACampaign(PathBuf),
    /// The folders given to `swarm merge` are not the complete, agreeing shards of one
    /// campaign.
    #[error(transparent)]
    Merge(Box<MergeError>),
    /// `swarm merge` was given no folder.
    #[error("nothing to merge")]
    NothingToMerge,
    /// A folder's manifest cannot be used.
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    /// A folder's trials cannot be read or disagree with another folder's.
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl From<MergeError> for InputError {
    fn from(e: MergeError) -> Self {
        InputError::Merge(Box::new(e))
    }
}

/// Why `swarm merge` refuses its folders: each names the file and line (1-based) and what
/// is wrong there.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A line of a trials file that is not a row of a trial of the campaign.
    #[error("{}:{line}: {what}", file.display())]
    Row {
        /// The trials file.
        file: PathBuf,
        /// The line, from 1 (the header).
        line: usize,
        /// What is wrong with it.
        what: String,
    },
    /// A trial found twice (the same shard or folder given twice, or overlapping folders).
    #[error(
        "{}:{line}: trial {key} seed {seed} is also at {}:{first_line}: each trial must come from exactly one folder",
        file.display(),
        first_file.display()
    )]
    Duplicate {
        /// The trials file of the second copy.
        file: PathBuf,
        /// Its line.
        line: usize,
        /// The trial's scenario key.
        key: String,
        /// Its seed.
        seed: u64,
        /// The trials file of the first copy.
        first_file: PathBuf,
        /// Its line.
        first_line: usize,
    },
    /// Two folders' campaign descriptions differ (another campaign, another version).
    #[error(
        "{}:{line}: `{field}` is {got}, but {}:{first_line} has {want}: only the shards of one campaign, written by one version, merge",
        file.display(),
        first_file.display()
    )]
    Disagree {
        /// The manifest that differs.
        file: PathBuf,
        /// The line of the field.
        line: usize,
        /// The field.
        field: &'static str,
        /// Its value there.
        got: String,
        /// The first folder's manifest.
        first_file: PathBuf,
        /// The line of the field there.
        first_line: usize,
        /// Its value there.
        want: String,
    },
    /// Trials of the campaign are in none of the folders.
    #[error(
        "{missing} of {total} trials of the campaign are missing ({detail}): give every shard, or \
         --allow-partial to write the report anyway"
    )]
    Missing {
        /// Trials missing.
        missing: usize,
        /// Trials of the whole campaign.
        total: usize,
        /// Which shards were not given, and the first missing trials.
        detail: String,
    },
    /// A trials file could not be read.
    #[error("cannot read {}: {source}", file.display())]
    Read {
        /// The trials file.
        file: PathBuf,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
}

/// What failed while running a campaign or writing its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// An output could not be written.
    #[error(transparent)]
    File(#[from] FileError),
    /// The manifest could not be written or read back.
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    /// The trials could not be recorded or read.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
}
