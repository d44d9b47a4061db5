//! The `swarm` command line.
//!
//! Exit status: 0 on success, 2 for bad input (a flag or config value out of range,
//! a malformed file), 1 for anything that failed while running.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use swarm_agent::detector::learned::LearnedY;
use swarm_protocol::scenario::{
    Algorithm, ArenaKind, DetectorKind, FaultModel, NoiseConfig, ResolutionPolicy, Suppression,
    DEFAULT_SCENARIO_TOML,
};
use swarm_protocol::{ConfigError, Exchange, Scenario};

use swarm_orchestrator::results::TrialResults;
use swarm_orchestrator::{run_trial, RunOptions, RunReport, Simulation, Transport};
use swarm_viz::record::{Recorder, Recording};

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

/// `swarm scale` arguments.
#[derive(Debug, clap::Args)]
pub struct ScaleArgs {
    /// Swarm sizes of the grid, comma-separated (each in [1, 1000]).
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 50, 100, 200])]
    pub robots: Vec<u32>,
    /// Transports of the grid, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Transport::Ipc, Transport::Inproc])]
    pub transport: Vec<Transport>,
    /// Window-exchange policies, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Exchange::Global, Exchange::Local])]
    pub exchange: Vec<Exchange>,
    /// Radio ranges R_c of the local policy, metres, comma-separated (each in (0, 100000]).
    #[arg(long = "range", value_name = "R_C", value_delimiter = ',', default_values_t = [5.0], allow_negative_numbers = true)]
    pub ranges: Vec<f64>,
    /// Seeds 1..=S per grid point.
    #[arg(long, value_name = "S", default_value_t = 3)]
    pub seeds: u64,
    /// Simulated seconds per grid trial.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Keep this many robots per paper-sized (10 m x 10 m) arena: the arena of N robots is
    /// scaled by sqrt(N / D) (arena.scale). 0: the paper's arena at every size.
    #[arg(long, value_name = "D", default_value_t = 10)]
    pub density_robots: u32,
    /// Swarm sizes of the trade-off study (degrading swarms, AAPD, T_P), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [10u32, 20, 50])]
    pub trade_off_robots: Vec<u32>,
    /// Seeds 1..=S of the trade-off study.
    #[arg(long, value_name = "S", default_value_t = 6)]
    pub trade_off_seeds: u64,
    /// Simulated seconds per trade-off trial.
    #[arg(long, value_name = "SECONDS", default_value_t = 900.0, allow_negative_numbers = true)]
    pub trade_off_duration: f64,
    /// AAPD suppression variants of the trade-off study, comma-separated: sum (the
    /// paper's), swarm, heard.
    #[arg(long, value_enum, value_name = "VARIANTS", value_delimiter = ',', default_values_t = [Suppression::Sum, Suppression::Heard])]
    pub trade_off_suppression: Vec<Suppression>,
    /// Skip the trade-off study.
    #[arg(long)]
    pub no_trade_off: bool,
    /// Output folder (reused: finished runs are skipped).
    #[arg(long, value_name = "DIR", default_value = "scale")]
    pub out: PathBuf,
    /// Where to write COMMUNICATION.md [default: <out>/COMMUNICATION.md].
    #[arg(long, value_name = "FILE")]
    pub doc: Option<PathBuf>,
    /// Wall milliseconds after which a silent agent of an ipc run counts as dead.
    #[arg(long, value_name = "MS", default_value_t = 10_000)]
    pub agent_timeout_ms: u64,
    /// No progress lines.
    #[arg(long)]
    pub no_progress: bool,
}

/// `swarm reproduce` experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExperimentArg {
    /// Table Bases: unchecked motor and sensor faults.
    #[value(name = "table-bases")]
    TableBases,
    /// Fig PFDDRAnalysis: the ideal detector over d0 = 0.1 ... 0.9 with T_P* and T_R*.
    #[value(name = "d0-sweep")]
    D0Sweep,
    /// Fig AAPD_Dets: delta at AAPD's detections.
    #[value(name = "aapd-deltas")]
    AapdDeltas,
    /// Fig AAPDAnalysis, Table AAPD: AAPD with T_P and T_R against the best T_R*.
    #[value(name = "aapd-compare")]
    AapdCompare,
    /// Beyond the paper: AAPD's deltas and false detections at N = 5, 10, 20, 50 for each
    /// suppression variant (sum, swarm, heard), global and local exchange.
    #[value(name = "aapd-sizes")]
    AapdSizes,
    /// All five.
    All,
}

