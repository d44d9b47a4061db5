//! One trial, from (scenario, seed) to its report, over a chosen transport.

use serde::{Deserialize, Serialize};
use swarm_protocol::Scenario;
use swarm_world::{World, WorldError};

use crate::ipc::{IpcError, IpcOptions};
use crate::report::RunReport;

/// How the world and the agents talk.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    /// Everything in one thread (the fast path for campaigns).
    #[default]
    Inproc,
    /// One world process and one process per robot over iceoryx2.
    Ipc,
}

impl Transport {
    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Transport::Inproc => "inproc",
            Transport::Ipc => "ipc",
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a trial runs: the transport and, for [`Transport::Ipc`], its options.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// The transport.
    pub transport: Transport,
    /// Options of the ipc transport (unread in-process).
    pub ipc: IpcOptions,
}

impl RunOptions {
    /// In one thread.
    pub fn inproc() -> Self {
        Self::default()
    }

    /// One process per robot, with `ipc`.
    pub fn ipc(ipc: IpcOptions) -> Self {
        Self { transport: Transport::Ipc, ipc }
    }
}

/// Why a trial could not run.
#[derive(Debug, thiserror::Error)]
pub enum TrialError {
    /// The scenario cannot be built into a world.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The multi-process transport failed.
    #[error(transparent)]
    Ipc(#[from] IpcError),
}

/// Runs one whole trial and returns its report.
///
/// ```
/// use swarm_orchestrator::{run_trial, RunOptions};
/// use swarm_protocol::Scenario;
/// let mut s = Scenario::default();
/// s.trial.duration_s = 10.0;
/// let a = run_trial(&s, 7, &RunOptions::inproc()).unwrap();
/// let b = run_trial(&s, 7, &RunOptions::inproc()).unwrap();
/// assert_eq!(a, b);
/// assert_eq!(a.results.ticks, 60);
/// assert!(a.communication.is_none());
/// ```
pub fn run_trial(scenario: &Scenario, seed: u64, options: &RunOptions) -> Result<RunReport, TrialError> {
    match options.transport {
        Transport::Inproc => run_trial_observed(scenario, seed, |_| {}).map(RunReport::of),
        Transport::Ipc => {
            // the world process would refuse the scenario too; say so before spawning
            World::new(scenario, seed)?;
            Ok(crate::ipc::launcher::run(scenario, seed, &options.ipc)?)
        }
    }
}

/// Runs one whole trial in this thread, calling `on_tick` with the world after every
/// tick (a recorder, say); the observer only reads, so the results are those of
/// [`run_trial`].
pub fn run_trial_observed(
    scenario: &Scenario,
    seed: u64,
    mut on_tick: impl FnMut(&World),
) -> Result<crate::TrialResults, TrialError> {
    let world = crate::inproc::run(scenario, seed, |w, _| on_tick(w))?;
    Ok(crate::TrialResults::from_world(scenario, seed, &world))
}
