//! The multi-process (`ipc`) transport: one world process and one process per robot,
//! talking over iceoryx2 shared memory in lockstep (see `docs/IPC.md`).
//!
//! One concept per module:
//! - [`names`]: what the processes agree on by name (services, nodes, events, ticks);
//! - [`cells`]: the arena's cells that route `local` exchange;
//! - [`control`]: the hand-off and report frames on the children's stdin and stdout;
//! - [`services`]: a run's isolated iceoryx2 configuration, every service with its
//!   limits, the ports of each process, and the cleanup of what a run leaves;
//! - [`peer`]: agent-to-agents messages (beacons now, behavioural windows later);
//! - [`world_proc`]: the world process, its tick loop and its supervision of agents;
//! - [`agent_proc`]: an agent process;
//! - [`launcher`]: the orchestrator's side: spawn, hand off, supervise, collect, clean up;
//! - [`figures`]: the communication-load figures of the results;
//! - [`bench`]: `swarm bench-ipc`.

pub mod agent_proc;
pub mod bench;
pub mod cells;
pub mod control;
pub mod figures;
pub mod launcher;
pub mod names;
pub mod peer;
pub mod services;
pub mod world_proc;

pub use figures::Communication;

/// A failure of the ipc transport, described for a user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IpcError(pub String);

impl std::fmt::Display for IpcError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for IpcError {}

/// Options of an ipc run.
#[derive(Clone, Debug, PartialEq)]
pub struct IpcOptions {
    /// Wall-clock milliseconds after which a silent agent is treated as dead.
    pub agent_timeout_ms: u64,
    /// Run at most this many times real time (0: as fast as possible).
    pub max_speed: f64,
    /// Test hook: at this tick every agent also sends malformed messages (0: never).
    pub inject_bad_at_tick: u64,
    /// The `swarm` executable to start the world and agents from; `None`: this process's
    /// own executable (right for the CLI; a test binary names the `swarm` binary here).
    pub exe: Option<std::path::PathBuf>,
}

impl Default for IpcOptions {
    fn default() -> Self {
        Self { agent_timeout_ms: 2000, max_speed: 0.0, inject_bad_at_tick: 0, exe: None }
    }
}

fn quiet_iceoryx() {
    use iceoryx2::prelude::*;
    set_log_level_from_env_or(LogLevel::Error);
}

/// Entry point of `swarm __world`.
pub fn world_main() -> std::process::ExitCode {
    quiet_iceoryx();
    match world_proc::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: world process: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Entry point of `swarm __agent ROBOT`.
pub fn agent_main(robot: u32) -> std::process::ExitCode {
    quiet_iceoryx();
    match agent_proc::main(robot) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: agent process {robot}: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
