//! Why a world could not be built.

/// Why a world could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum WorldError {
    /// The scenario's robots do not fit in the base.
    BaseTooSmall {
        /// Robots asked for.
        robots: u32,
        /// Robots that fit at the minimum spacing.
        fits: u32,
    },
    /// Uniform starts found no free spot in their region for every robot.
    StartRegionFull {
        /// Robots asked for.
        robots: u32,
        /// Robots placed before the region was full.
        placed: u32,
    },
}

impl std::fmt::Display for WorldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldError::BaseTooSmall { robots, fits } => write!(
                f,
                "invalid value for `trial.robots`: got {robots}; accepted: at most {fits} robots fit in the base of this arena (raise arena.scale or arena.base_height)"
            ),
            WorldError::StartRegionFull { robots, placed } => write!(
                f,
                "invalid value for `trial.robots`: got {robots}; accepted: at most {placed} robots found room drawn at random in arena.starts (enlarge its region, or clear it of walls)"
            ),
        }
    }
}

impl std::error::Error for WorldError {}
