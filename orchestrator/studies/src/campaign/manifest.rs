//! `campaign.json`: what a campaign folder was asked to hold, so a resumed or merged
//! campaign can check it adds like trials to like.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::experiments::Experiment;
use crate::files::FileError;

/// The campaign description file inside `--out`.
pub const MANIFEST: &str = "campaign.json";

/// The version of the program, recorded in each manifest: trials of two versions may
/// differ, so `swarm merge` refuses to mix them.
pub const VERSION: &str = swarm_orchestrator::provenance::SWARM_VERSION;

/// What a campaign folder was asked to hold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Experiment names.
    pub experiments: Vec<String>,
    /// Replicates (seeds 1..=R).
    pub replicates: u64,
    /// Simulated seconds per trial.
    pub duration_s: f64,
    /// `K/N` for a shard.
    pub shard: Option<String>,
    /// The version of the program that wrote it ([`VERSION`]; `None`: a folder written
    /// before versions were recorded). Older folders spelled the key `version`.
    #[serde(default, alias = "version", skip_serializing_if = "Option::is_none")]
    pub swarm_version: Option<String>,
    /// The git commit of the build that wrote it
    /// ([`swarm_orchestrator::provenance::GIT_COMMIT`]; `None`: a folder written before
    /// commits were recorded, whose `trials.csv` packs the scenario into one `key`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_commit: Option<String>,
}

/// Why a manifest could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// It names an experiment this version does not know (written by another version?).
    #[error("unknown experiment `{0}`")]
    UnknownExperiment(String),
    /// It is not a manifest's JSON (edited by hand, or not written by `swarm reproduce`).
    #[error("{}: {source}", path.display())]
    Invalid {
        /// The manifest.
        path: PathBuf,
        /// Where its JSON is wrong.
        #[source]
        source: serde_json::Error,
    },
    /// It could not be read or written.
    #[error(transparent)]
    File(#[from] FileError),
}

impl Manifest {
    /// The writer as text for a message: `swarm 0.1.0 (commit 3f2a...)`.
    pub fn writer(&self) -> String {
        format!(
            "swarm {} (commit {})",
            self.swarm_version.as_deref().unwrap_or("of an unrecorded version"),
            self.git_commit.as_deref().unwrap_or("not recorded")
        )
    }

    /// Its experiments, parsed.
    pub fn experiments(&self) -> Result<Vec<Experiment>, ManifestError> {
        self.experiments
            .iter()
            .map(|n| Experiment::from_name(n).ok_or_else(|| ManifestError::UnknownExperiment(n.clone())))
            .collect()
    }

    /// The manifest of folder `dir` (`None`: the folder holds no campaign yet).
    pub fn read(dir: &Path) -> Result<Option<Manifest>, ManifestError> {
        let path = dir.join(MANIFEST);
        match std::fs::read_to_string(&path) {
            Ok(t) => {
                serde_json::from_str(&t).map(Some).map_err(|source| ManifestError::Invalid { path, source })
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(FileError::on("read", &path)(e).into()),
        }
    }

    /// Writes it into folder `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), ManifestError> {
        let text = serde_json::to_string_pretty(self).expect("serialises") + "\n";
        let path = dir.join(MANIFEST);
        swarm_orchestrator::files::write_atomically(&path, text.as_bytes())
            .map_err(|e| FileError::from(e).into())
    }

    /// The one command that regenerates the campaign's outputs, as the report prints it.
    pub fn command(&self) -> String {
        let what = if self.experiments.len() == Experiment::ALL.len() {
            "all".to_string()
        } else {
            self.experiments.join(" ")
        };
        format!("swarm reproduce {what} --replicates {} --duration {}", self.replicates, self.duration_s)
    }
}
