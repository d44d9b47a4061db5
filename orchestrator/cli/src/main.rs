//! `swarm`: run trials of fault-tolerant foraging swarms. See `swarm --help`.
//!
//! A thin binary over the library crates: [`args`] (clap's arguments), [`scenario`] (the
//! scenario a run's flags describe), [`commands`] (one per subcommand), [`summary`]
//! (what a run prints) and [`error`] (the exit statuses, decided in one place).
#![warn(missing_docs)]

mod args;
mod commands;
mod error;
mod scenario;
mod summary;

use std::process::ExitCode;

use swarm_protocol::scenario::{preset_toml, ArenaKind};

use args::Command;
use error::CliError;

fn main() -> ExitCode {
    let cli = args::parse();
    let g = cli.globals();
    let outcome = match &cli.command {
        Command::Run(args) => commands::run::run(args, g),
        Command::Scenario(args) => {
            print!("{}", preset_toml(args.preset.unwrap_or(ArenaKind::Open)));
            Ok(())
        }
        Command::LearnY(args) => commands::learn::learn_y(args, g),
        Command::BenchIpc(b) => commands::bench::bench(b),
        Command::InternalWorld => return swarm_orchestrator::ipc::world_main(),
        Command::InternalAgent { robot } => return swarm_orchestrator::ipc::agent_main(*robot),
        Command::InternalGateway { domain } => return swarm_bridge::run::gateway_main(*domain),
        Command::InternalPong { run_id } => {
            swarm_orchestrator::ipc::bench::pong_main(run_id).map_err(CliError::from)
        }
        Command::Reproduce(args) => commands::reproduce::reproduce(args, g),
        Command::Scale(args) => commands::scale::scale(args, g),
        Command::Merge(args) => commands::reproduce::merge(args),
        Command::Gateway(args) => commands::gateway::gateway(args, g.quiet),
        Command::Render(args) => commands::viz::render(args),
        Command::Replay(args) => commands::viz::replay(args),
        Command::Export(args) => commands::export::export(args),
        Command::Completions { shell } => commands::help::completions(*shell),
        Command::Man => commands::help::man(),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
