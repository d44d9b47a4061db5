//! Reproducing the paper: `swarm reproduce` and `swarm merge`.
//!
//! - [`experiments`]: which scenarios and seeds each experiment expands to;
//! - [`runner`]: runs them in parallel, appending each finished trial to disk at once;
//! - [`store`]: the raw per-trial CSV;
//! - [`shard`]: disjoint slices of a campaign for many machines;
//! - [`paper`]: the paper's published numbers;
//! - [`aggregate`]: pooled medians and the tables, ours beside the paper's;
//! - [`figures`]: the figures (PNG and SVG);
//! - [`report`]: `REPORT.md` with each of the paper's claims checked.
//!
//! An output folder holds `campaign.json` (what was asked), `trials.csv`, `tables/`,
//! `figures/` and `REPORT.md`. Everything but the progress output is a function of the
//! trials on record, so a resumed, sharded-and-merged or uninterrupted campaign ends with
//! the same files.

pub mod aggregate;
pub mod experiments;
pub mod figures;
pub mod paper;
pub mod report;
pub mod runner;
pub mod shard;
pub mod store;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use experiments::Experiment;
use shard::Shard;

use swarm_orchestrator::RunOptions;

/// The campaign description file inside `--out`.
pub const MANIFEST: &str = "campaign.json";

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
}

impl Manifest {
    fn experiments(&self) -> Result<Vec<Experiment>, String> {
        self.experiments
            .iter()
            .map(|n| Experiment::from_name(n).ok_or_else(|| format!("unknown experiment `{n}`")))
            .collect()
    }

