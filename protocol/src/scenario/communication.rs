//! `[communication]`: whose beacons and behavioural windows reach a robot.

use serde::{Deserialize, Serialize};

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

impl Exchange {
    /// Its name in flags, files and tables: `global`, `local`.
    pub fn name(self) -> &'static str {
        match self {
            Exchange::Global => "global",
            Exchange::Local => "local",
        }
    }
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
