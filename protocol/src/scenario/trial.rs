//! `[trial]`, `[arena]`, `[robot]`: what is run, where, and with which robots.

use serde::{Deserialize, Serialize};

/// The largest swarm a scenario may ask for (`trial.robots`): in one process, at
/// constant density, a world steps in time linear in it. The multi-process transport
/// runs fewer (one process per robot), and local exchange at most [`crate::Radio::CAPACITY`].
pub const MAX_ROBOTS: u32 = 10_000;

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

impl Algorithm {
    /// The paper's name: `GPF`, `LPF`.
    pub fn paper_name(self) -> &'static str {
        match self {
            Algorithm::Gpf => "GPF",
            Algorithm::Lpf => "LPF",
        }
    }
}

/// Which arena preset: the paper's two environments. A preset decides whether
/// `arena.blocks` are placed; the base, the nests and `arena.walls` are the file's in
/// either.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ArenaKind {
    /// Walls and nests only (the paper's "empty" environment).
    Open,
    /// Plus the wall blocks that leave three corridors.
    Constrained,
}

impl ArenaKind {
    /// The preset's name as in the file: `open`, `constrained`.
    pub fn name(self) -> &'static str {
        match self {
            ArenaKind::Open => "open",
            ArenaKind::Constrained => "constrained",
        }
    }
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
    /// The run seed, when the file gives it (`--seed` overrides it; left out, the run's
    /// default seed). Left out of a serialised scenario while unset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// `[arena]`: geometry, metres (before `scale`). Rectangles are `[x0, y0, x1, y1]`.
///
/// The entities added beyond the paper (`base`, `walls`, `starts`) are left out of a
/// serialised scenario while they have their preset values, so the paper's scenarios
/// (and every results file holding one) keep their bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaConfig {
    /// Arena width (x).
    pub width: f64,
    /// Arena height (y).
    pub height: f64,
    /// The preset base: the strip `0 <= y <= base_height` (unless `base` is given).
    pub base_height: f64,
    /// A base anywhere: a rectangle that replaces the strip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 4]>,
    /// Nest centres (at least one).
    pub nests: Vec<[f64; 2]>,
    /// Nest radius.
    pub nest_radius: f64,
    /// Wall blocks of the constrained preset (placed only under `trial.arena =
    /// "constrained"`).
    pub blocks: Vec<[f64; 4]>,
    /// Wall rectangles of one's own, placed in either arena (beside the preset's blocks).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<[f64; 4]>,
    /// Where robots start.
    #[serde(default, skip_serializing_if = "Starts::is_grid")]
    pub starts: Starts,
    /// Uniform scale of all of the above.
    pub scale: f64,
}

/// `arena.starts`: where the robots of tick 0 are placed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Starts {
    /// On a grid of equal cells spread over the base (the paper's setup).
    #[default]
    Grid,
    /// Uniformly at random in `region` (the base if left out), at least `SPAWN_GAP`
    /// apart and clear of every wall, drawn from the run seed's `world.starts` stream.
    Uniform {
        /// The rectangle the robots' centres are drawn in.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<[f64; 4]>,
    },
}

impl Starts {
    /// True for the grid (the preset, left out of a serialised scenario).
    pub fn is_grid(&self) -> bool {
        *self == Starts::Grid
    }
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
