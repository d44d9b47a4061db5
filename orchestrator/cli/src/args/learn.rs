//! `swarm learn-y`.

use std::path::PathBuf;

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
