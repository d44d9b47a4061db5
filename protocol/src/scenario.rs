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

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// The commented default scenario, as `swarm scenario` prints it.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("default_scenario.toml");

/// Foraging algorithm (the paper's Algorithms 1 and 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Global Positioning Foraging: every robot knows its global pose.
    Gpf,
    /// Local Positioning Foraging: a robot localises only through the swarm's network.
    Lpf,
}

/// Which arena.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ArenaKind {
    /// Walls and nests only (the paper's "empty" environment).
    Open,
    /// Plus the wall blocks that leave three corridors.
    Constrained,
}

/// Battery model (an interpretation: the paper integrates power but never recharges).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Battery {
    /// Energy is accounted and reported, never stops a robot.
    Unlimited,
    /// An empty battery stops the robot; the base recharges it.
    Finite,
}

/// How the base counts as a networked node in Algorithm 2's distance test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaseNode {
    /// At distance 0 for a robot inside the base, out of reach for any other.
    Inside,
    /// At the robot's distance to the base strip.
    Strip,
}

/// What loads a motor in the power equation (`[power] load`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MotorLoad {
    /// Our reading: `Delta P_{l,r}` times the load `u = min(1, |wheel speed| / v_max)` of
    /// the commanded wheel speed, taken before or after the per-wheel limit as
    /// `load_before_limit` says; an idle motor draws nothing.
    Command,
    /// The paper's equation as printed: no load factor, every motor always at full load
    /// (`u = 1`), moving or not.
    None,
}

/// What blocks line of sight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Occlusion {
    /// Wall blocks block it; robots do not.
    Walls,
    /// Nothing does.
    None,
}

/// Which robots degrade, and how fast (per coefficient, per degradation period).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum FaultModel {
    /// No robot degrades.
    None,
    /// `round(share * N)` robots have `d_l` and `d_r` each drop with probability `p`.
    Motor {
        /// Share of the swarm afflicted, in [0, 1].
        share: f64,
        /// Per-period probability of a drop, in [0, 1].
        p: f64,
    },
    /// `round(share * N)` robots have `d_S` drop with probability `p`.
    Sensor {
        /// Share of the swarm afflicted, in [0, 1].
        share: f64,
        /// Per-period probability of a drop, in [0, 1].
        p: f64,
    },
    /// Every coefficient of every robot draws its own `p ~ U[p_min, p_max]`.
    All {
        /// Lower bound of the per-coefficient probability.
        p_min: f64,
        /// Upper bound of the per-coefficient probability.
        p_max: f64,
    },
}

/// `[trial]`: what is run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConfig {
    /// Number of robot slots `N`.
    pub robots: u32,
    /// GPF or LPF.
    pub algorithm: Algorithm,
    /// Open or constrained.
    pub arena: ArenaKind,
    /// Simulated duration, seconds.
    pub duration_s: f64,
    /// Control and sampling rate (the paper's 6 Hz).
    pub tick_hz: u32,
}

/// `[arena]`: geometry, metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaConfig {
    /// Arena width (x).
    pub width: f64,
    /// Arena height (y).
    pub height: f64,
    /// The base is `0 <= y <= base_height`.
    pub base_height: f64,
    /// Nest centres.
    pub nests: Vec<[f64; 2]>,
    /// Nest radius.
    pub nest_radius: f64,
    /// Wall blocks of the constrained arena, `[x0, y0, x1, y1]`.
    pub blocks: Vec<[f64; 4]>,
    /// Uniform scale of all of the above.
    pub scale: f64,
}

/// `[robot]`: the TurtleBot3-like platform.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Body radius, m.
    pub radius: f64,
    /// Wheel separation `b`, m.
    pub wheel_separation: f64,
    /// Maximum linear velocity `v_max`, m/s.
    pub v_max: f64,
    /// Maximum angular velocity `omega_max`, rad/s.
    pub omega_max: f64,
    /// Maximum sensing range `r_max`, m.
    pub r_max: f64,
    /// A failed motor immobilises the robot.
    pub failed_motor_immobilises: bool,
}

