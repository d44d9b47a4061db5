//! The scenario: the complete, validated description of one trial (the seed aside).
//!
//! The defaults live in `default_scenario.toml` (printed by `swarm scenario`), commented
//! field by field. A user's TOML may give any subset of the keys: it is merged over the
//! defaults, unknown keys are refused, and [`Scenario::validate`] checks every range.
//!
//! ```
//! use swarm_protocol::Scenario;
//! let s = Scenario::from_toml_str("[trial]\nrobots = 20\narena = \"constrained\"").unwrap();
//! assert_eq!(s.trial.robots, 20);
//! assert_eq!(s.robot.r_max, 4.0); // untouched keys keep the paper's values
//! assert!(Scenario::from_toml_str("[trial]\nrobots = 0").is_err());
//! ```

mod arena;
mod behaviour;
mod communication;
mod degradation;
mod detector;
mod geometry;
mod locate;
mod trial;
mod validate;

use serde::{Deserialize, Serialize};

pub use self::arena::{Base, CONSTRAINED_BLOCKS, MAX_NESTS};
pub use self::behaviour::{BaseNode, ForagingConfig, MetricsConfig, NoiseConfig, Occlusion, SensingConfig};
pub use self::communication::{CommunicationConfig, Exchange};
pub use self::degradation::{Battery, DegradationConfig, FaultModel, MotorLoad, PowerConfig};
pub use self::detector::{
    DetectorConfig, DetectorKind, MatchConfig, PopulationConfig, ResolutionConfig, ResolutionPolicy,
    Suppression,
};
pub use self::geometry::{MAX_BLOCKS, SPAWN_GAP};
pub use self::trial::{Algorithm, ArenaConfig, ArenaKind, RobotConfig, Starts, TrialConfig, MAX_ROBOTS};
use crate::error::{ConfigError, Location};

/// The commented default scenario, as `swarm scenario` prints it.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("default_scenario.toml");

/// One trial's complete description (the seed is given beside it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[trial]`
    pub trial: TrialConfig,
    /// `[arena]`
    pub arena: ArenaConfig,
    /// `[robot]`
    pub robot: RobotConfig,
    /// `[power]`
    pub power: PowerConfig,
    /// `[degradation]`
    pub degradation: DegradationConfig,
    /// `[foraging]`
    pub foraging: ForagingConfig,
    /// `[detector]`
    pub detector: DetectorConfig,
    /// `[resolution]`
    pub resolution: ResolutionConfig,
    /// `[sensing]`
    pub sensing: SensingConfig,
    /// `[metrics]`
    pub metrics: MetricsConfig,
    /// `[communication]`
    pub communication: CommunicationConfig,
    /// `[noise]`. Left out of a serialised scenario while off, so a noiseless scenario
    /// (and every results file and campaign record holding it) has the same bytes as one
    /// written without the section.
    #[serde(default, skip_serializing_if = "NoiseConfig::is_off")]
    pub noise: NoiseConfig,
}

/// The complete, commented scenario file of a preset, as `swarm scenario --preset`
/// prints it: the defaults with `trial.arena` set to `kind`.
pub fn preset_toml(kind: ArenaKind) -> String {
    let default = DEFAULT_SCENARIO_TOML;
    match kind {
        ArenaKind::Open => default.to_owned(),
        ArenaKind::Constrained => default.replacen("\narena = \"open\"\n", "\narena = \"constrained\"\n", 1),
    }
}

impl Default for Scenario {
    fn default() -> Self {
        toml::from_str(DEFAULT_SCENARIO_TOML).expect("the built-in default scenario parses")
    }
}

impl Scenario {
    /// The largest scenario file read, bytes: every key of `swarm scenario`, commented, is
    /// about 10 kB; a file a hundred times that is no scenario.
    pub const MAX_TOML_BYTES: u64 = crate::files::MIB;

