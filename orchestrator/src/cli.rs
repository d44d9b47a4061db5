//! The `swarm` command line.
//!
//! Exit status: 0 on success, 2 for bad input (a flag or config value out of range,
//! a malformed file), 1 for anything that failed while running.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel, DEFAULT_SCENARIO_TOML};
use swarm_protocol::{ConfigError, Scenario};

use crate::results::TrialResults;
use crate::trial::{run_trial, Transport};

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
    /// Print the complete default scenario as commented TOML (a starting point for --config).
    Scenario,
    /// Benchmark the ipc transport: N = 5 ... 100 over 60 simulated seconds, and an event
    /// ping-pong round trip as the floor.
    BenchIpc(BenchArgs),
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
}

/// `swarm bench-ipc` arguments.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Swarm sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 50, 100])]
    pub robots: Vec<u32>,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// `--algorithm` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AlgorithmArg {
    /// Global Positioning Foraging (Algorithm 1).
    Gpf,
    /// Local Positioning Foraging (Algorithm 2).
    Lpf,
}

/// `--arena` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ArenaArg {
    /// Walls and nests only.
    Open,
    /// Three corridors between base and nests.
    Constrained,
}

/// `--transport` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TransportArg {
    /// One world process and one process per robot over iceoryx2 shared memory.
    Ipc,
    /// World and agents in one process (the fast path for campaigns).
    Inproc,
}

/// `swarm run` arguments. Flags override the `--config` file, which overrides the defaults.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML, any subset of the keys `swarm scenario` prints).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Number of robots N [default: 10].
    #[arg(long, value_name = "N")]
    pub robots: Option<u32>,
    /// Foraging algorithm [default: gpf].
    #[arg(long, value_enum)]
    pub algorithm: Option<AlgorithmArg>,
    /// Arena [default: open].
    #[arg(long, value_enum)]
    pub arena: Option<ArenaArg>,
    /// Seed of every random choice in the trial.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated seconds [default: 900].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Unchecked faults, as in the paper's Table Bases: none, motor:SHARE[:P] or
    /// sensor:SHARE[:P] (SHARE of the swarm afflicted, drop probability P per second,
    /// default 0.33), e.g. motor:0.4.
    #[arg(long, value_name = "SPEC", value_parser = parse_faults, allow_hyphen_values = true)]
    pub faults: Option<FaultModel>,
    /// Every coefficient of every robot degrades with its own p ~ U[PMIN, PMAX] per second
    /// (the paper's all-robots case, e.g. 0.01:0.15). Overrides --faults.
    #[arg(long, value_name = "PMIN:PMAX", value_parser = parse_degrade_all, allow_hyphen_values = true)]
    pub degrade_all: Option<FaultModel>,
    /// How the world and the agents talk.
    #[arg(long, value_enum, default_value = "ipc")]
    pub transport: TransportArg,
    /// ipc: an agent silent for this many wall-clock milliseconds is treated as dead.
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    pub agent_timeout_ms: u64,
    /// ipc: run at most this many times real time (0: as fast as possible).
    #[arg(long, value_name = "X", default_value_t = 0.0, allow_negative_numbers = true)]
    pub max_speed: f64,
    /// ipc test hook: at this tick every agent also sends malformed messages.
    #[arg(long, hide = true, default_value_t = 0)]
    pub inject_bad_at_tick: u64,
    /// Write the results JSON here.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Print only the one-line summary.
    #[arg(long, short)]
    pub quiet: bool,
}

const DEFAULT_FAULT_P: f64 = 0.33;

fn parse_unit(what: &str, s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{what} `{s}` is not a number"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{what} {v} is outside [0, 1]"))
    }
}

/// Parses `--faults`: `none`, `motor:SHARE[:P]` or `sensor:SHARE[:P]`.
pub fn parse_faults(s: &str) -> Result<FaultModel, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let usage = "expected none, motor:SHARE[:P] or sensor:SHARE[:P] with SHARE and P in [0, 1]";
    match parts.as_slice() {
        ["none"] => Ok(FaultModel::None),
        [kind @ ("motor" | "sensor"), share, rest @ ..] if rest.len() <= 1 => {
            let share = parse_unit("SHARE", share).map_err(|e| format!("{e}; {usage}"))?;
            let p = match rest {
                [p] => parse_unit("P", p).map_err(|e| format!("{e}; {usage}"))?,
                _ => DEFAULT_FAULT_P,
            };
            Ok(if *kind == "motor" {
                FaultModel::Motor { share, p }
            } else {
                FaultModel::Sensor { share, p }
            })
        }
        _ => Err(format!("`{s}`: {usage}")),
    }
}