/// `[power]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerConfig {
    /// Total capacity `P_0`.
    pub p0: f64,
    /// Battery model.
    pub battery: Battery,
    /// What loads a motor: the commanded wheel speed, or nothing (always full load).
    pub load: MotorLoad,
    /// Under `load = "command"`: the load measured before (true) or after (false) the
    /// per-wheel limit.
    pub load_before_limit: bool,
}

/// `[degradation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DegradationConfig {
    /// Size of one drop of a coefficient (the paper: 0.01).
    pub step: f64,
    /// Period of the degradation process, simulated seconds (the paper: 1).
    pub period_s: f64,
    /// Which robots degrade, how fast.
    pub faults: FaultModel,
}

/// `[foraging]`: Algorithms 1 and 2 and our design of their unspecified parts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForagingConfig {
    /// Avoid when an object's free distance is at most this, m.
    pub avoid_distance: f64,
    /// Half-angle of the cone ahead in which an object counts as in the way, degrees.
    pub avoid_cone_deg: f64,
    /// Collect when the nest edge is at most this far, m.
    pub collect_distance: f64,
    /// LPF: act only with a networked node within this, m.
    pub lpf_link_range: f64,
    /// LPF: how the base counts as a networked node.
    pub lpf_base_node: BaseNode,
    /// Cruise speed as a fraction of `v_max`.
    pub cruise_speed: f64,
    /// Heading controller gain, 1/s.
    pub turn_gain: f64,
    /// Shortest random-walk leg, s.
    pub leg_min_s: f64,
    /// Longest random-walk leg, s.
    pub leg_max_s: f64,
    /// A random-walk leg that starts inside the base heads out of it.
    pub explore_leaves_base: bool,
    /// Below this difference in turn (degrees) an avoiding robot keeps right.
    pub keep_right_margin_deg: f64,
    /// Seconds without progress before the agent unsticks itself.
    pub unstick_after_s: f64,
    /// Radius that counts as "no progress", m.
    pub unstick_radius: f64,
    /// Seconds the unstick manoeuvre lasts.
    pub unstick_for_s: f64,
}

/// `[sensing]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingConfig {
    /// What blocks line of sight.
    pub occlusion: Occlusion,
    /// A nest is sensed within `max(r, nest_min_range)` of its edge, m (0: within the
    /// degraded range `r` only).
    pub nest_min_range: f64,
}

/// `[metrics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsConfig {
    /// Radius within which a robot counts as not moving, m.
    pub stuck_radius: f64,
    /// Seconds in place before it counts as stuck.
    pub stuck_grace_s: f64,
}

/// Which fault detector runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum DetectorKind {
    /// No detection.
    None,
    /// A fault the tick any coefficient drops below `d0` (an oracle, in the world).
    Ideal,
    /// The paper's AAPD detector, one instance per agent.
    Aapd,
}

/// What happens to a robot detected as faulty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ResolutionPolicy {
    /// Unchecked: detections are recorded, nothing is done.
    None,
    /// `T_P`: return to the base, repaired there; stranded if the motors fail first.
    Predictive,
    /// `T_R`: shut down at once; a replacement spawns in the base.
    Reactive,
}

/// Parameters `s`, `g`, `k` of the matching specificity `m`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatchConfig {
    /// Threshold `s`.
    pub s: f64,
    /// Offset resolution `g`.
    pub g: usize,
    /// Extra offset `k`.
    pub k: usize,
}

/// Population dynamics of one repertoire (`X_M` or `X_S`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationConfig {
    /// `m(p_i, W)` parameters.
    pub window: MatchConfig,
    /// `m(p_i, Y)` parameters.
    pub learned: MatchConfig,
    /// Suppression weight `k1`.
    pub k1: f64,
    /// Decay `k2`.
    pub k2: f64,
    /// Learned-fault stimulation `k3`.
    pub k3: f64,
}