/// `swarm reproduce` arguments.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Which experiment(s).
    #[arg(value_enum, default_value = "all")]
    pub what: Vec<ExperimentArg>,
    /// Replicates per scenario: seeds 1..=R [default: 10, the paper's; 2 with --quick].
    #[arg(long, value_name = "R")]
    pub replicates: Option<u64>,
    /// Trials run at once [default: every core].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// A first look: 2 replicates.
    #[arg(long)]
    pub quick: bool,
    /// Simulated seconds per trial [default: 900, the paper's].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Output folder (reused: finished trials are skipped).
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    pub out: PathBuf,
    /// Run only the K-th of N disjoint slices; combine the folders with `swarm merge`.
    #[arg(long, value_name = "K/N", value_parser = swarm_studies::campaign::shard::parse_shard)]
    pub shard: Option<swarm_studies::campaign::shard::Shard>,
    /// How the world and the agents talk.
    #[arg(long, value_enum, default_value_t = Transport::Inproc)]
    pub transport: Transport,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

/// `swarm merge` arguments.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Campaign folders to combine.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write the combined campaign.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// `swarm render` arguments.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The recording.
    #[arg(value_name = "FILE.mcap")]
    pub recording: PathBuf,
    /// Simulated time of the frame, s (the nearest recorded tick; clamped to the run).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0, allow_negative_numbers = true)]
    pub at: f64,
    /// The image: `.png` or `.svg`.
    #[arg(long, value_name = "FRAME.png|FRAME.svg")]
    pub out: PathBuf,
    /// Draw every robot's sensing range.
    #[arg(long)]
    pub ranges: bool,
    /// Draw the last SECONDS of every robot's path.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "20")]
    pub trails: Option<f64>,
}

/// `swarm replay` arguments.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording.
    #[arg(value_name = "FILE.mcap")]
    pub recording: PathBuf,
    /// The HTML page to write.
    #[arg(long, value_name = "OUT.html")]
    pub html: PathBuf,
}

/// `swarm learn-y` arguments.
#[derive(Debug, clap::Args)]
pub struct LearnArgs {
    /// Base scenario (its detector timing, add rule, arena and swarm size are used).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Learning seeds: A..=B, A-B or a comma list. Keep them apart from evaluation seeds.
    #[arg(long, default_value = "1001..=1010", value_parser = parse_seeds)]
    pub seeds: SeedList,
    /// Label a motor signature faulty when --motor-above < min(d_l, d_r) < this.
    #[arg(long, default_value_t = 0.7)]
    pub motor_below: f64,
    /// Lower end of the motor label band.
    #[arg(long, default_value_t = 0.0)]
    pub motor_above: f64,
    /// Label a sensor signature faulty when --sensor-above < d_S < this.
    #[arg(long, default_value_t = 0.25)]
    pub sensor_below: f64,
    /// Lower end of the sensor label band.
    #[arg(long, default_value_t = 0.0)]
    pub sensor_above: f64,
    /// A motor signature counts as healthy (for negative selection) when min(d_l, d_r) is
    /// at or above this.
    #[arg(long, default_value_t = 0.8)]
    pub motor_healthy_above: f64,
    /// A sensor signature counts as healthy (for negative selection) when d_S is at or
    /// above this.
    #[arg(long, default_value_t = 0.4)]
    pub sensor_healthy_above: f64,
    /// Drop a faulty candidate that matches a healthy signature with m >= this share of s.
    #[arg(long, default_value_t = 0.15)]
    pub self_tolerance: f64,
    /// Keep at most this many motor signatures (the paper: 101).
    #[arg(long, default_value_t = 101)]
    pub max_motor: usize,
    /// Keep at most this many sensor signatures (the paper: 93).
    #[arg(long, default_value_t = 93)]
    pub max_sensor: usize,
    /// Where to write the learned repertoires (JSON, format swarm-learned-y/1). The
    /// built-in file is agent/data/learned-y.json, made with the defaults.
    #[arg(long, value_name = "FILE.json", default_value = "learned-y.json")]
    pub out: PathBuf,
}

/// A list of seeds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SeedList(pub Vec<u64>);