/// Parses `--degrade-all PMIN:PMAX`.
pub fn parse_degrade_all(s: &str) -> Result<FaultModel, String> {
    let usage = "expected PMIN:PMAX with 0 <= PMIN <= PMAX <= 1, e.g. 0.01:0.15";
    let Some((lo, hi)) = s.split_once(':') else {
        return Err(format!("`{s}`: {usage}"));
    };
    let p_min = parse_unit("PMIN", lo).map_err(|e| format!("{e}; {usage}"))?;
    let p_max = parse_unit("PMAX", hi).map_err(|e| format!("{e}; {usage}"))?;
    if p_min > p_max {
        return Err(format!("PMIN {p_min} > PMAX {p_max}; {usage}"));
    }
    Ok(FaultModel::All { p_min, p_max })
}

/// A failure of a command, with the exit status it deserves.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit status 2.
    Input(String),
    /// A failure while running: exit status 1.
    Run(String),
    /// Stopped by Ctrl-C after writing partial results: exit status 130.
    Interrupted,
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        let flag = match e.field.as_str() {
            "trial.robots" => " (--robots)",
            "trial.duration_s" => " (--duration)",
            f if f.starts_with("degradation.faults") => " (--faults / --degrade-all)",
            _ => "",
        };
        CliError::Input(format!(
            "invalid value for `{}`{flag}: got {}; accepted: {}",
            e.field, e.got, e.accepted
        ))
    }
}

/// Builds the scenario of `swarm run`: defaults, then the config file, then the flags.
pub fn scenario_from_args(args: &RunArgs) -> Result<Scenario, CliError> {
    let mut scenario = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Input(format!("cannot read --config {}: {e}", path.display())))?;
            Scenario::from_toml_str(&text).map_err(|e| {
                let CliError::Input(msg) = CliError::from(e) else { unreachable!() };
                CliError::Input(format!("{}: {msg}", path.display()))
            })?
        }
        None => Scenario::default(),
    };
    if let Some(n) = args.robots {
        scenario.trial.robots = n;
    }
    if let Some(a) = args.algorithm {
        scenario.trial.algorithm = match a {
            AlgorithmArg::Gpf => Algorithm::Gpf,
            AlgorithmArg::Lpf => Algorithm::Lpf,
        };
    }
    if let Some(a) = args.arena {
        scenario.trial.arena = match a {
            ArenaArg::Open => ArenaKind::Open,
            ArenaArg::Constrained => ArenaKind::Constrained,
        };
    }
    if let Some(d) = args.duration {
        scenario.trial.duration_s = d;
    }
    if let Some(f) = args.faults {
        scenario.degradation.faults = f;
    }
    if let Some(f) = args.degrade_all {
        scenario.degradation.faults = f;
    }
    scenario.validate()?;
    Ok(scenario)
}

fn describe_faults(f: &FaultModel) -> String {
    match f {
        FaultModel::None => "none".into(),
        FaultModel::Motor { share, p } => {
            format!("motor, {:.0}% of the swarm, p = {p}", share * 100.0)
        }
        FaultModel::Sensor { share, p } => {
            format!("sensor, {:.0}% of the swarm, p = {p}", share * 100.0)
        }
        FaultModel::All { p_min, p_max } => format!("every coefficient, p ~ U[{p_min}, {p_max}]"),
    }
}

fn fmt_median(m: Option<f64>) -> String {
    m.map_or("-".into(), |m| format!("{m}"))
}

/// The summary `swarm run` prints.
pub fn summary(r: &TrialResults, wall_s: f64, quiet: bool) -> String {
    let s = &r.scenario;
    let mut out = String::new();
    let head = format!(
        "{:?} {:?} N={} seed={} {} s: total {} resources, median per robot {} (normal {}, faulty {}); {:.3} s wall, {:.0}x real time",
        s.trial.algorithm,
        s.trial.arena,
        s.trial.robots,
        r.seed,
        r.simulated_s,
        r.total_resources,
        r.median_resources_per_robot,
        fmt_median(r.median_resources_normal),
        fmt_median(r.median_resources_faulty),
        wall_s,
        r.simulated_s / wall_s.max(1e-9)
    );
    if quiet {
        return head + "\n";
    }
    out.push_str(&format!("faults: {}\n", describe_faults(&s.degradation.faults)));
    out.push_str(" slot  resources  afflicted   d_l   d_r   d_S   energy  stuck_s  longest_in_place_s\n");
    for robot in &r.robots {
        let c = robot.final_coefficients;
        out.push_str(&format!(
            " {:>4}  {:>9}  {:>9}  {:.2}  {:.2}  {:.2}  {:>7.3}  {:>7.1}  {:>18.1}\n",
            robot.slot,
            robot.resources,
            if robot.afflicted { "yes" } else { "no" },
            c.d_l,
            c.d_r,
            c.d_s,
            robot.energy_used,
            robot.seconds_stuck,
            robot.longest_in_place_s
        ));
    }
    let rej = &r.rejected_messages;
    let refused = rej.wrong_tick + rej.unknown_robot + rej.non_finite + rej.bad_code + rej.duplicate;
    if refused > 0 || rej.missing > 0 {
        out.push_str(&format!("refused commands: {refused}, missing commands: {}\n", rej.missing));
    }
    out.push_str(&head);
    out.push('\n');
    out
}

