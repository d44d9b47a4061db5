//! `[power]`, `[degradation]`: the energy a robot draws and the gradual degradation of
//! its motors and sensor (the paper's coefficients `d_l`, `d_r`, `d_S`).

use serde::{Deserialize, Serialize};

/// Battery model (an interpretation: the paper integrates power but never recharges).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Battery {
    /// Energy is accounted and reported, never stops a robot.
    Unlimited,
    /// An empty battery stops the robot; the base recharges it.
    Finite,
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
