//! `[trial]`, `[arena]`, `[robot]`: what is run, where, and with which robots.

use serde::{Deserialize, Serialize};

/// The largest swarm a scenario may ask for (`trial.robots`).
pub const MAX_ROBOTS: u32 = 1000;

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