    /// Parses a (possibly partial) TOML scenario over the defaults and validates it.
    ///
    /// An error names the key path (`trial.robots`, `arena.nests[0][1]`) and says where
    /// in `text` the offending value is ([`ConfigError::at`]): a syntax error where the
    /// parser stopped, a wrong type or an out-of-range value where the value is.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let user: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let at = e.span().map(|s| Location::of(text, s.start));
            let got = match e.message().trim() {
                // toml says nothing where a value is missing at the end of the text
                "" => "nothing where a value or a key should be",
                m => m,
            };
            ConfigError::new("(toml)", "well-formed TOML", got).at(at)
        })?;
        let located = |e: ConfigError| {
            let at = locate::locate(text, &e.field);
            e.at(at)
        };
        let mut merged: toml::Table = DEFAULT_SCENARIO_TOML.parse().expect("default parses");
        merge_into(&mut merged, &user, "").map_err(located)?;
        // Deserialised through serde_path_to_error: toml names the wrong type, not the key.
        let scenario: Scenario =
            serde_path_to_error::deserialize(toml::Value::Table(merged)).map_err(|e| {
                let path = e.path().to_string();
                let field = match path.trim_end_matches(".?") {
                    "." | "?" => "(scenario)".to_owned(),
                    f => f.to_owned(),
                };
                let got = e.into_inner().message().trim().to_owned();
                located(ConfigError::new(field, "the type `swarm scenario` shows for this key", got))
            })?;
        scenario.validate().map_err(located)?;
        Ok(scenario)
    }

    /// The scenario as TOML (without comments; see [`DEFAULT_SCENARIO_TOML`] for those).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a scenario serialises")
    }

    /// How many robots the world's starting grid fits in the base: cells of at least one
    /// robot's width plus [`SPAWN_GAP`], as the world lays them out.
    pub fn base_capacity(&self) -> u32 {
        geometry::capacity(self.arena.base_rect(), self.arena.scale, &self.robot)
    }

    /// `seconds` of simulated time as a whole number of ticks (rounded).
    pub fn ticks_in(&self, seconds: f64) -> u64 {
        (seconds * self.trial.tick_hz as f64).round() as u64
    }

    /// Number of ticks in one trial.
    pub fn ticks(&self) -> u64 {
        self.ticks_in(self.trial.duration_s)
    }

    /// The tick period `dt`, seconds.
    pub fn dt(&self) -> f64 {
        1.0 / self.trial.tick_hz as f64
    }

    /// Number of coefficient levels between 1 and 0 (`1 / degradation.step`).
    pub fn degradation_levels(&self) -> u32 {
        (1.0 / self.degradation.step).round() as u32
    }

    /// Checks every field against its accepted range; the first field out of range is the
    /// error.
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::trial(&self.trial, self.ticks())?;
        validate::arena_size(&self.arena)?;
        validate::communication(&self.communication, self.trial.robots)?;
        validate::arena_layout(&self.arena)?;
        geometry::nests(&self.arena, self.trial.arena)?;
        geometry::blocks(&self.arena, self.trial.arena)?;
        geometry::base(&self.arena, self.trial.arena)?;
        validate::robot(&self.robot)?;
        geometry::room(&self.trial, &self.arena, &self.robot)?;
        validate::power_and_sensing(&self.power, &self.sensing)?;
        validate::degradation(&self.degradation)?;
        validate::foraging(&self.foraging)?;
        validate::detector(&self.detector)?;
        validate::noise_and_metrics(&self.noise, &self.metrics)
    }
}

/// Keys the defaults leave unset (TOML has no "none"), accepted where a user gives them.
const UNSET_BY_DEFAULT: [&str; 2] = ["trial.seed", "arena.base"];

/// Tables replaced whole rather than merged: their keys depend on their `kind`.
const REPLACED_WHOLE: [&str; 2] = ["degradation.faults", "arena.starts"];

