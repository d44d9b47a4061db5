//! Helpers shared by the whole-system tests.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::PathBuf;
use std::process::{Command, Output};

use swarm_orchestrator::{run_trial, Transport, TrialResults};
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};
use swarm_protocol::Scenario;

/// The `swarm` binary Cargo built for these tests.
pub fn swarm_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_swarm"))
}

/// Runs `swarm` with `args` and returns its output.
pub fn swarm(args: &[&str]) -> Output {
    Command::new(swarm_bin()).args(args).output().expect("the swarm binary runs")
}

/// A scratch directory of this test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default scenario with the few fields the tests vary.
pub fn scenario(robots: u32, algorithm: Algorithm, arena: ArenaKind, faults: FaultModel) -> Scenario {
    let mut s = Scenario::default();
    s.trial.robots = robots;
    s.trial.algorithm = algorithm;
    s.trial.arena = arena;
    s.degradation.faults = faults;
    s
}

/// Runs one in-process trial.
pub fn trial(s: &Scenario, seed: u64) -> TrialResults {
    run_trial(s, seed, Transport::Inproc).expect("trial runs")
}

/// The median of a pool of counts (as the paper pools every slot of every replicate).
pub fn pooled_median(pool: &[u32]) -> f64 {
    swarm_orchestrator::results::median(pool).expect("non-empty pool")
}
