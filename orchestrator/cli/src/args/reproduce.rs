//! `swarm reproduce` and `swarm merge`.

use std::path::PathBuf;

use clap::ValueEnum;
use swarm_orchestrator::Transport;

use super::num::{int_in, seconds, seeds_from_one};

/// The most trials run at once: far more threads than cores only cost memory (each
/// holds a world).
const MAX_JOBS: usize = 1024;

/// `swarm reproduce` experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExperimentArg {
    /// Table Bases: unchecked motor and sensor faults.
    #[value(name = "table-bases")]
    TableBases,
    /// Fig PFDDRAnalysis: the ideal detector over d0 = 0.1 ... 0.9 with T_P* and T_R*.
    #[value(name = "d0-sweep")]
    D0Sweep,
    /// Fig AAPD_Dets: delta at AAPD's detections.
    #[value(name = "aapd-deltas")]
    AapdDeltas,
    /// Fig AAPDAnalysis, Table AAPD: AAPD with T_P and T_R against the best T_R*.
    #[value(name = "aapd-compare")]
    AapdCompare,
    /// Beyond the paper: AAPD's deltas and false detections at N = 5, 10, 20, 50 for each
    /// suppression variant (sum, swarm, heard), global and local exchange.
    #[value(name = "aapd-sizes")]
    AapdSizes,
    /// All five.
    All,
}

/// `swarm reproduce` arguments.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Which experiment(s).
    #[arg(value_enum, default_value = "all")]
    pub what: Vec<ExperimentArg>,
    /// Seeds of every scenario, 1..=R (R replicates), R in [1, 1000] (seeds above 1000
    /// are for learning) [default: 1..=10, the paper's; 1..=2 with --quick].
    #[arg(long, value_name = "1..=R", allow_hyphen_values = true, value_parser = seeds_from_one(1000))]
    pub seeds: Option<u64>,
    /// The older spelling of `--seeds 1..=R`.
    #[arg(long, hide = true, conflicts_with = "seeds", value_name = "R", allow_hyphen_values = true, value_parser = int_in(1u64, 1000, "seeds above 1000 are for learning"))]
    pub replicates: Option<u64>,
    /// Trials run at once, in [1, 1024] [default: every core].
    #[arg(long, value_name = "J", allow_hyphen_values = true, value_parser = int_in(1usize, MAX_JOBS, ""))]
    pub jobs: Option<usize>,
    /// A first look: 2 replicates.
    #[arg(long)]
    pub quick: bool,
    /// Simulated seconds per trial, in (0, 86400] [default: 900, the paper's].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, value_parser = seconds)]
    pub duration: Option<f64>,
    /// Output folder (reused: finished trials are skipped).
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    pub out: PathBuf,
    /// Run only the K-th of N disjoint slices; combine the folders with `swarm merge`.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true, value_parser = swarm_studies::campaign::shard::parse_shard)]
    pub shard: Option<swarm_studies::campaign::shard::Shard>,
    /// How the world and the agents talk [default: inproc: a study runs its trials in
    /// this process (the same results as ipc, which one trial defaults to)].
    #[arg(long, value_enum, default_value_t = Transport::Inproc, hide_default_value = true)]
    pub transport: Transport,
}

/// `swarm merge` arguments.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Campaign folders to combine.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write the combined campaign.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write the report even if trials are missing (its first line says how many); without
    /// it an incomplete set of shards is refused.
    #[arg(long)]
    pub allow_partial: bool,
}