/// How the suppression term of the population update weighs the others' windows `W_j`
/// (the paper's `k1 sum_j m(p_i, W_j)`; beyond the paper, two normalisations).
///
/// A healthy signature matches its own window and every other healthy robot's about
/// equally, so under [`Suppression::Sum`] its update is about
/// `m (1 + k3 m_Y - k1 (N - 1)) - k2`: the paper's `k1` balances that near `N = 10`.
/// The normalised variants keep the weight of the whole sum what it is at `N_ref`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Suppression {
    /// `k1 sum_j m(p_i, W_j)`: the paper's equation, whatever the swarm's size.
    Sum,
    /// `k1 (N_ref - 1) / (N - 1) sum_j m(p_i, W_j)`, `N` the swarm's slots.
    Swarm,
    /// `k1 (N_ref - 1) / n sum_j m(p_i, W_j)`, `n` the windows this robot received for
    /// this update (local exchange, robots that stopped publishing).
    Heard,
}

impl Suppression {
    /// Every variant, in the order the documentation lists them.
    pub const ALL: [Suppression; 3] = [Suppression::Sum, Suppression::Swarm, Suppression::Heard];

    /// The name in a scenario file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Suppression::Sum => "sum",
            Suppression::Swarm => "swarm",
            Suppression::Heard => "heard",
        }
    }

    /// The factor on `k1` for a robot of a swarm of `robots` slots that received
    /// `heard` fresh windows, with reference size `reference_n` (`N_ref`).
    ///
    /// ```
    /// use swarm_protocol::scenario::Suppression;
    /// assert_eq!(Suppression::Sum.k1_factor(10, 20, 19), 1.0);
    /// assert_eq!(Suppression::Swarm.k1_factor(10, 19, 7), 0.5);
    /// assert_eq!(Suppression::Heard.k1_factor(10, 19, 3), 3.0);
    /// assert_eq!(Suppression::Heard.k1_factor(10, 19, 0), 1.0); // nothing to weigh
    /// ```
    pub fn k1_factor(self, reference_n: u32, robots: u32, heard: usize) -> f64 {
        let reference = f64::from(reference_n.saturating_sub(1));
        match self {
            Suppression::Sum => 1.0,
            Suppression::Swarm if robots > 1 => reference / f64::from(robots - 1),
            Suppression::Heard if heard > 0 => reference / heard as f64,
            Suppression::Swarm | Suppression::Heard => 1.0,
        }
    }
}

impl std::str::FromStr for Suppression {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|v| v.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
            format!("unknown suppression `{s}`; accepted: {}", names.join(", "))
        })
    }
}

/// `[detector]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorConfig {
    /// Which detector.
    pub kind: DetectorKind,
    /// Ideal detector threshold `d0`.
    pub d0: f64,
    /// Samples per signature `|p|`.
    pub signature_len: usize,
    /// Seconds between signatures.
    pub signature_every_s: f64,
    /// Samples per window `|W|`.
    pub window_len: usize,
    /// Seconds between population updates.
    pub update_every_s: f64,
    /// `m` parameters of the add rule.
    pub add_rule: MatchConfig,
    /// Add-rule threshold `theta_add`.
    pub theta_add: f64,
    /// LPF: robots (itself included) that must be free to move for `X_M` to operate.
    pub lpf_min_free_robots: u32,
    /// A detection with the coefficient at or above this is false.
    pub false_detection_above: f64,
    /// `"builtin"` or a path to a learned-repertoire file.
    pub learned_y: String,
    /// How the suppression term weighs the others' windows.
    pub suppression: Suppression,
    /// `N_ref`: the swarm size at which the normalised variants equal the paper's sum.
    pub reference_n: u32,
    /// Motor repertoire dynamics.
    pub motor: PopulationConfig,
    /// Sensor repertoire dynamics.
    pub sensor: PopulationConfig,
}

/// `[resolution]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolutionConfig {
    /// The policy.
    pub policy: ResolutionPolicy,
}

/// Which agents' beacons and behavioural windows `W_j` reach a robot (beyond the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Exchange {
    /// Every robot hears every robot: the paper's suppression by all `N - 1` windows.
    Global,
    /// A robot hears only the robots within `communication.range_m` (`R_c`) of it this
    /// tick: suppression by the neighbourhood.
    Local,
}

