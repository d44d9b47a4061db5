//! What `swarm scale` is asked to do, and the names of its grid points: shared by the
//! runner, the tables and the document, so it depends on none of them.

use std::path::PathBuf;

use swarm_protocol::{Exchange, Scenario};

use super::measure::Point;
use super::policy::{self, Policy, PolicyStudy};
use swarm_orchestrator::Transport;

/// Everything `swarm scale` varies.
#[derive(Clone, Debug)]
pub struct ScaleStudy {
    /// Swarm sizes of the grid.
    pub robots: Vec<u32>,
    /// Transports of the grid.
    pub transports: Vec<Transport>,
    /// Exchange policies of the grid.
    pub policies: Vec<Policy>,
    /// Domain counts above 1 that every ipc point also runs split over (round robin),
    /// beside its one-domain run; empty: no split.
    pub domains: Vec<u32>,
    /// Seeds `1..=seeds` per grid point.
    pub seeds: u64,
    /// Simulated seconds per grid trial.
    pub duration_s: f64,
    /// Robots per paper-sized arena for constant density (`None`: the paper's arena).
    pub density_robots: Option<u32>,
    /// The trade-off study (`None`: skipped).
    pub trade_off: Option<PolicyStudy>,
    /// Output directory.
    pub out: PathBuf,
    /// Where to write `COMMUNICATION.md` (its figures link into `out`).
    pub doc: PathBuf,
    /// The command line, for the report.
    pub command: String,
    /// Agent timeout of ipc runs, ms.
    pub agent_timeout_ms: u64,
    /// Show progress on stderr.
    pub progress: bool,
}

/// The scenario of a grid point (see [`policy::study_scenario`]).
pub fn grid_scenario(study: &ScaleStudy, n: u32, policy: &Policy) -> Scenario {
    policy::study_scenario(n, study.duration_s, study.density_robots, policy)
}

/// The key that identifies a grid point on record: a rerun skips the keys it finds.
pub fn point_key(
    n: u32,
    transport: Transport,
    policy: &str,
    seed: u64,
    duration_s: f64,
    scale: f64,
) -> String {
    format!("{n}/{transport}/{policy}/{seed}/{duration_s}/{scale}")
}

/// The key of a grid point split over `domains` (one domain: `key` itself, so the
/// points of a study without splits keep their keys).
pub fn split_key(key: String, domains: u32) -> String {
    if domains > 1 {
        format!("{key}/{domains}-domains")
    } else {
        key
    }
}

/// The key of a measured point, as [`point_key`] and [`split_key`] spell it for the grid.
pub fn key_of(p: &Point) -> String {
    split_key(unsplit_key(p), p.split.as_ref().map_or(1, |s| s.domains))
}

/// The key of a measured point's trial in one domain (its own key if it was not split).
pub fn unsplit_key(p: &Point) -> String {
    point_key(p.n, p.transport, &policy_of(p), p.seed, p.ticks as f64, p.arena_scale)
}

/// The exchange policy label of a measured point (`global`, `local-3m`).
pub fn policy_of(p: &Point) -> String {
    match p.range_m {
        Some(r) => Policy { exchange: Exchange::Local, range_m: r }.label(),
        None => "global".into(),
    }
}
