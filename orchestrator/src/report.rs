//! What a run gives back: the deterministic [`TrialResults`] and, apart, what only the
//! multi-process transport measures (wall-clock time, wake-ups, deaths, shared memory).

use serde::{Deserialize, Serialize};

use crate::ipc::Communication;
use crate::results::TrialResults;

/// One run's report, as `swarm run --out` writes it.
///
/// The results come first and are a pure function of (scenario, seed), so they compare
/// equal across transports; the `communication` section, written after them, exists for
/// ipc runs only.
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

    /// The report as pretty JSON (the bytes `--out` writes). Without a `communication`
    /// section these are exactly [`TrialResults::to_json`]'s.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("reports serialise");
        s.push('\n');
        s
    }
}