/// `[communication]` (beyond the paper).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommunicationConfig {
    /// The window-exchange policy.
    pub exchange: Exchange,
    /// The radio range `R_c` of [`Exchange::Local`], m.
    pub range_m: f64,
}

/// `[noise]` (beyond the paper): standard deviations of zero-mean Gaussian noise on what
/// a robot measures of itself and its surroundings, drawn by the world as it builds each
/// observation. Every sigma 0 (the default) draws nothing.
///
/// Only the agent's readings are noisy: the world's physics, metrics, the ideal
/// detector and recordings keep the ground truth. Whether a robot or obstacle is sensed
/// at all, the directions, the nests and the pose stay exact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Added to the measured linear velocity `v`, m/s.
    pub odometry_v: f64,
    /// Added to the measured angular velocity `omega`, rad/s.
    pub odometry_omega: f64,
    /// Relative: the power reading becomes `reading * (1 + N(0, power))`, clamped to >= 0
    /// (a current sensor's error grows with the current).
    pub power: f64,
    /// Added to every range: obstacle free distances and sensed-robot centre distances,
    /// m, each clamped to >= 0.
    pub range: f64,
}

impl NoiseConfig {
    /// No noise at all (the default).
    pub const NONE: NoiseConfig =
        NoiseConfig { odometry_v: 0.0, odometry_omega: 0.0, power: 0.0, range: 0.0 };

    /// A TurtleBot3 Burger reference level (the README justifies each figure from the
    /// hardware: LDS-01 lidar, Dynamixel XL430 wheel encoders).
    pub const TURTLEBOT3: NoiseConfig =
        NoiseConfig { odometry_v: 0.005, odometry_omega: 0.05, power: 0.02, range: 0.03 };

    /// True if every sigma is 0: no random number is drawn.
    pub fn is_off(&self) -> bool {
        self.odometry_v == 0.0 && self.odometry_omega == 0.0 && self.power == 0.0 && self.range == 0.0
    }

    /// Every sigma multiplied by `k`.
    pub fn scaled(self, k: f64) -> NoiseConfig {
        NoiseConfig {
            odometry_v: self.odometry_v * k,
            odometry_omega: self.odometry_omega * k,
            power: self.power * k,
            range: self.range * k,
        }
    }
}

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

impl Default for Scenario {
    fn default() -> Self {
        toml::from_str(DEFAULT_SCENARIO_TOML).expect("the built-in default scenario parses")
    }
}

