//! One trial, from (scenario, seed) to its report, over a chosen transport.

use swarm_protocol::Scenario;
use swarm_world::{World, WorldError};

use crate::inproc::Simulation;
use crate::ipc::error::IpcError;
use crate::ipc::options::IpcOptions;
use crate::report::RunReport;
pub use crate::transport::Transport;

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
        Transport::Inproc => Ok(RunReport::of(Simulation::new(scenario, seed)?.finish())),
        Transport::Ipc => {
            // the world process would refuse the scenario too; say so before spawning
            World::new(scenario, seed)?;
            Ok(crate::ipc::launcher::run(scenario, seed, &options.ipc)?)
        }
    }
}
