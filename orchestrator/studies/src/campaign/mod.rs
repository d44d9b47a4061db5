//! Reproducing the paper: `swarm reproduce` and `swarm merge`.
//!
//! - [`experiments`]: which scenarios and seeds each experiment expands to;
//! - [`runner`]: runs them in parallel, appending each finished trial to disk at once;
//! - [`store`]: the raw per-trial CSV;
//! - [`shard`]: disjoint slices of a campaign for many machines;
//! - [`paper`]: the paper's published numbers;
//! - [`manifest`]: what a campaign folder was asked to hold;
//! - [`aggregate`]: pooled medians ([`stats`]), and [`tables`]: ours beside the paper's;
//! - [`figures`]: the figures (PNG and SVG);
//! - [`claims`]: each of the paper's claims checked; [`report`]: `REPORT.md`;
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
pub mod paper;
pub mod report;
pub mod runner;
pub mod shard;
pub mod stats;
pub mod store;
pub mod tables;

use std::path::{Path, PathBuf};

pub use error::{CampaignError, InputError, RunError};
pub use manifest::{Manifest, MANIFEST};

use experiments::Experiment;
use shard::Shard;

use crate::files::FileError;
use swarm_orchestrator::files::{check_output_dir, check_target, OutputError};
use swarm_orchestrator::RunOptions;

/// The canonical order of experiments, each once.
pub fn canonical(experiments: &[Experiment]) -> Vec<Experiment> {
    Experiment::ALL.into_iter().filter(|e| experiments.contains(e)).collect()
}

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
    };
    check_same_campaign(&c.out, &manifest)?;
    manifest.write(&c.out).map_err(RunError::Manifest)?;
    let trials = c.out.join(store::TRIALS_CSV);
    let run = runner::run(&jobs, &trials, c.jobs, &c.run, c.progress).map_err(RunError::Store)?;
    let rows = store::read(&trials).map_err(RunError::Store)?;
    store::write_sorted(&trials, &rows).map_err(RunError::Store)?;
    let outputs = c.shard.is_none();
    if outputs {
        write_outputs(&c.out, &rows, &manifest)?;
    }
    Ok(Outcome { run, outputs })
}

/// Refuses to add trials of another length or shard to the campaign already in `out`.
fn check_same_campaign(out: &Path, manifest: &Manifest) -> Result<(), InputError> {
    if let Some(old) = Manifest::read(out)? {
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

/// The pre-flight check of a campaign folder, before any trial runs: `out` is a folder (or
/// can be made), takes new files, and none of the files a campaign writes there is a
/// link, a device or a directory (see [`swarm_orchestrator::files`]).
pub fn check_outputs(out: &Path) -> Result<(), OutputError> {
    check_output_dir(out)?;
    if !out.is_dir() {
        return Ok(());
    }
    for name in [MANIFEST, store::TRIALS_CSV, "REPORT.md"] {
        check_target(&out.join(name))?;
    }
    for sub in ["tables", "figures"] {
        let dir = out.join(sub);
        if std::fs::symlink_metadata(&dir).is_err() {
            continue;
        }
        check_output_dir(&dir)?;
        for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| ["csv", "md", "png", "svg"].iter().any(|w| x == *w)) {
                check_target(&p)?;
            }
        }
    }
    Ok(())
}

/// Writes tables, figures and REPORT.md for `rows`.
pub fn write_outputs(out: &Path, rows: &store::Rows, manifest: &Manifest) -> Result<(), RunError> {
    let experiments = manifest.experiments()?;
    let agg = aggregate::aggregate(rows, &experiments, manifest.replicates, manifest.duration_s);
    let tables = tables::tables(&agg);
    let dir = out.join("tables");
    std::fs::create_dir_all(&dir).map_err(FileError::on("create", &dir))?;
    for (stem, csv, md) in &tables {
        for (ext, text) in [("csv", csv), ("md", md)] {
            let path = dir.join(format!("{stem}.{ext}"));
            swarm_orchestrator::files::write_atomically(&path, text.as_bytes()).map_err(FileError::from)?;
        }
    }
    let figures = figures::draw_all(&out.join("figures"), &agg)?;
    let md = report::render(&agg, &tables, &figures, manifest.duration_s, &manifest.command());
    let path = out.join("REPORT.md");
    swarm_orchestrator::files::write_atomically(&path, md.as_bytes()).map_err(FileError::from)?;
    Ok(())
}

/// `swarm merge`: combines shard folders (or any campaign folders of the same trial
/// length and replicates) into `out`, with the outputs of an unsharded run.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), CampaignError> {
    let (rows, mut m, experiments) = read_alike(dirs)?;
    m.experiments = canonical(&experiments).iter().map(|e| e.name().to_string()).collect();
    m.shard = None;
    std::fs::create_dir_all(out).map_err(|e| RunError::File(FileError::on("create", out)(e)))?;
    m.write(out).map_err(RunError::Manifest)?;
    store::write_sorted(&out.join(store::TRIALS_CSV), &rows).map_err(RunError::Store)?;
    write_outputs(out, &rows, &m)?;
    Ok(())
}

/// The trials, the first manifest and the experiments of campaign folders that ran the
/// same replicates of the same trial length.
fn read_alike(dirs: &[PathBuf]) -> Result<(store::Rows, Manifest, Vec<Experiment>), InputError> {
    let mut rows = store::Rows::new();
    let mut manifest: Option<Manifest> = None;
    let mut experiments = Vec::new();
    for dir in dirs {
        let m = Manifest::read(dir)?.ok_or_else(|| InputError::NotACampaign(dir.clone()))?;
        experiments.extend(m.experiments()?);
        if let Some(first) = &manifest {
            if (first.duration_s, first.replicates) != (m.duration_s, m.replicates) {
                return Err(InputError::Unlike {
                    first: dirs[0].clone(),
                    first_replicates: first.replicates,
                    first_duration_s: first.duration_s,
                    dir: dir.clone(),
                    replicates: m.replicates,
                    duration_s: m.duration_s,
                });
            }
        } else {
            manifest = Some(m.clone());
        }
        let trials = dir.join(store::TRIALS_CSV);
        for row in store::read(&trials)?.into_values() {
            store::add(&mut rows, row, &trials)?;
        }
    }
    let m = manifest.ok_or(InputError::NothingToMerge)?;
    Ok((rows, m, experiments))
}