    fn read(dir: &Path) -> Result<Option<Manifest>, String> {
        let path = dir.join(MANIFEST);
        match std::fs::read_to_string(&path) {
            Ok(t) => serde_json::from_str(&t).map(Some).map_err(|e| format!("{}: {e}", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("cannot read {}: {e}", path.display())),
        }
    }

    fn write(&self, dir: &Path) -> Result<(), String> {
        let text = serde_json::to_string_pretty(self).expect("serialises") + "\n";
        swarm_orchestrator::files::write_atomically(&dir.join(MANIFEST), text.as_bytes())
            .map_err(|e| e.to_string())
    }
}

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

/// Why a campaign command failed.
#[derive(Debug)]
pub enum CampaignError {
    /// Bad input (exit 2).
    Input(String),
    /// Failed while running (exit 1).
    Run(String),
}

/// What a campaign did.
#[derive(Debug)]
pub struct Outcome {
    /// The run.
    pub run: runner::RunSummary,
    /// Files written (besides trials.csv).
    pub outputs: bool,
}

/// The one command that regenerates a campaign's outputs, as the report prints it.
fn command(m: &Manifest) -> String {
    let what = if m.experiments.len() == Experiment::ALL.len() {
        "all".to_string()
    } else {
        m.experiments.join(" ")
    };
    format!("swarm reproduce {what} --replicates {} --duration {}", m.replicates, m.duration_s)
}

/// Runs a campaign (or its shard), then writes its outputs (a shard writes only its
/// trials; `swarm merge` makes the outputs of all shards).
pub fn reproduce(c: &Campaign) -> Result<Outcome, CampaignError> {
    let experiments = canonical(&c.experiments);
    let mut jobs = experiments::jobs(&experiments, c.replicates, Some(c.duration_s));
    if let Some(first) = jobs.first() {
        first.scenario.validate().map_err(|e| {
            CampaignError::Input(format!(
                "invalid value for `{}` (--duration): got {}; accepted: {}",
                e.field, e.got, e.accepted
            ))
        })?;
    }
    if let Some(s) = c.shard {
        jobs = s.select(jobs);
    }
    std::fs::create_dir_all(&c.out)
        .map_err(|e| CampaignError::Run(format!("cannot create {}: {e}", c.out.display())))?;
    let manifest = Manifest {
        experiments: experiments.iter().map(|e| e.name().to_string()).collect(),
        replicates: c.replicates,
        duration_s: c.duration_s,
        shard: c.shard.map(|s| format!("{}/{}", s.index, s.count)),
    };
    if let Some(old) = Manifest::read(&c.out).map_err(CampaignError::Input)? {
        if old.duration_s != manifest.duration_s || old.shard != manifest.shard {
            return Err(CampaignError::Input(format!(
                "{} holds a campaign of {} s trials (shard {:?}); this one asks for {} s (shard {:?}): use another --out",
                c.out.display(),
                old.duration_s,
                old.shard,
                manifest.duration_s,
                manifest.shard
            )));
        }
    }
    manifest.write(&c.out).map_err(CampaignError::Run)?;
    let trials = c.out.join(store::TRIALS_CSV);
    let run = runner::run(&jobs, &trials, c.jobs, &c.run, c.progress).map_err(CampaignError::Run)?;
    let rows = store::read(&trials).map_err(CampaignError::Run)?;
    store::write_sorted(&trials, &rows).map_err(|e| CampaignError::Run(e.to_string()))?;
    let outputs = c.shard.is_none();
    if outputs {
        write_outputs(&c.out, &rows, &manifest).map_err(CampaignError::Run)?;
    }
    Ok(Outcome { run, outputs })
}

/// Writes tables, figures and REPORT.md for `rows`.
pub fn write_outputs(out: &Path, rows: &store::Rows, manifest: &Manifest) -> Result<(), String> {
    let experiments = manifest.experiments()?;
    let agg = aggregate::aggregate(rows, &experiments, manifest.replicates, manifest.duration_s);
    let tables = aggregate::tables(&agg);
    let dir = out.join("tables");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    for (stem, csv, md) in &tables {
        for (ext, text) in [("csv", csv), ("md", md)] {
            let path = dir.join(format!("{stem}.{ext}"));
            swarm_orchestrator::files::write_atomically(&path, text.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
    }
    let figures = figures::draw_all(&out.join("figures"), &agg)?;
    let md = report::render(&agg, &tables, &figures, manifest.duration_s, &command(manifest));
    let path = out.join("REPORT.md");
    swarm_orchestrator::files::write_atomically(&path, md.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// `swarm merge`: combines shard folders (or any campaign folders of the same trial
/// length and replicates) into `out`, with the outputs of an unsharded run.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), CampaignError> {
    let mut rows = store::Rows::new();
    let mut manifest: Option<Manifest> = None;
    let mut experiments = Vec::new();
    for dir in dirs {
        let m = Manifest::read(dir).map_err(CampaignError::Input)?.ok_or_else(|| {
            CampaignError::Input(format!("{} holds no {MANIFEST}: not a campaign folder", dir.display()))
        })?;
        experiments.extend(m.experiments().map_err(CampaignError::Input)?);
        if let Some(first) = &manifest {
            if (first.duration_s, first.replicates) != (m.duration_s, m.replicates) {
                return Err(CampaignError::Input(format!(
                    "{} ran {} replicates of {} s, {} ran {} of {} s: only like campaigns merge",
                    dirs[0].display(),
                    first.replicates,
                    first.duration_s,
                    dir.display(),
                    m.replicates,
                    m.duration_s
                )));
            }
        } else {
            manifest = Some(m.clone());
        }
        let trials = dir.join(store::TRIALS_CSV);
        for row in store::read(&trials).map_err(CampaignError::Input)?.into_values() {
            store::add(&mut rows, row, &trials).map_err(CampaignError::Input)?;
        }
    }
    let mut m = manifest.ok_or_else(|| CampaignError::Input("nothing to merge".into()))?;
    m.experiments = canonical(&experiments).iter().map(|e| e.name().to_string()).collect();
    m.shard = None;
    std::fs::create_dir_all(out)
        .map_err(|e| CampaignError::Run(format!("cannot create {}: {e}", out.display())))?;
    m.write(out).map_err(CampaignError::Run)?;
    store::write_sorted(&out.join(store::TRIALS_CSV), &rows)
        .map_err(|e| CampaignError::Run(e.to_string()))?;
    write_outputs(out, &rows, &m).map_err(CampaignError::Run)
}
