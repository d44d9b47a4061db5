//! `[detector]`, `[resolution]`: the fault detector (the ideal one with `d0`, or AAPD
//! with its populations, suppression and learned repertoires) and what happens to a
//! robot it flags (`T_P`, `T_R`).

use serde::{Deserialize, Serialize};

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
