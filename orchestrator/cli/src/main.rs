//! `swarm`: run trials of fault-tolerant foraging swarms. See `swarm --help`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
