//! The command line's arguments, one file per command, with their parsers.

mod learn;
pub mod num;
mod reproduce;
mod run;
mod scale;
mod scenario;
mod viz;

use clap::{Parser, Subcommand};

pub use self::learn::LearnArgs;
pub use self::reproduce::{ExperimentArg, MergeArgs, ReproduceArgs};
pub use self::run::{NoiseArg, RunArgs};
pub use self::scale::{BenchArgs, ScaleArgs};
pub use self::scenario::ScenarioArgs;
pub use self::viz::{RenderArgs, ReplayArgs};

/// Fault-tolerant foraging swarms after O'Keeffe, "Anticipating Degradation" (RA-L 2025).
#[derive(Debug, Parser)]
#[command(name = "swarm", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one trial and print a summary (and write results JSON with --out).
    Run(RunArgs),
    /// Print the complete default scenario as commented TOML (a starting point for --config):
    /// every key, the arena's entities (nests, walls, base, start positions) and the seed.
    Scenario(ScenarioArgs),
    /// Learn the faulty repertoires Y_M and Y_S of the AAPD detector from labelled runs.
    LearnY(LearnArgs),
    /// Benchmark the ipc transport: N = 5 ... 100 over 60 simulated seconds, and an event
    /// ping-pong round trip as the floor.
    BenchIpc(BenchArgs),
    /// Scaling and communication-load study: every N over both transports and both
    /// window-exchange policies, the analytic load model beside the measurement, and the
    /// global-versus-local trade-off in detection quality. Writes CSV, Markdown, PNG/SVG
    /// plots and COMMUNICATION.md. Resumable: a rerun with the same --out skips finished runs.
    Scale(ScaleArgs),
    /// (internal) The world process of an ipc run.
    #[command(name = "__world", hide = true)]
    InternalWorld,
    /// (internal) An agent process of an ipc run.
    #[command(name = "__agent", hide = true)]
    InternalAgent {
        /// Its robot.
        robot: u32,
    },
    /// (internal) The other end of the bench's ping-pong.
    #[command(name = "__pong", hide = true)]
    InternalPong {
        /// The ping's run id.
        run_id: String,
    },
    /// Run the paper's experiments and write its tables, figures and REPORT.md, ours beside
    /// the paper's numbers. Resumable: a rerun with the same --out skips finished trials.
    Reproduce(ReproduceArgs),
    /// Combine campaign folders (the shards of `swarm reproduce --shard`) into one.
    Merge(MergeArgs),
    /// Draw one frame of a recording (`swarm run --record`) as PNG or SVG.
    Render(RenderArgs),
    /// Write a recording as one self-contained HTML page that plays it.
    Replay(ReplayArgs),
}
