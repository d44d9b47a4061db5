//! `swarm learn-y`.

use std::path::PathBuf;

use swarm_agent::detector::learned::MAX_SIGNATURES;

use super::num::int_in;

/// The most learning seeds (each is two labelled trials): enough for any study, and a
/// bound on what a typo such as `1..=18446744073709551615` would allocate.
pub const MAX_SEEDS: u64 = 10_000;

/// `swarm learn-y` arguments.
#[derive(Debug, clap::Args)]
pub struct LearnArgs {
    /// Base scenario (its detector timing, add rule, arena and swarm size are used).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Learning seeds: A..=B (or A-B, or a comma list). Keep them apart from evaluation
    /// seeds (1..=1000).
    #[arg(long, default_value = "1001..=1010", value_parser = parse_seeds, allow_hyphen_values = true)]
    pub seeds: SeedList,
    /// Label a motor signature faulty when --motor-above < min(d_l, d_r) < this.
    #[arg(long, default_value_t = 0.7, allow_hyphen_values = true)]
    pub motor_below: f64,
    /// Lower end of the motor label band.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub motor_above: f64,
    /// Label a sensor signature faulty when --sensor-above < d_S < this.
    #[arg(long, default_value_t = 0.25, allow_hyphen_values = true)]
    pub sensor_below: f64,
    /// Lower end of the sensor label band.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub sensor_above: f64,
    /// A motor signature counts as healthy (for negative selection) when min(d_l, d_r) is
    /// at or above this.
    #[arg(long, default_value_t = 0.8, allow_hyphen_values = true)]
    pub motor_healthy_above: f64,
    /// A sensor signature counts as healthy (for negative selection) when d_S is at or
    /// above this.
    #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
    pub sensor_healthy_above: f64,
    /// Drop a faulty candidate that matches a healthy signature with m >= this share of s.
    #[arg(long, default_value_t = 0.15, allow_hyphen_values = true)]
    pub self_tolerance: f64,
    /// Keep at most this many motor signatures (the paper: 101), in [1, 1000].
    #[arg(long, default_value_t = 101, allow_hyphen_values = true, value_parser = int_in(1usize, MAX_SIGNATURES, ""))]
    pub max_motor: usize,
    /// Keep at most this many sensor signatures (the paper: 93), in [1, 1000].
    #[arg(long, default_value_t = 93, allow_hyphen_values = true, value_parser = int_in(1usize, MAX_SIGNATURES, ""))]
    pub max_sensor: usize,
    /// Where to write the learned repertoires (JSON, format swarm-learned-y/1). The
    /// built-in file is agent/data/learned-y.json, made with the defaults.
    #[arg(long, value_name = "FILE.json", default_value = "learned-y.json")]
    pub out: PathBuf,
}

/// A list of seeds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SeedList(pub Vec<u64>);

/// Parses `A..=B`, `A-B` or `A,B,C`: at most [`MAX_SEEDS`] seeds, each once.
pub fn parse_seeds(s: &str) -> Result<SeedList, String> {
    let num = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("`{t}` is not a seed; accepted: unsigned integers, as A..=B, A-B or A,B,C"))
    };
    let range = s.split_once("..=").or_else(|| s.split_once('-'));
    let seeds = match range {
        Some((a, b)) => {
            let (a, b) = (num(a)?, num(b)?);
            if a > b {
                return Err(format!("empty seed range {s}"));
            }
            if b - a >= MAX_SEEDS {
                return Err(format!("{s} is {} seeds; accepted: at most {MAX_SEEDS}", u128::from(b - a) + 1));
            }
            (a..=b).collect()
        }
        None => s.split(',').map(num).collect::<Result<Vec<_>, _>>()?,
    };
    if seeds.len() as u64 > MAX_SEEDS {
        return Err(format!("{} seeds; accepted: at most {MAX_SEEDS}", seeds.len()));
    }
    let mut sorted = seeds.clone();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("seed {} given twice", w[0]));
    }
    Ok(SeedList(seeds))
}
