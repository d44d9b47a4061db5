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
    /// A folder to merge holds no manifest.
    #[error("{} holds no {MANIFEST}: not a campaign folder", .0.display())]
    NotACampaign(PathBuf),
    /// Folders to merge ran different replicates or trial lengths.
    #[error(
        "{} ran {first_replicates} replicates of {first_duration_s} s, {} ran {replicates} of \
         {duration_s} s: only like campaigns merge",
        first.display(),
        dir.display()
    )]
    Unlike {
        /// The first folder.
        first: PathBuf,
        /// Its replicates.
        first_replicates: u64,
        /// Its trial length.
        first_duration_s: f64,
        /// The folder that differs.
        dir: PathBuf,
        /// Its replicates.
        replicates: u64,
        /// Its trial length.
        duration_s: f64,
    },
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
