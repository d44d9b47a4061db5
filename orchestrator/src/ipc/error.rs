//! Why the ipc transport failed, each cause with what to check or do about it.

/// A failure of the ipc transport, described for a user: what went wrong and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum IpcError {
    /// The run's shared memory could not be set up: its iceoryx2 configuration, a node, a
    /// service or a port.
    #[error(
        "cannot set up the run's shared memory ({what}: {detail}); check that /dev/shm exists, is \
         writable and has room (`df -h /dev/shm`), and that the open-file limit allows 2 \
         descriptors per robot and 64 (`ulimit -n`)"
    )]
    SharedMemory {
        /// What was being set up.
        what: String,
        /// iceoryx2's account of the failure.
        detail: String,
    },
    /// Too little memory (RAM) for the run, found before anything was started.
    #[error(
        "not enough memory: N = {robots} needs about {need} (its processes and their shared memory \
         together), but {why}; {fix}, or give the run more memory",
        need = Bytes(*need),
        fix = fewer(*fits)
    )]
    MemoryShort {
        /// The robots of the run.
        robots: usize,
        /// What the run needs, estimated ([`super::preflight::memory_need`]).
        need: u64,
        /// What the machine can give ([`super::preflight::memory_room`]).
        room: u64,
        /// What sets `room`, with the numbers: the machine's available memory or a memory
        /// cgroup's limit.
        why: String,
        /// The most robots that fit.
        fits: usize,
    },
    /// Too little shared memory for the run, found before anything was started (or, during
    /// the run, the cause of a process's failure).
    #[error(
        "shared memory exhausted: {dir} has {free} free{of}, N = {robots} needs about {need}; free \
         some (`df -h {dir}`; files `sw_*` of killed runs can be removed once no swarm runs), or \
         {fix}",
        free = Bytes(*free),
        of = if *total > 0 { format!(" of {}", Bytes(*total)) } else { String::new() },
        need = Bytes(*need),
        fix = fewer(*fits)
    )]
    ShmExhausted {
        /// The shared-memory file system.
        dir: String,
        /// Its free bytes.
        free: u64,
        /// Its size (0: unknown).
        total: u64,
        /// The robots of the run.
        robots: usize,
        /// What the run needs, estimated ([`super::preflight::shared_memory_need`]).
        need: u64,
        /// The most robots that fit.
        fits: usize,
    },
    /// Too few free files (inodes) in the shared-memory file system for the run.
    #[error(
        "shared memory exhausted: {dir} has room for {free} more files, N = {robots} needs about \
         {need}; remove leftovers (`sw_*` files of killed runs), or {fix}",
        fix = fewer(*fits)
    )]
    ShmFiles {
        /// The shared-memory file system.
        dir: String,
        /// Files it can still hold.
        free: u64,
        /// The robots of the run.
        robots: usize,
        /// Files the run needs, estimated ([`super::preflight::files_need`]).
        need: u64,
        /// The most robots that fit.
        fits: usize,
    },
    /// The open-file limit is below what the orchestrator needs.
    #[error(
        "open-file limit too low: {limit} descriptors per process (hard limit {hard}), N = {robots} \
         needs about {need} in the orchestrator; raise it (`ulimit -n {need}`, or more), or {fix}",
        fix = fewer(*fits)
    )]
    FdLimit {
        /// The soft limit, already raised to the hard one.
        limit: u64,
        /// The hard limit.
        hard: u64,
        /// The robots of the run.
        robots: usize,
        /// Descriptors the orchestrator needs, estimated ([`super::preflight::descriptors_need`]).
        need: u64,
        /// The most robots that fit.
        fits: usize,
    },
    /// A file or directory the run would use is not this user's alone.
    #[error(
        "refusing to use {path}: {why}; the files of a run must be this user's and owner-only (see \
         docs/IPC.md, trust model)"
    )]
    NotPrivate {
        /// The file or directory.
        path: std::path::PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// An agent process failed: it exited with an error, or a signal it did not expect
    /// (a crash, SIGBUS from shared memory that could not be provided) killed it.
    #[error("agent of robot {robot} of run {run_id} {how}{cause}; stopped the run and {cleanup}")]
    AgentFailed {
        /// The run.
        run_id: String,
        /// The agent's robot.
        robot: u32,
        /// How and when it ended ("exited with status 1 (its error is above) during the
        /// run", "was killed by signal 7 (SIGBUS) at tick 120").
        how: Box<str>,
        /// The likely cause, if known (with its leading "; ").
        cause: Box<str>,
        /// What became of the run's files.
        cleanup: Cleanup,
    },
    /// A gateway between domains failed (an error exit or a crash; one killed from
    /// outside is its domain's loss, which the world records and the run survives).
    #[error("gateway of domain {domain} of run {run_id} {how}; stopped the run and {cleanup}")]
    GatewayFailed {
        /// The run.
        run_id: String,
        /// Its domain.
        domain: u32,
        /// How it ended.
        how: Box<str>,
        /// What became of the run's files.
        cleanup: Cleanup,
    },
    /// Agents never took part in the trial: they died, or never said hello, before tick 0.
    #[error(
        "{count} of {robots} agents of run {run_id} never took part in the trial (robots {list}: \
         {causes}); no results, {cleanup}",
        count = dead.len(),
        list = short_list(dead)
    )]
    AgentsDidNotStart {
        /// The run.
        run_id: String,
        /// The robots of the run.
        robots: usize,
        /// The robots that never took part.
        dead: Box<[u32]>,
        /// What the world recorded of them ("never started", "exited"), and the likely
        /// cause if known.
        causes: Box<str>,
        /// What became of the run's files.
        cleanup: Cleanup,
    },
    /// Stopped by Ctrl-C (SIGINT or SIGTERM) before there were results to report.
    #[error(
        "interrupted {phase} of run {run_id}: stopped every process of the run and {cleanup}; no results"
    )]
    Interrupted {
        /// The run.
        run_id: String,
        /// When ("while starting 120 of 300 agents").
        phase: String,
        /// What became of the run's files.
        cleanup: Cleanup,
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
        "the world process of run {run_id} {how} before the trial ended{cause}; stopped all {agents} \
         agents and {cleanup}"
    )]
    WorldDied {
        /// The run.
        run_id: String,
        /// How it ended ("was killed by signal 9 (SIGKILL)", "exited with ...").
        how: Box<str>,
        /// The likely cause, if known (with its leading "; ").
        cause: Box<str>,
        /// The agents stopped with it.
        agents: usize,
        /// What became of the run's files.
        cleanup: Cleanup,
    },
    /// The world's results could not be read.
    #[error(
        "bad results from the world: {0}; the world executable must be built from the same sources \
         as the orchestrator"
    )]
    BadResults(String),
    /// The run left iceoryx2 files behind (after `failure`, if it failed).
    #[error("{failure}run {run_id} {}", Cleanup(files.clone().into()))]
    LeftBehind {
        /// The run.
        run_id: String,
        /// What is left.
        files: Vec<std::path::PathBuf>,
        /// The run's failure before, if any, with a trailing "; ".
        failure: String,
    },
    /// Files of the run were open to other users (a mode with group or other bits, or
    /// another owner) while it ran: they were tightened, but what the run did is not
    /// trusted.
    #[error(
        "run {run_id} had files other users could open: {files:?}; they were made owner-only, but the \
         run is not trusted: run again, and report it (iceoryx2 changed how it creates files?)"
    )]
    NotOwnerOnly {
        /// The run.
        run_id: String,
        /// The files and their modes.
        files: Vec<String>,
    },
    /// A robot id outside the run's peer groups (a bug of the caller).
    #[error("robot {robot} is in no peer group of {robots}")]
    NoPeerGroup {
        /// The robot.
        robot: u32,
        /// The robots of the run.
        robots: usize,
    },
    /// The world's account of a failed start: agents said no hello within the hello
    /// phase's deadline, or died (or fell silent) before their first command. An
    /// infrastructure failure, never a robot's death in the trial; the world reports it and
    /// exits, and the orchestrator fails the run ([`IpcError::AgentsDidNotStart`] is its
    /// verdict when the world's results show the same).
    #[error(
        "{} of {robots} agents {what}: robot{} {}; the agents' own errors, if any, are printed above; \
         check the free shared memory (`df -h /dev/shm`), the open-file limit (`ulimit -n`) and the \
         machine's load",
        failed.len(),
        if failed.len() == 1 { "" } else { "s" },
        short_list(failed)
    )]
    StartFailed {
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

/// What became of a run's files after it failed: `cleaned up`, or the files that could not
/// be removed, named.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Cleanup(pub Box<[std::path::PathBuf]>);

impl std::fmt::Display for Cleanup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_empty() {
            return f.write_str("cleaned up");
        }
        write!(
            f,
            "could not remove {} of its files: {:?}; no process of the run is alive, so they can be \
             removed by hand",
            self.0.len(),
            self.0
        )
    }
}

