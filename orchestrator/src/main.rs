//! `swarm`: run trials of fault-tolerant foraging swarms. See `swarm --help`.

fn main() -> std::process::ExitCode {
    swarm_orchestrator::cli::main()
}
