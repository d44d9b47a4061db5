//! Why the ipc transport failed, each cause with what to check or do about it.

/// A failure of the ipc transport, described for a user: what went wrong and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum IpcError {
    /// The run's shared memory could not be set up: its iceoryx2 configuration, a node, a
    /// service or a port.
    #[error(
        "cannot set up the run's shared memory ({what}: {detail}); check that /dev/shm exists, is \
         writable and has room (`df -h /dev/shm`), and that the open-file limit allows about 13 \
         descriptors per robot (`ulimit -n`)"
    )]
    SharedMemory {
        /// What was being set up.
        what: String,
        /// iceoryx2's account of the failure.
        detail: String,
    },
    /// A message could not be sent, received or waited for once the run was going.
    #[error(
        "lost the shared-memory exchange while {what} ({detail}); another process of the run has \
         probably died or its files were removed: see the errors above, and run again"
    )]
    Messaging {
        /// What the process was doing.
        what: String,
        /// iceoryx2's account of the failure.
        detail: String,
    },
    /// The executable the processes start from is unknown.
    #[error("cannot find the swarm executable ({0}); name it in `IpcOptions::exe`")]
    NoExecutable(String),
    /// A world or agent process could not be started.
    #[error(
        "cannot start {process} from {exe}: {detail}; `IpcOptions::exe` must name the `swarm` binary \
         or one that serves `__world` and `__agent ROBOT` (see `ipc::entry::serve`)"
    )]
    Spawn {
        /// The process's arguments.
        process: String,
        /// The executable.
        exe: String,
        /// The operating system's account of the failure.
        detail: String,
    },
    /// A process did not announce itself in time after it was started.
    #[error("the {0} process did not start")]
    DidNotStart(String),
    /// A hand-off or report frame could not be written or read on a child's stdin or
    /// stdout.
    #[error(
        "{what} failed: {detail}; world and agent processes are started by the orchestrator \
         (`swarm run --transport ipc`), which hands them the scenario on stdin and reads their \
         reports on stdout"
    )]
    ControlPlane {
        /// Which frame, which way.
        what: String,
        /// The account of the failure.
        detail: String,
    },
    /// The hand-off holds a scenario this process cannot read.
    #[error(
        "bad scenario in hand-off: {0}; the world and agent executables must be built from the same \
         sources as the orchestrator"
    )]
    BadScenario(String),
    /// The world refuses the scenario.
    #[error("the world refuses the scenario: {0}")]
    Scenario(String),
    /// The world process exited or was killed before the trial ended.
    #[error(
        "the world process of run {run_id} {how} before the trial ended; stopped all {agents} agents \
         and cleaned up"
    )]
    WorldDied {
        /// The run.
        run_id: String,
        /// How it ended ("was killed by signal 9", "exited with ...").
        how: String,
        /// The agents stopped with it.
        agents: usize,
    },
    /// The world's results could not be read.
    #[error(
        "bad results from the world: {0}; the world executable must be built from the same sources \
         as the orchestrator"
    )]
    BadResults(String),
    /// The run left iceoryx2 files behind.
    #[error(
        "run {run_id} left iceoryx2 files behind: {files:?}; no process of the run is alive, so they \
         can be removed by hand"
    )]
    LeftBehind {
        /// The run.
        run_id: String,
        /// What is left.
        files: Vec<std::path::PathBuf>,
    },
    /// A robot id outside the run's peer groups (a bug of the caller).
    #[error("robot {robot} is in no peer group of {robots}")]
    NoPeerGroup {
        /// The robot.
        robot: u32,
        /// The robots of the run.
        robots: usize,
    },
    /// Agents of the run did not start: they said no hello within the hello phase's
    /// deadline, or died (or fell silent) before their first command. An infrastructure
    /// failure, never a robot's death in the trial.
    #[error(
        "{} of {robots} agents {what}: robot{} {}; the agents' own errors, if any, are printed above; \
         check the free shared memory (`df -h /dev/shm`), the open-file limit (`ulimit -n`) and the \
         machine's load",
        failed.len(),
        if failed.len() == 1 { "" } else { "s" },
        first_robots(failed)
    )]
    AgentsDidNotStart {
        /// What they did not do ("never said hello within 5.1 s", ...).
        what: String,
        /// The robots of the run.
        robots: usize,
        /// The robots whose agent did not start, in robot-id order.
        failed: Vec<u32>,
    },
    /// An agent did not find the world's services within its start-up deadline.
    #[error(
        "the world's services did not appear within {waited_s} s; the world process has probably \
         failed (see its error above) or is starved of CPU"
    )]
    NoWorld {
        /// How long the agent waited, whole seconds.
        waited_s: u64,
    },
}

/// The first few of `robots`, and how many more.
fn first_robots(robots: &[u32]) -> String {
    const SHOWN: usize = 8;
    let ids: Vec<String> = robots.iter().take(SHOWN).map(u32::to_string).collect();
    match robots.len().saturating_sub(SHOWN) {
        0 => ids.join(", "),
        more => format!("{} and {more} more", ids.join(", ")),
    }
}

impl IpcError {
    /// A failure to set up `what` in shared memory.
    pub fn shared_memory(what: &str, e: impl std::fmt::Debug) -> Self {
        Self::SharedMemory { what: what.into(), detail: format!("{e:?}") }
    }

    /// A failure of the exchange while doing `what`.
    pub fn messaging(what: &str, e: impl std::fmt::Debug) -> Self {
        Self::Messaging { what: what.into(), detail: format!("{e:?}") }
    }

    /// A failure of the control plane while doing `what`.
    pub fn control_plane(what: &str, e: impl std::fmt::Display) -> Self {
        Self::ControlPlane { what: what.into(), detail: e.to_string() }
    }
}