/// Merges `user` over `base` key by key; a key the defaults lack is refused, with its
/// dotted path, unless it is one of [`UNSET_BY_DEFAULT`]. Tables merge recursively,
/// except those of [`REPLACED_WHOLE`].
fn merge_into(base: &mut toml::Table, user: &toml::Table, path: &str) -> Result<(), ConfigError> {
    for (key, value) in user {
        let full = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
        if UNSET_BY_DEFAULT.contains(&full.as_str()) {
            base.insert(key.clone(), value.clone());
            continue;
        }
        let Some(slot) = base.get_mut(key) else {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            return Err(ConfigError::new(full, format!("one of: {}", known.join(", ")), "an unknown key"));
        };
        match (slot, value) {
            (toml::Value::Table(b), toml::Value::Table(u)) if !REPLACED_WHOLE.contains(&full.as_str()) => {
                merge_into(b, u, &full)?
            }
            (slot, value) => *slot = value.clone(),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_papers_setup_and_valid() {
        let s = Scenario::default();
        s.validate().unwrap();
        assert_eq!(s.trial.duration_s, 900.0);
        assert_eq!(s.ticks(), 5400);
        assert_eq!(s.arena.nests, vec![[2.0, 8.0], [5.0, 8.0], [8.0, 8.0]]);
        assert_eq!(s.robot.v_max, 0.22);
        assert_eq!(s.degradation.faults, FaultModel::None);
    }

    #[test]
    fn noise_is_off_by_default_and_left_out_of_a_serialised_scenario_while_off() {
        let s = Scenario::default();
        assert!(s.noise.is_off());
        assert!(!s.to_toml_string().contains("noise"));
        assert!(!serde_json::to_string(&s).unwrap().contains("noise"));
        let mut noisy = s.clone();
        noisy.noise = NoiseConfig::TURTLEBOT3;
        noisy.validate().unwrap();
        let again = Scenario::from_toml_str(&noisy.to_toml_string()).unwrap();
        assert_eq!(again.noise, NoiseConfig::TURTLEBOT3);
        let explicit = Scenario::from_toml_str("[noise]\nrange = 0.0\npower = 0.0").unwrap();
        assert_eq!(explicit, s);
        assert_eq!(NoiseConfig::TURTLEBOT3.scaled(2.0).range, 2.0 * NoiseConfig::TURTLEBOT3.range);
    }

    #[test]
    fn the_entities_beyond_the_paper_are_read_and_left_out_while_at_their_presets() {
        let s = Scenario::default();
        let (toml, json) = (s.to_toml_string(), serde_json::to_string(&s).unwrap());
        for key in ["seed", "walls", "starts", "base"] {
            let (in_toml, in_json) = (format!("\n{key} ="), format!("\"{key}\":"));
            assert!(!toml.contains(&in_toml) && !json.contains(&in_json), "{key}");
        }
        let text = "[trial]\nseed = 7\n[arena]\nbase = [0.0, 0.0, 2.0, 10.0]\nnests = [[5.0, 5.0]]\n\
                    walls = [[4.0, 7.0, 6.0, 7.5]]\nstarts = { kind = \"uniform\", region = [3.0, 1.0, 9.0, 3.0] }";
        let f = Scenario::from_toml_str(text).unwrap();
        assert_eq!(f.trial.seed, Some(7));
        assert_eq!(f.arena.base, Some([0.0, 0.0, 2.0, 10.0]));
        assert_eq!(f.arena.walls.len(), 1);
        assert_eq!(f.arena.starts, Starts::Uniform { region: Some([3.0, 1.0, 9.0, 3.0]) });
        assert_eq!(Scenario::from_toml_str(&f.to_toml_string()).unwrap(), f);
        let u = Scenario::from_toml_str("[arena]\nstarts = { kind = \"uniform\" }").unwrap();
        assert_eq!(u.arena.starts, Starts::Uniform { region: None });
        let e = Scenario::from_toml_str("[arena]\nstarts = { kind = \"random\" }").unwrap_err();
        assert!(e.field.starts_with("arena.starts"), "{e}");
        let e = Scenario::from_toml_str("[trial]\nseed = -1").unwrap_err();
        assert_eq!(e.field, "trial.seed");
    }

    #[test]
    fn round_trips_through_toml() {
        let s = Scenario::default();
        let again = Scenario::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(s, again);
    }

    #[test]
    fn errors_name_the_field_and_range() {
        let e = Scenario::from_toml_str("[trial]\nrobots = 0").unwrap_err();
        assert_eq!(e.field, "trial.robots");
        assert!(e.accepted.contains("[1, 10000]"));
        let local = "[trial]\nrobots = 1025\n[arena]\nscale = 4.0\n[communication]\nexchange = \"local\"";
        let e = Scenario::from_toml_str(local).unwrap_err();
        assert_eq!(e.field, "trial.robots");
        assert!(e.accepted.contains("[1, 1024] under communication.exchange = \"local\""), "{e}");
        assert!(Scenario::from_toml_str(&local.replace("1025", "1024")).is_ok());
        let e = Scenario::from_toml_str("[trial]\nduration_s = -5.0").unwrap_err();
        assert_eq!(e.field, "trial.duration_s");
        let e = Scenario::from_toml_str("[degradation]\nfaults = { kind = \"motor\", share = 0.2, p = 1.5 }")
            .unwrap_err();
        assert_eq!(e.field, "degradation.faults.p");
        let e = Scenario::from_toml_str("[trial]\nrobot = 3").unwrap_err();
        assert_eq!(e.field, "trial.robot");
        assert!(e.accepted.contains("robots"));
        let e = Scenario::from_toml_str("[trial]\nalgorithm = \"xyz\"").unwrap_err();
        assert!(e.to_string().contains("gpf"), "{e}");
        let e = Scenario::from_toml_str("[noise]\nrange = -0.1").unwrap_err();
        assert_eq!(e.field, "noise.range");
        assert!(e.accepted.contains("[0, 100]"), "{e}");
        let e = Scenario::from_toml_str("[noise]\npower = 2.0").unwrap_err();
        assert_eq!(e.field, "noise.power");
        let e = Scenario::from_toml_str("[trial\nrobots = 3").unwrap_err();
        assert_eq!(e.field, "(toml)");
    }

    #[test]
    fn type_syntax_and_range_errors_name_the_key_and_where_it_is() {
        let at = |line, column| Some(Location { line, column });
        let e = Scenario::from_toml_str("[trial]\nrobots = \"x\"").unwrap_err();
        assert_eq!((e.field.as_str(), e.at), ("trial.robots", at(2, 10)));
        assert!(e.got.contains("expected u32"), "{e}");
        let e = Scenario::from_toml_str("[arena]\nnests = [[1.0], [5.0, 8.0], [8.0, 8.0]]").unwrap_err();
        assert_eq!((e.field.as_str(), e.at), ("arena.nests[0]", at(2, 10)));
        let e =
            Scenario::from_toml_str("[degradation]\nfaults = { kind = \"motor\", share = 0.2 }").unwrap_err();
        assert_eq!((e.field.as_str(), e.at), ("degradation.faults", at(2, 10)));
        let e = Scenario::from_toml_str("[trial]\nrobots = 5\nrobots = 6").unwrap_err();
        assert_eq!((e.field.as_str(), e.at.map(|a| a.line)), ("(toml)", Some(3)));
        let e = Scenario::from_toml_str("\n\n[trial]\nrobots = 0").unwrap_err();
        assert_eq!((e.field.as_str(), e.at), ("trial.robots", at(4, 10)));
        let e = Scenario::from_toml_str("[foraging]\navoid_distanse = 0.4").unwrap_err();
        assert_eq!((e.field.as_str(), e.at), ("foraging.avoid_distanse", at(2, 18)));
    }

    #[test]
    fn power_load_and_nest_range_are_checked() {
        let s = Scenario::from_toml_str("[power]\nload = \"none\"").unwrap();
        assert_eq!(s.power.load, MotorLoad::None);
        assert_eq!(Scenario::default().power.load, MotorLoad::Command);
        let e = Scenario::from_toml_str("[power]\nload = \"full\"").unwrap_err();
        assert!(e.to_string().contains("command") && e.to_string().contains("none"), "{e}");
        let s = Scenario::from_toml_str("[sensing]\nnest_min_range = 0.0").unwrap();
        assert_eq!(s.sensing.nest_min_range, 0.0);
        let e = Scenario::from_toml_str("[sensing]\nnest_min_range = -0.1").unwrap_err();
        assert_eq!(e.field, "sensing.nest_min_range");
        assert!(e.accepted.contains("[0, 100]"));
    }
}
