//! Reproducing the paper: `swarm reproduce` and `swarm merge`.
//!
//! - [`experiments`]: which scenarios and seeds each experiment expands to;
//! - [`runner`]: runs them in parallel, appending each finished trial to disk at once;
//! - [`store`]: the raw per-trial CSV;
//! - [`shard`]: disjoint slices of a campaign for many machines; [`merge`]: the shards
//!   into one campaign, checked complete ([`rows`]: a trials file read strictly);
//! - [`paper`]: the paper's published numbers;
//! - [`manifest`]: what a campaign folder was asked to hold;
//! - [`aggregate`]: pooled medians ([`stats`]), and [`tables`]: ours beside the paper's;
//! - [`figures`]: the figures (PNG and SVG);
//! - [`claims`]: each of the paper's claims checked; [`report`]: `REPORT.md`;
//! - [`outputs`]: the pre-flight check of a campaign folder, and writing its outputs;
//! - [`progress`]: a bar on a terminal, a plain line every 10 s in a log;
//! - [`error`]: why a campaign command failed.
//!
//! An output folder holds `campaign.json` (what was asked), `trials.csv`, `tables/`,
//! `figures/` and `REPORT.md`. Everything but the progress output is a function of the
//! trials on record, so a resumed, sharded-and-merged or uninterrupted campaign ends with
//! the same files.

pub mod aggregate;
pub mod claims;
pub mod error;
pub mod experiments;
pub mod figures;
pub mod manifest;
pub mod merge;
pub mod outputs;
pub mod paper;
pub mod report;
pub mod rows;
pub mod runner;
pub mod shard;
pub mod stats;
pub mod store;
pub mod tables;

use std::path::{Path, PathBuf};

pub use error::{CampaignError, InputError, MergeError, RunError};
pub use experiments::canonical;
pub use manifest::{Manifest, MANIFEST};
pub use merge::{merge, Merged};
pub use outputs::{check_outputs, write_outputs};

use experiments::Experiment;
use shard::Shard;

use crate::files::FileError;
use swarm_orchestrator::RunOptions;

/// A campaign to run.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// Which experiments.
    pub experiments: Vec<Experiment>,
    /// Seeds 1..=replicates.
    pub replicates: u64,
    /// Simulated seconds per trial.
    pub duration_s: f64,
    /// Worker threads.
    pub jobs: usize,
    /// The output folder.
    pub out: PathBuf,
    /// Only this slice.
    pub shard: Option<Shard>,
    /// How trials run.
    pub run: RunOptions,
    /// Draw a progress bar.
    pub progress: bool,
}

/// What a campaign did.
#[derive(Debug)]
pub struct Outcome {
    /// The run.
    pub run: runner::RunSummary,
    /// Files written (besides trials.csv).
    pub outputs: bool,
}

/// Runs a campaign (or its shard), then writes its outputs (a shard writes only its
/// trials; `swarm merge` makes the outputs of all shards).
pub fn reproduce(c: &Campaign) -> Result<Outcome, CampaignError> {
    let experiments = canonical(&c.experiments);
    let mut jobs = experiments::jobs(&experiments, c.replicates, Some(c.duration_s));
    if let Some(first) = jobs.first() {
        first.scenario.validate().map_err(|e| InputError::Duration {
            field: e.field.to_string(),
            got: e.got.to_string(),
            accepted: e.accepted.to_string(),
        })?;
    }
    if let Some(s) = c.shard {
        jobs = s.select(jobs);
    }
    std::fs::create_dir_all(&c.out).map_err(|e| RunError::File(FileError::on("create", &c.out)(e)))?;
    let manifest = Manifest {
        experiments: experiments.iter().map(|e| e.name().to_string()).collect(),
        replicates: c.replicates,
        duration_s: c.duration_s,
        shard: c.shard.map(|s| format!("{}/{}", s.index, s.count)),
        swarm_version: Some(manifest::VERSION.to_string()),
        git_commit: Some(swarm_orchestrator::provenance::GIT_COMMIT.to_string()),
    };
    check_same_campaign(&c.out, &manifest)?;
    manifest.write(&c.out).map_err(RunError::Manifest)?;
    let trials = c.out.join(store::TRIALS_CSV);
    let run = runner::run(&jobs, &trials, c.jobs, &c.run, c.progress).map_err(RunError::Store)?;
    let rows = store::read(&trials).map_err(RunError::Store)?;
    store::write_sorted(&trials, &rows).map_err(RunError::Store)?;
    let outputs = c.shard.is_none();
    if outputs {
        write_outputs(&c.out, &rows, &manifest, None)?;
    }
    Ok(Outcome { run, outputs })
}

/// Refuses to add trials of another build, length or shard to the campaign already in
/// `out`.
fn check_same_campaign(out: &Path, manifest: &Manifest) -> Result<(), InputError> {
    if let Some(old) = Manifest::read(out)? {
        if old.git_commit.is_none() {
            return Err(InputError::BeforeProvenance { dir: out.to_path_buf(), writer: old.writer() });
        }
        if old.swarm_version != manifest.swarm_version || old.git_commit != manifest.git_commit {
            // its trials may differ from this build's: adding to them would mix the two
            return Err(InputError::OtherVersion {
                out: out.to_path_buf(),
                old: old.writer(),
                new: manifest.writer(),
            });
        }
        if old.duration_s != manifest.duration_s || old.shard != manifest.shard {
            return Err(InputError::OtherCampaign {
                out: out.to_path_buf(),
                old_duration_s: old.duration_s,
                old_shard: old.shard,
                duration_s: manifest.duration_s,
                shard: manifest.shard.clone(),
            });
        }
    }
    Ok(())
}
