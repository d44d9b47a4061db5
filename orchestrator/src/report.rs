//! What a run gives back: the deterministic [`TrialResults`] and, apart, what only the
//! multi-process transport measures (wall-clock time, wake-ups, deaths, shared memory).

use serde::{Deserialize, Serialize};

use crate::ipc::Communication;
use crate::provenance::Provenance;
use crate::results::TrialResults;

/// A report as written: the provenance keys first, at top level (reading a report back
/// ignores them).
#[derive(Serialize)]
struct Written<'a> {
    #[serde(flatten)]
    provenance: Provenance,
    #[serde(flatten)]
    report: &'a RunReport,
}

/// One run's report, as `swarm run --out` writes it.
///
/// The file opens with the writer's [`Provenance`] (`swarm_version`, `git_commit`); the
/// results follow and are a pure function of (scenario, seed), so they compare equal
/// across transports; the `communication` section, written after them, exists for ipc
/// runs only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The trial's results.
    #[serde(flatten)]
    pub results: TrialResults,
    /// ipc runs only: communication load, deaths, refused peer messages.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub communication: Option<Communication>,
}

impl RunReport {
    /// A report of results alone (an in-process run).
    pub fn of(results: TrialResults) -> Self {
        Self { results, communication: None }
    }

    /// The report as pretty JSON (the bytes `--out` writes): this build's provenance,
    /// then the results as [`TrialResults::to_json`] has them, then `communication`.
    pub fn to_json(&self) -> String {
        let written = Written { provenance: Provenance::current(), report: self };
        let mut s = serde_json::to_string_pretty(&written).expect("reports serialise");
        s.push('\n');
        s
    }
}