impl Scenario {
    /// Parses a (possibly partial) TOML scenario over the defaults and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let user: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            ConfigError::new("(toml)", "well-formed TOML", e.message().trim())
        })?;
        let mut merged: toml::Table = DEFAULT_SCENARIO_TOML.parse().expect("default parses");
        merge_into(&mut merged, &user, "")?;
        let scenario: Scenario = toml::Value::Table(merged).try_into().map_err(|e: toml::de::Error| {
            ConfigError::new("(scenario)", "the keys and types of `swarm scenario`", e.message().trim())
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// The scenario as TOML (without comments; see [`DEFAULT_SCENARIO_TOML`] for those).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a scenario serialises")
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

    /// Checks every field against its accepted range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let t = &self.trial;
        if !(1..=1000).contains(&t.robots) {
            return Err(ConfigError::new("trial.robots", "an integer in [1, 1000]", t.robots));
        }
        range("trial.duration_s", t.duration_s, 0.0, 86_400.0, false)?;
        if !(1..=1000).contains(&t.tick_hz) {
            return Err(ConfigError::new("trial.tick_hz", "an integer in [1, 1000]", t.tick_hz));
        }
        if self.ticks() == 0 {
            return Err(ConfigError::new(
                "trial.duration_s",
                "at least one tick (duration_s * tick_hz >= 0.5)",
                t.duration_s,
            ));
        }
        let a = &self.arena;
        range("arena.width", a.width, 0.0, 10_000.0, false)?;
        range("arena.height", a.height, 0.0, 10_000.0, false)?;
        range("arena.base_height", a.base_height, 0.0, a.height, false)?;
        range("arena.nest_radius", a.nest_radius, 0.0, a.width.min(a.height), false)?;
        range("arena.scale", a.scale, 0.1, 100.0, true)?;
        range("communication.range_m", self.communication.range_m, 0.0, 100_000.0, false)?;
        if a.nests.len() != crate::NEST_COUNT {
            return Err(ConfigError::new(
                "arena.nests",
                format!("exactly {} nest centres", crate::NEST_COUNT),
                a.nests.len(),
            ));
        }
        for (i, n) in a.nests.iter().enumerate() {
            range(&format!("arena.nests[{i}][0]"), n[0], 0.0, a.width, true)?;
            range(&format!("arena.nests[{i}][1]"), n[1], 0.0, a.height, true)?;
        }
        for (i, b) in a.blocks.iter().enumerate() {
            let ok = b.iter().all(|v| v.is_finite()) && b[0] < b[2] && b[1] < b[3];
            if !ok {
                return Err(ConfigError::new(
                    format!("arena.blocks[{i}]"),
                    "[x0, y0, x1, y1] with x0 < x1 and y0 < y1",
                    format!("{b:?}"),
                ));
            }
        }
        let r = &self.robot;
        range("robot.radius", r.radius, 0.0, 10.0, false)?;
        range("robot.wheel_separation", r.wheel_separation, 0.0, 10.0, false)?;
        range("robot.v_max", r.v_max, 0.0, 100.0, false)?;
        range("robot.omega_max", r.omega_max, 0.0, 100.0, false)?;
        range("robot.r_max", r.r_max, 0.0, 1000.0, false)?;
        range("power.p0", self.power.p0, 0.0, 1e9, false)?;
        range("sensing.nest_min_range", self.sensing.nest_min_range, 0.0, 100.0, true)?;
        let d = &self.degradation;
        range("degradation.step", d.step, 0.0, 1.0, false)?;
        let levels = 1.0 / d.step;
        if (levels - levels.round()).abs() > 1e-6 {
            return Err(ConfigError::new(
                "degradation.step",
                "a step that divides 1 exactly (e.g. 0.01, 0.02, 0.05)",
                d.step,
            ));
        }
        range("degradation.period_s", d.period_s, 0.0, 86_400.0, false)?;
        match d.faults {
            FaultModel::None => {}
            FaultModel::Motor { share, p } | FaultModel::Sensor { share, p } => {
                range("degradation.faults.share", share, 0.0, 1.0, true)?;
                range("degradation.faults.p", p, 0.0, 1.0, true)?;
            }
            FaultModel::All { p_min, p_max } => {
                range("degradation.faults.p_min", p_min, 0.0, 1.0, true)?;
                range("degradation.faults.p_max", p_max, p_min, 1.0, true)?;
            }
        }
        let f = &self.foraging;
        range("foraging.avoid_distance", f.avoid_distance, 0.0, 100.0, true)?;
        range("foraging.avoid_cone_deg", f.avoid_cone_deg, 0.0, 180.0, false)?;
        range("foraging.collect_distance", f.collect_distance, 0.0, 100.0, true)?;
        range("foraging.lpf_link_range", f.lpf_link_range, 0.0, 1000.0, true)?;
        range("foraging.cruise_speed", f.cruise_speed, 0.0, 1.0, false)?;
        range("foraging.turn_gain", f.turn_gain, 0.0, 100.0, false)?;
        range("foraging.leg_min_s", f.leg_min_s, 0.0, 3600.0, false)?;
        range("foraging.leg_max_s", f.leg_max_s, f.leg_min_s, 3600.0, true)?;
        range("foraging.keep_right_margin_deg", f.keep_right_margin_deg, 0.0, 180.0, true)?;
        range("foraging.unstick_after_s", f.unstick_after_s, 0.0, 3600.0, false)?;
        range("foraging.unstick_radius", f.unstick_radius, 0.0, 100.0, true)?;
        range("foraging.unstick_for_s", f.unstick_for_s, 0.0, 3600.0, true)?;
        let det = &self.detector;
        range("detector.d0", det.d0, 0.0, 1.0, true)?;
        if !(1..=crate::WINDOW_CAPACITY).contains(&det.window_len) {
            return Err(ConfigError::new(
                "detector.window_len",
                format!("an integer in [1, {}]", crate::WINDOW_CAPACITY),
                det.window_len,
            ));
        }
        if !(1..=det.window_len).contains(&det.signature_len) {
            return Err(ConfigError::new(
                "detector.signature_len",
                format!("an integer in [1, window_len = {}]", det.window_len),
                det.signature_len,
            ));
        }
        range("detector.signature_every_s", det.signature_every_s, 0.0, 86_400.0, false)?;
        range("detector.update_every_s", det.update_every_s, 0.0, 86_400.0, false)?;
        for (name, m) in [
            ("detector.add_rule", det.add_rule),
            ("detector.motor.window", det.motor.window),
            ("detector.motor.learned", det.motor.learned),
            ("detector.sensor.window", det.sensor.window),
            ("detector.sensor.learned", det.sensor.learned),
        ] {
            range(&format!("{name}.s"), m.s, 0.0, 1e6, false)?;
            if m.g == 0 {
                return Err(ConfigError::new(format!("{name}.g"), "an integer >= 1", m.g));
            }
        }
        range("detector.theta_add", det.theta_add, 0.0, det.add_rule.s, false)?;
        range("detector.false_detection_above", det.false_detection_above, 0.0, 1.0, true)?;
        if !(2..=1000).contains(&det.reference_n) {
            return Err(ConfigError::new("detector.reference_n", "an integer in [2, 1000]", det.reference_n));
        }
        for (name, p) in [("detector.motor", &det.motor), ("detector.sensor", &det.sensor)] {
            range(&format!("{name}.k1"), p.k1, 0.0, 1e6, true)?;
            range(&format!("{name}.k2"), p.k2, 0.0, 1e6, true)?;
            range(&format!("{name}.k3"), p.k3, 0.0, 1e6, true)?;
        }
        let z = &self.noise;
        range("noise.odometry_v", z.odometry_v, 0.0, 10.0, true)?;
        range("noise.odometry_omega", z.odometry_omega, 0.0, 100.0, true)?;
        range("noise.power", z.power, 0.0, 1.0, true)?;
        range("noise.range", z.range, 0.0, 100.0, true)?;
        range("metrics.stuck_radius", self.metrics.stuck_radius, 0.0, 100.0, false)?;
        range("metrics.stuck_grace_s", self.metrics.stuck_grace_s, 0.0, 86_400.0, true)?;
        Ok(())
    }
}

