//! A controller of one's own, run over both transports: every robot drives a slow circle.
//!
//! `cargo run --release --example own_controller` runs one trial in-process and one over
//! ipc, where this binary serves the world and agent processes itself, and exits 0 only
//! if the two results are the same (what `tests/ipc_equivalence.rs` checks).

use std::process::ExitCode;

use swarm_orchestrator::ipc::{entry, IpcOptions};
use swarm_orchestrator::{run_trial, Controller, Reply, RunOptions, Simulation};
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, RobotId, Scenario};

/// Turns on a circle of about 1 m radius, forever.
struct Circler {
    /// The beacon of its last tick, with no links: a reply lends it.
    beacon: Beacon,
}

impl Controller for Circler {
    fn step(&mut self, obs: &Observation, _: &[Beacon], _: &[&BehaviouralWindow]) -> Reply<'_> {
        let command = Command { v: 0.1, omega: 0.1, ..Command::idle(obs.tick, obs.robot) };
        self.beacon = Beacon::empty(obs.tick, obs.robot);
        Reply { command, beacon: &self.beacon, window: None }
    }
}

fn circler(robot: RobotId, _: &Scenario, _: u64) -> Circler {
    Circler { beacon: Beacon::empty(0, robot) }
}

fn main() -> ExitCode {
    if let Some(code) = entry::serve(circler) {
        return code; // a world or an agent process of the ipc run below
    }
    let mut s = Scenario::default();
    s.trial.robots = 4;
    s.trial.duration_s = 20.0;
    let inproc = Simulation::with_controllers(&s, 1, circler).expect("the default scenario builds").finish();
    let exe = std::env::current_exe().expect("this binary's path");
    let ipc = IpcOptions { exe: Some(exe), agent_timeout_ms: 60_000, ..IpcOptions::default() };
    let report = match run_trial(&s, 1, &RunOptions::ipc(ipc)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let communication = report.communication.as_ref().expect("an ipc run reports its communication");
    let agents = communication.processes.iter().filter(|p| p.role.starts_with("agent")).count();
    eprintln!("ipc: {agents} agent processes, {} ticks", communication.ticks);
    print!("{}", report.results.to_json());
    if report.results == inproc {
        ExitCode::SUCCESS
    } else {
        eprintln!("error: the ipc run of the circling controller differs from the in-process one");
        ExitCode::FAILURE
    }
}
