//! Which program wrote an output: the package version and the git commit it was built
//! from (`"unknown"` when built outside a git checkout, e.g. from a source archive).
//!
//! Written beside the results, never inside [`crate::results::TrialResults`]: the results
//! stay a pure function of (scenario, seed), identical across builds that simulate alike.

use serde::{Deserialize, Serialize};

/// The version of the `swarm` packages.
pub const SWARM_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit of the build (`git rev-parse HEAD` at build time), or `"unknown"`.
pub const GIT_COMMIT: &str = env!("SWARM_GIT_COMMIT");

/// The provenance keys every results file and `campaign.json` carry at top level.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// [`SWARM_VERSION`] of the writer.
    pub swarm_version: String,
    /// [`GIT_COMMIT`] of the writer.
    pub git_commit: String,
}

impl Provenance {
    /// This build's.
    pub fn current() -> Self {
        Self { swarm_version: SWARM_VERSION.into(), git_commit: GIT_COMMIT.into() }
    }
}

impl std::fmt::Display for Provenance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "swarm {} (commit {})", self.swarm_version, self.git_commit)
    }
}