fn run(args: &RunArgs) -> Result<(), CliError> {
    let scenario = scenario_from_args(args)?;
    if !(args.max_speed.is_finite() && args.max_speed >= 0.0) {
        return Err(CliError::Input(format!(
            "invalid value for --max-speed: got {}; accepted: a number >= 0 (0: as fast as possible)",
            args.max_speed
        )));
    }
    if !(10..=3_600_000).contains(&args.agent_timeout_ms) {
        return Err(CliError::Input(format!(
            "invalid value for --agent-timeout-ms: got {}; accepted: an integer in [10, 3600000]",
            args.agent_timeout_ms
        )));
    }
    let transport = match args.transport {
        TransportArg::Inproc => Transport::Inproc,
        TransportArg::Ipc => Transport::Ipc(crate::ipc::IpcOptions {
            agent_timeout_ms: args.agent_timeout_ms,
            max_speed: args.max_speed,
            inject_bad_at_tick: args.inject_bad_at_tick,
            exe: None,
        }),
    };
    let started = Instant::now();
    let results = run_trial(&scenario, args.seed, transport).map_err(|e| match e {
        crate::trial::TrialError::World(e) => CliError::Input(e.to_string()),
        crate::trial::TrialError::Ipc(e) => CliError::Run(e.to_string()),
    })?;
    let wall = started.elapsed().as_secs_f64();
    print!("{}", summary(&results, wall, args.quiet));
    let interrupted = results.communication.as_ref().is_some_and(|c| c.interrupted);
    if let Some(c) = &results.communication {
        if !args.quiet || interrupted || !c.deaths.is_empty() {
            print!("{}", c.summary());
        }
    }
    if let Some(path) = &args.out {
        write_atomically(path, results.to_json().as_bytes())
            .map_err(|e| CliError::Run(format!("cannot write --out {}: {e}", path.display())))?;
        if !args.quiet {
            println!("results written to {}", path.display());
        }
    }
    if interrupted {
        return Err(CliError::Interrupted);
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a reader never sees
/// half a file.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

/// Runs the CLI on the process's arguments.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Run(args) => run(args),
        Command::Scenario => {
            print!("{DEFAULT_SCENARIO_TOML}");
            Ok(())
        }
        Command::BenchIpc(b) => crate::ipc::bench::run(&b.robots, b.duration, b.seed)
            .map(|_| ())
            .map_err(|e| CliError::Run(e.to_string())),
        Command::InternalWorld => return crate::ipc::world_main(),
        Command::InternalAgent { robot } => return crate::ipc::agent_main(*robot),
        Command::InternalPong { run_id } => {
            crate::ipc::bench::pong_main(run_id).map_err(|e| CliError::Run(e.to_string()))
        }
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(CliError::Run(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
        Err(CliError::Interrupted) => {
            eprintln!("interrupted: partial results");
            ExitCode::from(130)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_specs_parse() {
        assert_eq!(parse_faults("none"), Ok(FaultModel::None));
        assert_eq!(parse_faults("motor:0.4"), Ok(FaultModel::Motor { share: 0.4, p: 0.33 }));
        assert_eq!(parse_faults("sensor:0.2:0.5"), Ok(FaultModel::Sensor { share: 0.2, p: 0.5 }));
        assert!(parse_faults("motor:1.4").unwrap_err().contains("SHARE 1.4 is outside [0, 1]"));
        assert!(parse_faults("motor:0.2:-1").unwrap_err().contains("P -1 is outside"));
        assert!(parse_faults("wheel:0.2").is_err());
        assert!(parse_faults("motor:0.2:0.1:3").is_err());
        assert_eq!(parse_degrade_all("0.01:0.15"), Ok(FaultModel::All { p_min: 0.01, p_max: 0.15 }));
        assert!(parse_degrade_all("0.2:0.1").is_err());
        assert!(parse_degrade_all("0.2").is_err());
    }
}
