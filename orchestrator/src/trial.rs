//! One trial, from (scenario, seed) to results, over a chosen transport.

use swarm_protocol::Scenario;
use swarm_world::{World, WorldError};

use crate::results::TrialResults;

/// How the world and the agents talk.
#[derive(Clone, Debug, PartialEq)]
pub enum Transport {
    /// Everything in one thread (the fast path for campaigns).
    Inproc,
    /// One world process and one process per robot over iceoryx2.
    Ipc(crate::ipc::IpcOptions),
}

/// Why a trial could not run.
#[derive(Debug)]
pub enum TrialError {
    /// The scenario cannot be built into a world.
    World(WorldError),
    /// The multi-process transport failed.
    Ipc(crate::ipc::IpcError),
}

impl std::fmt::Display for TrialError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrialError::World(e) => e.fmt(f),
            TrialError::Ipc(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for TrialError {}

/// Runs one whole trial and returns its results.
///
/// ```
/// use swarm_orchestrator::{run_trial, Transport};
/// use swarm_protocol::Scenario;
/// let mut s = Scenario::default();
/// s.trial.duration_s = 10.0;
/// let a = run_trial(&s, 7, Transport::Inproc).unwrap();
/// let b = run_trial(&s, 7, Transport::Inproc).unwrap();
/// assert_eq!(a.to_json(), b.to_json());
/// assert_eq!(a.ticks, 60);
/// ```
pub fn run_trial(scenario: &Scenario, seed: u64, transport: Transport) -> Result<TrialResults, TrialError> {
    run_trial_observed(scenario, seed, transport, |_| {})
}

/// Runs one whole trial, calling `on_tick` with the world after every tick (a recorder,
/// say); the observer only reads, so the results are those of [`run_trial`].
pub fn run_trial_observed(
    scenario: &Scenario,
    seed: u64,
    transport: Transport,
    mut on_tick: impl FnMut(&World),
) -> Result<TrialResults, TrialError> {
    match transport {
        Transport::Inproc => {
            let world = crate::inproc::run(scenario, seed, |w, _| on_tick(w)).map_err(TrialError::World)?;
            Ok(TrialResults::from_world(scenario, seed, &world))
        }
        Transport::Ipc(opts) => {
            // the world process would refuse the scenario too; say so before spawning
            swarm_world::World::new(scenario, seed).map_err(TrialError::World)?;
            crate::ipc::launcher::run(scenario, seed, &opts).map(|o| o.results).map_err(TrialError::Ipc)
        }
    }
}
