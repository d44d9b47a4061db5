//! `swarm run`: every flag overrides one field of the scenario.

use std::path::PathBuf;

use clap::ValueEnum;
use swarm_orchestrator::Transport;
use swarm_protocol::scenario::MAX_ROBOTS;
use swarm_protocol::scenario::{
    Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy, Suppression,
};
use swarm_protocol::Exchange;

use super::num::{int_in, max_speed};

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
    /// Scenario file (TOML, any subset of the keys `swarm scenario` prints). Every flag
    /// below overrides the file's value: --seed its trial.seed, --duration its
    /// trial.duration_s, --robots its trial.robots, and so on.
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Number of robots N, in [1, 10000]: at most 1000 over --transport ipc (a process per
    /// robot), at most 1024 under --exchange local [default: 10].
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = int_in(1u32, MAX_ROBOTS, "trial.robots"))]
    pub robots: Option<u32>,
    /// Foraging algorithm [default: gpf].
    #[arg(long, value_enum)]
    pub algorithm: Option<Algorithm>,
    /// Arena [default: open].
    #[arg(long, value_enum)]
    pub arena: Option<ArenaKind>,
    /// Seed of every random choice in the trial; overrides the --config file's
    /// trial.seed [default: the file's, else 1].
    #[arg(long, allow_hyphen_values = true, value_parser = int_in(0u64, u64::MAX, ""))]
    pub seed: Option<u64>,
    /// Simulated seconds; overrides the --config file's trial.duration_s [default: the
    /// file's, else 900].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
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
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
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
    #[arg(long = "range", value_name = "R_C", allow_hyphen_values = true)]
    pub range: Option<f64>,
    /// Scale the arena (and its nests and blocks) by this factor, in [0.1, 100]
    /// [default: 1, the paper's 10 m x 10 m].
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub arena_scale: Option<f64>,
    /// Sensing and odometry noise at a named level: none, or turtlebot3 (the README's
    /// hardware-based reference); other levels go in the `[noise]` section of --config.
    #[arg(long, value_enum, value_name = "LEVEL")]
    pub noise: Option<NoiseArg>,
    /// How the world and the agents talk [default: ipc for one trial (one process per
    /// robot); studies of many trials (reproduce, learn-y) run inproc; --record runs inproc,
    /// saying so: the recorder reads the world in this process; the results are the same].
    #[arg(long, value_enum)]
    pub transport: Option<Transport>,
    /// ipc: an agent silent for this many wall-clock milliseconds is treated as dead, in
    /// [10, 3600000].
    #[arg(long, value_name = "MS", default_value_t = 2000, allow_hyphen_values = true, value_parser = int_in(10u64, 3_600_000, ""))]
    pub agent_timeout_ms: u64,
    /// ipc: run at most this many times real time, in [0.01, 1000000] (0: as fast as
    /// possible).
    #[arg(long, value_name = "X", default_value_t = 0.0, allow_hyphen_values = true, value_parser = max_speed)]
    pub max_speed: f64,
    /// inproc: threads a swarm of 256 robots or more is sensed and stepped on, in [1, 256]
    /// [default: every core]; the results are the same on any number.
    #[arg(long, value_name = "K", allow_hyphen_values = true, value_parser = int_in(1usize, 256, ""))]
    pub threads: Option<usize>,
    /// ipc: split the run over K shared-memory domains, in [1, 16], each bridged to the
    /// world's by a gateway over Zenoh (loopback TCP on one machine, docs/DISTRIBUTED.md);
    /// robot i goes to domain i mod K unless --domain-of says otherwise. 1: one domain, no
    /// gateway, no Zenoh.
    #[arg(long, value_name = "K", default_value_t = 1, allow_hyphen_values = true, value_parser = int_in(1u32, 16, ""))]
    pub domains: u32,
    /// ipc: the robots of each domain, as ranges in robot order from 0, e.g. `0-11,12-19`
    /// (domain 0, the world's, first); sets the number of domains.
    #[arg(long, value_name = "RANGES", value_parser = parse_ranges, allow_hyphen_values = true)]
    // spelled `std::vec::Vec`: one value holding every range (a bare `Vec` makes clap
    // expect one value per range)
    pub domain_of: Option<std::vec::Vec<(u32, u32)>>,
    /// ipc with --domains: the domains whose gateway and agents run on other hosts,
    /// started there by hand with `swarm gateway --connect ENDPOINT --domain D`
    /// (comma-separated, each in [1, K-1]); needs --listen.
    #[arg(long, value_name = "LIST", value_delimiter = ',', allow_hyphen_values = true, value_parser = int_in(1u32, 15, ""))]
    pub remote_domains: Vec<u32>,
    /// ipc with --domains: the Zenoh endpoint the world's gateway listens on, e.g.
    /// `tcp/0.0.0.0:7447` [default: a free port on 127.0.0.1, every domain here].
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
    /// ipc test hook: at this tick every agent also sends malformed messages.
    #[arg(long, hide = true, default_value_t = 0, allow_hyphen_values = true, value_parser = int_in(0u64, u64::MAX, ""))]
    pub inject_bad_at_tick: u64,
    /// Write the results JSON here (`-`: standard output, the summary goes to stderr).
    #[arg(long, value_name = "FILE.json", value_parser = super::out::out_path)]
    pub out: Option<PathBuf>,
    /// Write one CSV row per robot here (`-`: standard output): its final coefficients,
    /// resources, energy, time stuck and failures.
    #[arg(long, value_name = "FILE.csv", value_parser = super::out::out_path)]
    pub csv: Option<PathBuf>,
    /// Record every tick to this MCAP file (see `swarm render`, `swarm replay`, `swarm
    /// export`; not `-`: the file is written as the run goes).
    #[arg(long, value_name = "FILE.mcap", value_parser = super::out::out_path)]
    pub record: Option<PathBuf>,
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

/// Parses `--domain-of`: comma-separated ranges `A-B` (or a single robot `A`).
pub fn parse_ranges(s: &str) -> Result<Vec<(u32, u32)>, String> {
    let usage = "expected ranges of robots like 0-11,12-19, each starting where the last ended";
    s.split(',')
        .map(|part| {
            let (a, b) = part.split_once('-').unwrap_or((part, part));
            match (a.trim().parse::<u32>(), b.trim().parse::<u32>()) {
                (Ok(a), Ok(b)) if a <= b => Ok((a, b)),
                _ => Err(format!("`{part}` in `{s}`: {usage}")),
            }
        })
        .collect()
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