/// Parses `A..=B`, `A-B` or `A,B,C`.
pub fn parse_seeds(s: &str) -> Result<SeedList, String> {
    let num =
        |t: &str| t.trim().parse::<u64>().map_err(|_| format!("`{t}` is not a seed (an unsigned integer)"));
    let range = s.split_once("..=").or_else(|| s.split_once('-'));
    let seeds = match range {
        Some((a, b)) => {
            let (a, b) = (num(a)?, num(b)?);
            if a > b {
                return Err(format!("empty seed range {s}"));
            }
            (a..=b).collect()
        }
        None => s.split(',').map(num).collect::<Result<Vec<_>, _>>()?,
    };
    Ok(SeedList(seeds))
}

/// `--noise` levels of `swarm run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseArg {
    /// Exact readings.
    None,
    /// The TurtleBot3 Burger reference level (`NoiseConfig::TURTLEBOT3`).
    Turtlebot3,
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
    pub algorithm: Option<Algorithm>,
    /// Arena [default: open].
    #[arg(long, value_enum)]
    pub arena: Option<ArenaKind>,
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
    /// Fault detector [default: none].
    #[arg(long, value_enum)]
    pub detector: Option<DetectorKind>,
    /// Threshold of the ideal detector: a fault when any coefficient drops below it.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub d0: Option<f64>,
    /// What happens to a robot detected as faulty [default: none].
    #[arg(long, value_enum)]
    pub resolution: Option<ResolutionPolicy>,
    /// AAPD's suppression term: sum (the paper's k1 sum_j m(p_i, W_j)), swarm (k1 scaled
    /// by (N_ref - 1) / (N - 1)) or heard (by (N_ref - 1) / the windows received)
    /// [default: sum].
    #[arg(long, value_enum, value_name = "VARIANT")]
    pub suppression: Option<Suppression>,
    /// Whose beacons and windows reach a robot [default: global, the paper's].
    #[arg(long, value_enum)]
    pub exchange: Option<Exchange>,
    /// The radio range R_c of --exchange local, metres [default: 5], in (0, 100000].
    #[arg(long = "range", value_name = "R_C", allow_negative_numbers = true)]
    pub range: Option<f64>,
    /// Scale the arena (and its nests and blocks) by this factor, in [0.1, 100]
    /// [default: 1, the paper's 10 m x 10 m].
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub arena_scale: Option<f64>,
    /// Sensing and odometry noise at a named level: none, or turtlebot3 (the README's
    /// hardware-based reference); other levels go in the `[noise]` section of --config.
    #[arg(long, value_enum, value_name = "LEVEL")]
    pub noise: Option<NoiseArg>,
    /// How the world and the agents talk [default: ipc; inproc with --record].
    #[arg(long, value_enum)]
    pub transport: Option<Transport>,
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
    /// Record every tick to this MCAP file (see `swarm render`, `swarm replay`).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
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
            "detector.d0" => " (--d0)",
            "communication.range_m" => " (--range)",
            "arena.scale" => " (--arena-scale)",
            f if f.starts_with("degradation.faults") => " (--faults / --degrade-all)",
            _ => "",
        };
        CliError::Input(format!(
            "invalid value for `{}`{flag}: got {}; accepted: {}",
            e.field, e.got, e.accepted
        ))
    }
}

/// The scenario of a `--config` file (the defaults where it is silent), or the defaults.
pub fn load_config(path: Option<&std::path::Path>) -> Result<Scenario, CliError> {
    let Some(path) = path else { return Ok(Scenario::default()) };
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("cannot read --config {}: {e}", path.display())))?;
    Scenario::from_toml_str(&text).map_err(|e| {
        let CliError::Input(msg) = CliError::from(e) else { unreachable!("a config error is bad input") };
        CliError::Input(format!("{}: {msg}", path.display()))
    })
}