/// Checks `lo < v <= hi` (or `lo <= v <= hi` when `lo_inclusive`), and finiteness.
fn range(field: &str, v: f64, lo: f64, hi: f64, lo_inclusive: bool) -> Result<(), ConfigError> {
    let above = if lo_inclusive { v >= lo } else { v > lo };
    if v.is_finite() && above && v <= hi {
        Ok(())
    } else {
        let open = if lo_inclusive { '[' } else { '(' };
        Err(ConfigError::new(field, format!("a number in {open}{lo}, {hi}]"), v))
    }
}

/// Merges `user` over `base` key by key; a key the defaults lack is refused, with its
/// dotted path. Tables merge recursively, except `degradation.faults`, which is replaced
/// whole (its keys depend on its `kind`).
fn merge_into(base: &mut toml::Table, user: &toml::Table, path: &str) -> Result<(), ConfigError> {
    for (key, value) in user {
        let full = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
        let Some(slot) = base.get_mut(key) else {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            return Err(ConfigError::new(full, format!("one of: {}", known.join(", ")), "an unknown key"));
        };
        match (slot, value) {
            (toml::Value::Table(b), toml::Value::Table(u)) if full != "degradation.faults" => {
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
    fn round_trips_through_toml() {
        let s = Scenario::default();
        let again = Scenario::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(s, again);
    }

    #[test]
    fn errors_name_the_field_and_range() {
        let e = Scenario::from_toml_str("[trial]\nrobots = 0").unwrap_err();
        assert_eq!(e.field, "trial.robots");
        assert!(e.accepted.contains("[1, 1000]"));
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
