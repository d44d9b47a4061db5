//! The scenario of `swarm run`: the defaults, then a `--config` file, then the flags.

use swarm_agent::detector::learned::{LearnedY, LearnedYError};
use swarm_protocol::files::read_to_string_bounded;
use swarm_protocol::scenario::{DetectorKind, NoiseConfig};
use swarm_protocol::Scenario;

use crate::args::{NoiseArg, RunArgs};
use crate::error::CliError;

/// The scenario of a `--config` file (the defaults where it is silent), or the defaults.
///
/// The file must be a regular file of at most [`Scenario::MAX_TOML_BYTES`]; an error in
/// it is reported as `FILE:LINE:COLUMN: ...` where the text says where.
pub fn load_config(path: Option<&std::path::Path>) -> Result<Scenario, CliError> {
    let Some(path) = path else { return Ok(Scenario::default()) };
    let text = read_to_string_bounded(path, Scenario::MAX_TOML_BYTES).map_err(|e| {
        CliError::Input(format!(
            "cannot read --config {e}; accepted: a regular file of at most {} bytes",
            Scenario::MAX_TOML_BYTES
        ))
    })?;
    Scenario::from_toml_str(&text).map_err(|e| {
        let at = e.at.map_or(String::new(), |at| format!(":{at}"));
        let msg = if e.field == "(toml)" {
            format!("not well-formed TOML: {}", e.got)
        } else {
            let CliError::Input(msg) = CliError::from(e) else { unreachable!("a config error is bad input") };
            msg
        };
        CliError::Input(format!("{}{at}: {msg}", path.display()))
    })
}

/// The run seed when neither the file nor `--seed` gives one.
pub const DEFAULT_SEED: u64 = 1;

/// The seed of `swarm run`: `--seed`, else the file's `trial.seed`, else [`DEFAULT_SEED`]
/// (`scenario` is [`scenario_from_args`]'s, which holds `--seed` where the file had one).
pub fn run_seed(args: &RunArgs, scenario: &Scenario) -> u64 {
    args.seed.or(scenario.trial.seed).unwrap_or(DEFAULT_SEED)
}

/// Builds the scenario of `swarm run`: defaults, then the config file, then the flags.
pub fn scenario_from_args(args: &RunArgs) -> Result<Scenario, CliError> {
    let mut scenario = load_config(args.config.as_deref())?;
    // A file that names its seed keeps naming the one the run uses.
    if let (Some(seed), Some(_)) = (args.seed, scenario.trial.seed) {
        scenario.trial.seed = Some(seed);
    }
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
/// cannot be loaded or were learned for another signature length.
pub fn check_learned_y(scenario: &Scenario) -> Result<(), CliError> {
    if scenario.detector.kind == DetectorKind::Aapd {
        LearnedY::resolve(&scenario.detector.learned_y)
            .and_then(|y| {
                y.check_signature_len(scenario.detector.signature_len).map_err(|e| LearnedYError::In {
                    path: scenario.detector.learned_y.clone(),
                    error: Box::new(e),
                })
            })
            .map_err(|e| {
                CliError::Input(format!("invalid value for `detector.learned_y`: {e}; accepted: \"builtin\" or the path of a file made by `swarm learn-y`"))
            })?;
    }
    Ok(())
}
