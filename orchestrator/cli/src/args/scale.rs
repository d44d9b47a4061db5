//! `swarm scale` and `swarm bench-ipc`.

use std::path::PathBuf;

use swarm_orchestrator::ipc::domain::MAX_DOMAINS;
use swarm_orchestrator::transport::MAX_IPC_ROBOTS;
use swarm_orchestrator::Transport;
use swarm_protocol::scenario::{DetectorKind, Suppression, MAX_ROBOTS};
use swarm_protocol::Exchange;

use super::num::{int_in, seconds, seeds_from_one};

/// The most seeds per grid point (as `swarm reproduce --replicates`).
const MAX_SEEDS: u64 = 1000;

/// `swarm bench-ipc` arguments: by default the scenario of the speed targets (GPF,
/// open arena scaled by sqrt(N / 10), AAPD on so that windows travel, global exchange).
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Swarm sizes, comma-separated, each in [1, 1000]: the bench runs over ipc only, one
    /// process per robot (larger swarms in process: `swarm scale --transport inproc`).
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 50, 100], allow_hyphen_values = true, value_parser = int_in(1u32, MAX_IPC_ROBOTS, ""))]
    pub robots: Vec<u32>,
    /// Window-exchange policies, comma-separated: a row for each N under each.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Exchange::Global])]
    pub exchange: Vec<Exchange>,
    /// Fault detector: aapd (its windows travel between the agents), ideal or none.
    #[arg(long, value_enum, default_value_t = DetectorKind::Aapd)]
    pub detector: DetectorKind,
    /// Keep this many robots per paper-sized (10 m x 10 m) arena: the arena of N robots is
    /// scaled by sqrt(N / D) (arena.scale). 0: the paper's arena at every size. In [0, 1000].
    #[arg(long, value_name = "D", default_value_t = 10, allow_hyphen_values = true, value_parser = int_in(0u32, MAX_IPC_ROBOTS, ""))]
    pub density_robots: u32,
    /// Simulated seconds per trial, in (0, 86400].
    #[arg(long, default_value_t = 60.0, allow_hyphen_values = true, value_parser = seconds)]
    pub duration: f64,
    /// Seed.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = int_in(0u64, u64::MAX, ""))]
    pub seed: u64,
    /// Also write the table as CSV to FILE (a file: the table itself goes to standard
    /// output).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

/// `swarm scale` arguments.
#[derive(Debug, clap::Args)]
pub struct ScaleArgs {
    /// Swarm sizes of the grid, comma-separated, each in [1, 10000]: every size runs over
    /// every transport and policy, so at most 1000 with ipc among the transports (a process
    /// per robot) and at most 1024 with local among the policies (a radio names 1024 robots).
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 50, 100, 200], allow_hyphen_values = true, value_parser = int_in(1u32, MAX_ROBOTS, ""))]
    pub robots: Vec<u32>,
    /// Transports of the grid, comma-separated (the study compares them) [default:
    /// ipc,inproc].
    #[arg(long, hide_default_value = true, value_enum, value_delimiter = ',', default_values_t = [Transport::Ipc, Transport::Inproc])]
    pub transport: Vec<Transport>,
    /// Window-exchange policies, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Exchange::Global, Exchange::Local])]
    pub exchange: Vec<Exchange>,
    /// Radio ranges R_c of the local policy, metres, comma-separated (each in (0, 100000]).
    #[arg(long = "range", value_name = "R_C", value_delimiter = ',', default_values_t = [5.0], allow_hyphen_values = true)]
    pub ranges: Vec<f64>,
    /// Domain counts, comma-separated, each in [1, 16] and at most the smallest N of
    /// --robots: every ipc point of the grid also runs split over each K above 1 (robot i
    /// in domain i mod K, the domains bridged by gateways over Zenoh on loopback), beside
    /// its run in one domain, which always runs. 1: no split.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = [1u32], allow_hyphen_values = true, value_parser = int_in(1u32, MAX_DOMAINS, ""))]
    pub domains: Vec<u32>,
    /// Seeds of every grid point, 1..=S, S in [1, 1000] [default: 1..=3].
    #[arg(long, value_name = "1..=S", default_value_t = 3, hide_default_value = true, allow_hyphen_values = true, value_parser = seeds_from_one(MAX_SEEDS))]
    pub seeds: u64,
    /// Simulated seconds per grid trial.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// Keep this many robots per paper-sized (10 m x 10 m) arena: the arena of N robots is
    /// scaled by sqrt(N / D) (arena.scale). 0: the paper's arena at every size. In [0, 1000].
    #[arg(long, value_name = "D", default_value_t = 10, allow_hyphen_values = true, value_parser = int_in(0u32, MAX_IPC_ROBOTS, ""))]
    pub density_robots: u32,
    /// Swarm sizes of the trade-off study (degrading swarms, AAPD, T_P), comma-separated,
    /// each in [1, 10000] (its trials run in process), at most 1024 with local among the
    /// policies.
    #[arg(long, value_delimiter = ',', default_values_t = [10u32, 20, 50], allow_hyphen_values = true, value_parser = int_in(1u32, MAX_ROBOTS, ""))]
    pub trade_off_robots: Vec<u32>,
    /// Seeds of the trade-off study, 1..=S, S in [1, 1000] [default: 1..=6].
    #[arg(long, value_name = "1..=S", default_value_t = 6, hide_default_value = true, allow_hyphen_values = true, value_parser = seeds_from_one(MAX_SEEDS))]
    pub trade_off_seeds: u64,
    /// Simulated seconds per trade-off trial.
    #[arg(long, value_name = "SECONDS", default_value_t = 900.0, allow_hyphen_values = true)]
    pub trade_off_duration: f64,
    /// AAPD suppression variants of the trade-off study, comma-separated: sum (the
    /// paper's), swarm, heard.
    #[arg(long, value_enum, value_name = "VARIANTS", value_delimiter = ',', default_values_t = [Suppression::Sum, Suppression::Heard])]
    pub trade_off_suppression: Vec<Suppression>,
    /// Skip the trade-off study.
    #[arg(long)]
    pub no_trade_off: bool,
    /// Output folder (reused: finished runs are skipped).
    #[arg(long, value_name = "DIR", default_value = "scale")]
    pub out: PathBuf,
    /// Where to write COMMUNICATION.md [default: <out>/COMMUNICATION.md].
    #[arg(long, value_name = "FILE")]
    pub doc: Option<PathBuf>,
    /// Wall milliseconds after which a silent agent of an ipc run counts as dead, in
    /// [10, 3600000].
    #[arg(long, value_name = "MS", default_value_t = 10_000, allow_hyphen_values = true, value_parser = int_in(10u64, 3_600_000, ""))]
    pub agent_timeout_ms: u64,
}
