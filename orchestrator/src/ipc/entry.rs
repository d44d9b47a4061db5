//! The entry points of the child processes of an ipc run: the world (`__world`) and one
//! agent per robot (`__agent ROBOT`).
//!
//! The `swarm` binary serves them with the paper's controller. A researcher's own binary
//! serves them with its own [`Controller`] through [`serve`], and the launcher starts it
//! when [`IpcOptions::exe`](super::options::IpcOptions::exe) names it:
//!
//! ```no_run
//! use swarm_orchestrator::ipc::entry;
//! # fn my_controller(_: u32, _: &swarm_protocol::Scenario, _: u64) -> swarm_agent::Agent { todo!() }
//! fn main() -> std::process::ExitCode {
//!     if let Some(code) = entry::serve(my_controller) {
//!         return code; // this process was a world or an agent of someone's ipc run
//!     }
//!     // ... the binary's own work, e.g. run_trial over ipc with `exe` set to itself
//!     std::process::ExitCode::SUCCESS
//! }
//! ```

use std::process::ExitCode;

use swarm_agent::Agent;
use swarm_protocol::{RobotId, Scenario};

use super::{agent_proc, world_proc};
use crate::controller::Controller;

/// The argument that makes a process the world of an ipc run.
pub const WORLD_ARG: &str = "__world";
/// The argument, followed by the robot id, that makes a process one agent of an ipc run.
pub const AGENT_ARG: &str = "__agent";
/// The argument, followed by the domain, that makes a process a gateway of a split run
/// (served by `swarm`, through `swarm-bridge`).
pub const GATEWAY_ARG: &str = "__gateway";

fn quiet_iceoryx() {
    use iceoryx2::prelude::*;
    set_log_level_from_env_or(LogLevel::Error);
}

/// Entry point of `swarm __world`.
pub fn world_main() -> ExitCode {
    quiet_iceoryx();
    match world_proc::main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: world process: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Entry point of `swarm __agent ROBOT`, with the paper's controller.
pub fn agent_main(robot: RobotId) -> ExitCode {
    agent_main_with(robot, Agent::new)
}

/// Entry point of an agent process of robot `robot` whose controller is
/// `factory(robot, scenario, seed)` (the scenario and seed come with the hand-off).
pub fn agent_main_with<C: Controller>(
    robot: RobotId,
    factory: impl FnOnce(RobotId, &Scenario, u64) -> C,
) -> ExitCode {
    quiet_iceoryx();
    match agent_proc::main(robot, factory) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: agent process {robot}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Serves this process as a child of an ipc run if its arguments say so: `__world`, or
/// `__agent ROBOT` with the controller `factory` makes. `None` if the arguments are
/// anything else, so the binary goes on with its own work.
pub fn serve<C: Controller>(factory: impl FnOnce(RobotId, &Scenario, u64) -> C) -> Option<ExitCode> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some(WORLD_ARG) => Some(world_main()),
        Some(AGENT_ARG) => match args.get(1).and_then(|r| r.parse().ok()) {
            Some(robot) => Some(agent_main_with(robot, factory)),
            None => {
                eprintln!("error: `{AGENT_ARG}` needs the robot id, a number from 0");
                Some(ExitCode::FAILURE)
            }
        },
        _ => None,
    }
}
