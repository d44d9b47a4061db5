//! The command line's arguments, one file per command, with their parsers.

mod gateway;
mod learn;
pub mod num;
pub mod out;
mod reproduce;
mod run;
mod scale;
mod scenario;
mod viz;

use clap::{Parser, Subcommand};

pub use self::gateway::GatewayArgs;
pub use self::learn::LearnArgs;
pub use self::out::{is_stdout, STDOUT};
pub use self::reproduce::{ExperimentArg, MergeArgs, ReproduceArgs};
pub use self::run::{NoiseArg, RunArgs};
pub use self::scale::{BenchArgs, ScaleArgs};
pub use self::scenario::ScenarioArgs;
pub use self::viz::{ExportArgs, RenderArgs, ReplayArgs};

/// The command line, its `--version` naming the git commit of the build as well.
pub fn command() -> clap::Command {
    use clap::CommandFactory;
    let p = swarm_orchestrator::provenance::Provenance::current();
    Cli::command().version(format!("{} (commit {})", p.swarm_version, p.git_commit))
}

/// The parsed command line (exits 2 with clap's message on bad input).
pub fn parse() -> Cli {
    use clap::FromArgMatches;
    let matches = command().get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// Fault-tolerant foraging swarms after O'Keeffe, "Anticipating Degradation" (RA-L 2025).
#[derive(Debug, Parser)]
#[command(name = "swarm", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// Print less: a run prints only its one-line summary; no progress.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// No progress bar and no progress lines (a long run, `reproduce`, `scale`).
    #[arg(long, global = true)]
    pub no_progress: bool,
}

impl Cli {
    /// The flags every subcommand takes.
    pub fn globals(&self) -> Globals {
        Globals { quiet: self.quiet, progress: !(self.quiet || self.no_progress) }
    }
}

/// The global flags, as the commands use them.
#[derive(Clone, Copy, Debug)]
pub struct Globals {
    /// `-q`.
    pub quiet: bool,
    /// Show progress (neither `-q` nor `--no-progress`).
    pub progress: bool,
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
    /// Benchmark the ipc transport (ipc only: N up to 1000, a process per robot): a trial
    /// of 60 simulated seconds for each N (5 ... 100) and exchange policy, GPF in the open
    /// arena scaled by sqrt(N / 10) with AAPD on, and an event ping-pong round trip as the
    /// floor.
    BenchIpc(BenchArgs),
    /// Scaling and communication-load study: every N over both transports and both
    /// window-exchange policies (N up to 1000 over ipc, up to 10000 in process), the
    /// analytic load model beside the measurement, and the global-versus-local trade-off in
    /// detection quality. Writes CSV, Markdown, PNG/SVG plots and COMMUNICATION.md.
    /// Resumable: a rerun with the same --out skips finished runs.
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
    /// (internal) The gateway of one domain of a split ipc run.
    #[command(name = "__gateway", hide = true)]
    InternalGateway {
        /// Its domain (0: the world's).
        domain: u32,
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
    /// Run one domain of a swarm whose world is on another host: connect to the world's
    /// gateway (`swarm run --domains K --remote-domains D --listen ENDPOINT` there), start
    /// this domain's agents here, and bridge them over Zenoh (docs/DISTRIBUTED.md).
    Gateway(GatewayArgs),
    /// Draw one frame of a recording (`swarm run --record`) as PNG or SVG.
    Render(RenderArgs),
    /// Write a recording as one self-contained HTML page that plays it.
    Replay(ReplayArgs),
    /// Write a recording as tables: one CSV row per robot per tick (`--csv`).
    Export(ExportArgs),
    /// Print a shell completion script, e.g. `swarm completions bash > ~/.local/share/bash-completion/completions/swarm`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff), e.g. `swarm man > swarm.1 && man ./swarm.1`.
    Man,
}