/// A byte count for a reader: `900 kB`, `3.1 MB`.
pub struct Bytes(pub u64);

impl std::fmt::Display for Bytes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = self.0 as f64;
        if b < 1e6 {
            write!(f, "{:.0} kB", b / 1e3)
        } else if b < 1e9 {
            write!(f, "{:.1} MB", b / 1e6)
        } else {
            write!(f, "{:.1} GB", b / 1e9)
        }
    }
}

/// The fewer robots that a refused run could have, or one process for all of them: the
/// way out that every refusal of the machine's checks offers.
fn fewer(fits: usize) -> String {
    match fits {
        0 => "run them in one process (`--transport inproc`): not even one robot fits over ipc".into(),
        n => format!(
            "run fewer robots (at most about {n} fit) or all of them in one process (`--transport inproc`)"
        ),
    }
}

/// The first few of `robots`, and how many more.
pub(crate) fn short_list(robots: &[u32]) -> String {
    let shown: Vec<String> = robots.iter().take(8).map(u32::to_string).collect();
    match robots.len().saturating_sub(8) {
        0 => shown.join(", "),
        more => format!("{} and {more} more", shown.join(", ")),
    }
}

impl IpcError {
    /// The error with its claim about the run's files made true: variants that say what
    /// became of them get `left`; any other failure that left files becomes
    /// [`IpcError::LeftBehind`] naming them after it.
    pub fn with_cleanup(self, run_id: &str, left: Vec<std::path::PathBuf>) -> Self {
        match self {
            Self::WorldDied { run_id, how, cause, agents, .. } => {
                Self::WorldDied { run_id, how, cause, agents, cleanup: Cleanup(left.into()) }
            }
            Self::AgentFailed { run_id, robot, how, cause, .. } => {
                Self::AgentFailed { run_id, robot, how, cause, cleanup: Cleanup(left.into()) }
            }
            Self::GatewayFailed { run_id, domain, how, .. } => {
                Self::GatewayFailed { run_id, domain, how, cleanup: Cleanup(left.into()) }
            }
            Self::AgentsDidNotStart { run_id, robots, dead, causes, .. } => {
                Self::AgentsDidNotStart { run_id, robots, dead, causes, cleanup: Cleanup(left.into()) }
            }
            Self::Interrupted { run_id, phase, .. } => {
                Self::Interrupted { run_id, phase, cleanup: Cleanup(left.into()) }
            }
            e if left.is_empty() => e,
            e => Self::LeftBehind { run_id: run_id.into(), files: left, failure: format!("{e}; ") },
        }
    }

    /// Whether this is a refusal of the machine's checks before anything was started
    /// ([`super::preflight::check`]): the run cannot fit, so it deserves the status of bad
    /// input, not of a failure while running.
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            Self::MemoryShort { .. }
                | Self::ShmExhausted { .. }
                | Self::ShmFiles { .. }
                | Self::FdLimit { .. }
        )
    }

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