/// Builds the scenario of `swarm run`: defaults, then the config file, then the flags.
pub fn scenario_from_args(args: &RunArgs) -> Result<Scenario, CliError> {
    let mut scenario = load_config(args.config.as_deref())?;
    if let Some(n) = args.robots {
        scenario.trial.robots = n;
    }
    if let Some(a) = args.algorithm {
        scenario.trial.algorithm = a;
    }
    if let Some(a) = args.arena {
        scenario.trial.arena = a;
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
    if let Some(d) = args.detector {
        scenario.detector.kind = d;
    }
    if let Some(d0) = args.d0 {
        scenario.detector.d0 = d0;
    }
    if let Some(r) = args.resolution {
        scenario.resolution.policy = r;
    }
    if let Some(v) = args.suppression {
        scenario.detector.suppression = v;
    }
    if let Some(e) = args.exchange {
        scenario.communication.exchange = e;
    }
    if let Some(r) = args.range {
        scenario.communication.range_m = r;
    }
    if let Some(k) = args.arena_scale {
        scenario.arena.scale = k;
    }
    if let Some(level) = args.noise {
        scenario.noise = match level {
            NoiseArg::None => NoiseConfig::NONE,
            NoiseArg::Turtlebot3 => NoiseConfig::TURTLEBOT3,
        };
    }
    scenario.validate()?;
    check_learned_y(&scenario)?;
    Ok(scenario)
}

/// The AAPD detector needs its learned repertoires: fail early, with the path, if they
/// cannot be loaded.
pub fn check_learned_y(scenario: &Scenario) -> Result<(), CliError> {
    if scenario.detector.kind == DetectorKind::Aapd {
        LearnedY::resolve(&scenario.detector.learned_y).map_err(|e| {
            CliError::Input(format!("invalid value for `detector.learned_y`: {e}; accepted: \"builtin\" or the path of a file made by `swarm learn-y`"))
        })?;
    }
    Ok(())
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
    let res = &r.resolution;
    if s.detector.kind != DetectorKind::None || res.detections > 0 {
        out.push_str(&format!(
            "detector {:?}, resolution {:?}: {} detections ({} false), {} repairs, {} strandings, {} shutdowns, {} removals, {} replacements\n",
            s.detector.kind, s.resolution.policy, res.detections, res.false_detections, res.repairs, res.strandings, res.shutdowns, res.removals, res.replacements
        ));
        let deltas = |kind: &str| -> Vec<f64> {
            r.detections.iter().filter(|d| d.kind == kind).map(|d| d.delta).collect()
        };
        for kind in ["motor", "sensor"] {
            let mut d = deltas(kind);
            if !d.is_empty() {
                d.sort_by(f64::total_cmp);
                out.push_str(&format!(
                    "  {kind} detections: {}, median delta {:.2}\n",
                    d.len(),
                    d[d.len() / 2]
                ));
            }
        }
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
    // A recording reads the world every tick, which lives in this process only in-process.
    let transport = match (args.transport, &args.record) {
        (Some(Transport::Ipc), Some(_)) => return Err(CliError::Input(
            "--record needs --transport inproc: the recorder reads the world every tick, in this process \
                 (the results are the same as over ipc)"
                .into(),
        )),
        (Some(t), _) => t,
        (None, Some(_)) => Transport::Inproc,
        (None, None) => Transport::Ipc,
    };
    let options = RunOptions {
        transport,
        ipc: swarm_orchestrator::ipc::IpcOptions {
            agent_timeout_ms: args.agent_timeout_ms,
            max_speed: args.max_speed,
            inject_bad_at_tick: args.inject_bad_at_tick,
            exe: None,
        },
    };
    let started = Instant::now();
    let report = match &args.record {
        None => run_trial(&scenario, args.seed, &options),
        Some(path) => {
            let mut recorder = Recorder::create(path, &scenario, args.seed).map_err(CliError::Run)?;
            let results = Simulation::new(&scenario, args.seed).map(|mut sim| {
                while !sim.is_done() {
                    sim.step();
                    recorder.on_tick(sim.world());
                }
                sim.finish()
            });
            recorder.finish().map_err(|e| CliError::Run(format!("--record {}: {e}", path.display())))?;
            results.map(RunReport::of).map_err(swarm_orchestrator::TrialError::World)
        }
    }
    .map_err(|e| match e {
        swarm_orchestrator::trial::TrialError::World(e) => CliError::Input(e.to_string()),
        swarm_orchestrator::trial::TrialError::Ipc(e) => CliError::Run(e.to_string()),
    })?;
    let wall = started.elapsed().as_secs_f64();
    print!("{}", summary(&report.results, wall, args.quiet));
    let interrupted = report.communication.as_ref().is_some_and(|c| c.interrupted);
    if let Some(c) = &report.communication {
        if !args.quiet || interrupted || !c.deaths.is_empty() {
            print!("{}", c.summary());
        }
    }
    if let Some(path) = &args.out {
        write_atomically(path, report.to_json().as_bytes())
            .map_err(|e| CliError::Run(format!("cannot write --out {}: {e}", path.display())))?;
        if !args.quiet {
            println!("results written to {}", path.display());
        }
    }
    if let (Some(path), false) = (&args.record, args.quiet) {
        println!("recording written to {}", path.display());
    }
    if interrupted {
        return Err(CliError::Interrupted);
    }
    Ok(())
}

fn load_recording(path: &std::path::Path) -> Result<Recording, CliError> {
    swarm_viz::record::read(path).map_err(|e| CliError::Input(format!("invalid recording: {e}")))
}

fn render(args: &RenderArgs) -> Result<(), CliError> {
    if !args.at.is_finite() || args.at < 0.0 {
        return Err(CliError::Input(format!(
            "invalid value for `--at`: got {}; accepted: seconds >= 0",
            args.at
        )));
    }
    if let Some(t) = args.trails {
        if !(t.is_finite() && t >= 0.0) {
            return Err(CliError::Input(format!(
                "invalid value for `--trails`: got {t}; accepted: seconds >= 0"
            )));
        }
    }
    let format = swarm_viz::render::ImageFormat::from_path(&args.out).ok_or_else(|| {
        CliError::Input(format!(
            "invalid value for `--out`: got {}; accepted: a file name ending in .png or .svg",
            args.out.display()
        ))
    })?;
    let recording = load_recording(&args.recording)?;
    let options =
        swarm_viz::render::RenderOptions { ranges: args.ranges, trails_s: args.trails.unwrap_or(0.0) };
    swarm_viz::render::render_file(&recording, args.at, &options, format, &args.out)
        .map_err(CliError::Run)?;
    println!("frame at {:.2} s written to {}", recording.frame_at(args.at).t, args.out.display());
    Ok(())
}

fn replay(args: &ReplayArgs) -> Result<(), CliError> {
    let recording = load_recording(&args.recording)?;
    let html = swarm_viz::replay::html(&recording);
    write_atomically(&args.html, html.as_bytes())
        .map_err(|e| CliError::Run(format!("cannot write --html {}: {e}", args.html.display())))?;
    println!(
        "replay of {:.1} s ({} frames) written to {}",
        recording.duration_s(),
        recording.frames.len(),
        args.html.display()
    );
    Ok(())
}

fn learn_y(args: &LearnArgs) -> Result<(), CliError> {
    let scenario = load_config(args.config.as_deref())?;
    for (flag, v) in [
        ("--motor-below", args.motor_below),
        ("--sensor-below", args.sensor_below),
        ("--motor-healthy-above", args.motor_healthy_above),
        ("--sensor-healthy-above", args.sensor_healthy_above),
        ("--self-tolerance", args.self_tolerance),
    ] {
        if !(v > 0.0 && v <= 1.0) {
            return Err(CliError::Input(format!(
                "invalid value for `{flag}`: got {v}; accepted: a number in (0, 1]"
            )));
        }
    }
    for (flag, above, below) in [
        ("--motor-above", args.motor_above, args.motor_below),
        ("--sensor-above", args.sensor_above, args.sensor_below),
    ] {
        if !(above >= 0.0 && above < below) {
            return Err(CliError::Input(format!(
                "invalid value for `{flag}`: got {above}; accepted: a number in [0, {below}) (below the band's upper end)"
            )));
        }
    }
    let spec = swarm_studies::learn::LearnSpec {
        scenario,
        seeds: args.seeds.0.clone(),
        motor_above: args.motor_above,
        motor_below: args.motor_below,
        sensor_above: args.sensor_above,
        sensor_below: args.sensor_below,
        max_motor: args.max_motor,
        max_sensor: args.max_sensor,
        motor_healthy_above: args.motor_healthy_above,
        sensor_healthy_above: args.sensor_healthy_above,
        self_tolerance: args.self_tolerance,
    };
    let started = Instant::now();
    let y = swarm_studies::learn::learn(&spec, |done, all| eprint!("\rlearning: {done}/{all} runs"))
        .map_err(CliError::Run)?;
    eprintln!();
    let text = serde_json::to_string_pretty(&y).expect("serialises") + "\n";
    write_atomically(&args.out, text.as_bytes())
        .map_err(|e| CliError::Run(format!("cannot write --out {}: {e}", args.out.display())))?;
    println!(
        "learned {} motor and {} sensor signatures from {} seeds in {:.1} s; written to {}",
        y.motor.len(),
        y.sensor.len(),
        spec.seeds.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

impl From<swarm_studies::campaign::CampaignError> for CliError {
    fn from(e: swarm_studies::campaign::CampaignError) -> Self {
        match e {
            swarm_studies::campaign::CampaignError::Input(m) => CliError::Input(m),
            swarm_studies::campaign::CampaignError::Run(m) => CliError::Run(m),
        }
    }
}

fn scale_study(args: &ScaleArgs) -> Result<swarm_studies::scale::ScaleStudy, CliError> {
    use swarm_studies::scale::policy::{Policy, PolicyStudy};
    let bad = |flag: &str, accepted: &str, got: String| {
        CliError::Input(format!("invalid value for `{flag}`: got {got}; accepted: {accepted}"))
    };
    for (flag, list) in [("--robots", &args.robots), ("--trade-off-robots", &args.trade_off_robots)] {
        if list.is_empty() && flag == "--robots" {
            return Err(bad(flag, "at least one swarm size", "none".into()));
        }
        if let Some(n) = list.iter().find(|n| !(1..=1000).contains(*n)) {
            return Err(bad(flag, "swarm sizes in [1, 1000]", n.to_string()));
        }
    }
    if let Some(r) = args.ranges.iter().find(|r| !(r.is_finite() && **r > 0.0 && **r <= 100_000.0)) {
        return Err(bad("--range", "radio ranges in (0, 100000] metres", r.to_string()));
    }
    for (flag, v) in [("--duration", args.duration), ("--trade-off-duration", args.trade_off_duration)] {
        if !(v.is_finite() && v > 0.0 && v <= 86_400.0) {
            return Err(bad(flag, "simulated seconds in (0, 86400]", v.to_string()));
        }
    }
    for (flag, v) in [("--seeds", args.seeds), ("--trade-off-seeds", args.trade_off_seeds)] {
        if v == 0 {
            return Err(bad(flag, "at least 1 seed", "0".into()));
        }
    }
    if args.transport.is_empty() || args.exchange.is_empty() {
        return Err(bad("--transport / --exchange", "at least one value each", "none".into()));
    }
    let mut policies = Vec::new();
    for e in &args.exchange {
        match e {
            Exchange::Global => policies.push(Policy { exchange: Exchange::Global, range_m: 0.0 }),
            Exchange::Local => {
                policies.extend(args.ranges.iter().map(|&r| Policy { exchange: Exchange::Local, range_m: r }))
            }
        }
    }
    let mut seen = std::collections::HashSet::new();
    policies.retain(|p| seen.insert(p.label()));
    let density = (args.density_robots > 0).then_some(args.density_robots);
    let trade_off = (!args.no_trade_off && !args.trade_off_robots.is_empty()).then(|| PolicyStudy {
        policies: policies.clone(),
        suppressions: args.trade_off_suppression.clone(),
        robots: args.trade_off_robots.clone(),
        seeds: args.trade_off_seeds,
        duration_s: args.trade_off_duration,
        density_robots: density,
    });
    // as typed, but with paths under the working directory relative to it (a committed
    // report must not name this machine's folders)
    let cwd = std::env::current_dir().ok().map(|d| format!("{}/", d.display()));
    let command = std::env::args()
        .enumerate()
        .map(|(i, a)| match (i, &cwd) {
            (0, _) => "swarm".to_string(),
            (_, Some(c)) => a.strip_prefix(c.as_str()).map_or(a.clone(), str::to_string),
            _ => a,
        })
        .collect::<Vec<_>>()
        .join(" ");
    Ok(swarm_studies::scale::ScaleStudy {
        robots: args.robots.clone(),
        transports: args.transport.clone(),
        policies,
        seeds: args.seeds,
        duration_s: args.duration,
        density_robots: density,
        trade_off,
        out: args.out.clone(),
        doc: args.doc.clone().unwrap_or_else(|| args.out.join("COMMUNICATION.md")),
        command,
        agent_timeout_ms: args.agent_timeout_ms,
        progress: !args.no_progress,
    })
}

fn scale(args: &ScaleArgs) -> Result<(), CliError> {
    let study = scale_study(args)?;
    // every scenario of the grid must be valid before the first trial runs
    for &n in &study.robots {
        for p in &study.policies {
            let s = swarm_studies::scale::grid_scenario(&study, n, p);
            s.validate().map_err(|e| CliError::Input(format!("N = {n}: {e}")))?;
            swarm_world::World::new(&s, 1).map_err(|e| CliError::Input(format!("N = {n}: {e}")))?;
        }
    }
    let o = swarm_studies::scale::run(&study).map_err(CliError::Run)?;
    let exact = o.points.iter().filter(|p| p.model_exact).count();
    println!(
        "{} grid points ({exact} with the model's counts exact), {} trade-off cells",
        o.points.len(),
        o.trade_off.len()
    );
    for f in &o.written {
        println!("wrote {}", f.display());
    }
    if o.interrupted {
        eprintln!("the outputs hold the runs that finished; run the same command again to go on");
        return Err(CliError::Interrupted);
    }
    if o.failures.is_empty() {
        Ok(())
    } else {
        Err(CliError::Run(format!("{} runs failed: {}", o.failures.len(), o.failures.join("; "))))
    }
}

fn reproduce(args: &ReproduceArgs) -> Result<(), CliError> {
    use swarm_studies::campaign::experiments::Experiment;
    let replicates = args.replicates.unwrap_or(if args.quick { 2 } else { 10 });
    if !(1..=1000).contains(&replicates) {
        return Err(CliError::Input(format!(
            "invalid value for `--replicates`: got {replicates}; accepted: an integer in [1, 1000] (seeds above 1000 are for learning)"
        )));
    }
    let jobs = args.jobs.unwrap_or_else(swarm_studies::campaign::runner::default_jobs);
    if jobs == 0 {
        return Err(CliError::Input("invalid value for `--jobs`: got 0; accepted: an integer >= 1".into()));
    }
    let mut experiments = Vec::new();
    for w in &args.what {
        match w {
            ExperimentArg::TableBases => experiments.push(Experiment::TableBases),
            ExperimentArg::D0Sweep => experiments.push(Experiment::D0Sweep),
            ExperimentArg::AapdDeltas => experiments.push(Experiment::AapdDeltas),
            ExperimentArg::AapdCompare => experiments.push(Experiment::AapdCompare),
            ExperimentArg::AapdSizes => experiments.push(Experiment::AapdSizes),
            ExperimentArg::All => experiments.extend(Experiment::ALL),
        }
    }
    let campaign = swarm_studies::campaign::Campaign {
        experiments,
        replicates,
        duration_s: args.duration.unwrap_or(Scenario::default().trial.duration_s),
        jobs,
        out: args.out.clone(),
        shard: args.shard,
        run: RunOptions { transport: args.transport, ..RunOptions::default() },
        progress: !args.no_progress,
    };
    let outcome = swarm_studies::campaign::reproduce(&campaign)?;
    let run = &outcome.run;
    println!(
        "{} trials run, {} already on record, {} failed, in {:.1} s ({:.1} trials/s) on {jobs} threads",
        run.ran,
        run.skipped,
        run.failures.len(),
        run.wall_s,
        run.ran as f64 / run.wall_s.max(1e-9)
    );
    if outcome.outputs {
        println!("report: {}", args.out.join("REPORT.md").display());
    } else {
        println!(
            "shard written to {}; combine the shards with `swarm merge DIR... --out DIR`",
            args.out.display()
        );
    }
    if !run.failures.is_empty() {
        let list: Vec<String> =
            run.failures.iter().map(|f| format!("{} seed {}: {}", f.key, f.seed, f.error)).collect();
        return Err(CliError::Run(format!(
            "{} trials failed (rerun with the same --out to retry them):\n  {}",
            list.len(),
            list.join("\n  ")
        )));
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
        Command::LearnY(args) => learn_y(args),
        Command::BenchIpc(b) => swarm_orchestrator::ipc::bench::run(&b.robots, b.duration, b.seed)
            .map(|_| ())
            .map_err(|e| CliError::Run(e.to_string())),
        Command::InternalWorld => return swarm_orchestrator::ipc::world_main(),
        Command::InternalAgent { robot } => return swarm_orchestrator::ipc::agent_main(*robot),
        Command::InternalPong { run_id } => {
            swarm_orchestrator::ipc::bench::pong_main(run_id).map_err(|e| CliError::Run(e.to_string()))
        }
        Command::Reproduce(args) => reproduce(args),
        Command::Scale(args) => scale(args),
        Command::Merge(args) => {
            swarm_studies::campaign::merge(&args.dirs, &args.out).map_err(CliError::from).map(|()| {
                println!(
                    "merged {} folders into {}; report: {}",
                    args.dirs.len(),
                    args.out.display(),
                    args.out.join("REPORT.md").display()
                );
            })
        }
        Command::Render(args) => render(args),
        Command::Replay(args) => replay(args),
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
