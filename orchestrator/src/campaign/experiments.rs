//! The paper's experiments, as lists of (scenario key, scenario) and seeds.
//!
//! A scenario key names a scenario for good: `bases/gpf-open-n5/motor-40`,
//! `d0/lpf-constrained-n10/tr/0.7`, `aapd/gpf-open-n10/tp`. Replicates `R` are the seeds
//! `1..=R` (the learning seeds of `Y_M`, `Y_S` start at 1001 and never meet them).

use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy};
use swarm_protocol::Scenario;

/// One of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Experiment {
    /// Table Bases: unchecked faults, no detection.
    TableBases,
    /// Fig PFDDRAnalysis: the ideal detector swept over d0 with T_P* and T_R*.
    D0Sweep,
    /// Fig AAPD_Dets: the deltas of AAPD's detections, N = 10, GPF, open.
    AapdDeltas,
    /// Fig AAPDAnalysis, Table AAPD: AAPD with T_P and T_R against the best T_R*.
    AapdCompare,
}

impl Experiment {
    /// All four, in the paper's order.
    pub const ALL: [Experiment; 4] =
        [Experiment::TableBases, Experiment::D0Sweep, Experiment::AapdDeltas, Experiment::AapdCompare];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Experiment::TableBases => "table-bases",
            Experiment::D0Sweep => "d0-sweep",
            Experiment::AapdDeltas => "aapd-deltas",
            Experiment::AapdCompare => "aapd-compare",
        }
    }

    /// The experiment of a command-line name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == s)
    }
}

/// Algorithm, arena and swarm size: one column of the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Setup {
    /// GPF or LPF.
    pub algorithm: Algorithm,
    /// Open or constrained.
    pub arena: ArenaKind,
    /// N.
    pub robots: u32,
}

impl Setup {
    /// The twelve setups in the paper's column order: open GPF 5, 10, 20, open LPF 5, 10,
    /// 20, then the same in the constrained arena.
    pub fn all() -> Vec<Setup> {
        let mut v = Vec::new();
        for arena in [ArenaKind::Open, ArenaKind::Constrained] {
            for algorithm in [Algorithm::Gpf, Algorithm::Lpf] {
                for robots in [5, 10, 20] {
                    v.push(Setup { algorithm, arena, robots });
                }
            }
        }
        v
    }

    /// `gpf-open-n5`.
    pub fn slug(&self) -> String {
        format!("{}-{}-n{}", alg_name(self.algorithm), arena_name(self.arena), self.robots)
    }

    /// `GPF open N=5`.
    pub fn label(&self) -> String {
        format!("{} {} N={}", alg_name(self.algorithm).to_uppercase(), arena_name(self.arena), self.robots)
    }

    fn scenario(&self, duration_s: Option<f64>) -> Scenario {
        let mut s = Scenario::default();
        s.trial.algorithm = self.algorithm;
        s.trial.arena = self.arena;
        s.trial.robots = self.robots;
        if let Some(d) = duration_s {
            s.trial.duration_s = d;
        }
        s.degradation.faults = FaultModel::None;
        s.detector.kind = DetectorKind::None;
        s.resolution.policy = ResolutionPolicy::None;
        s
    }
}

/// `gpf` / `lpf`.
pub fn alg_name(a: Algorithm) -> &'static str {
    match a {
        Algorithm::Gpf => "gpf",
        Algorithm::Lpf => "lpf",
    }
}

/// `open` / `constrained`.
pub fn arena_name(a: ArenaKind) -> &'static str {
    match a {
        ArenaKind::Open => "open",
        ArenaKind::Constrained => "constrained",
    }
}

/// Table Bases' fault rows: `none`, then motor and sensor at 20, 40, 60 % of the swarm.
pub const BASES_FAULTS: [&str; 7] =
    ["none", "motor-20", "motor-40", "motor-60", "sensor-20", "sensor-40", "sensor-60"];

/// The afflicted coefficients' per-second drop probability of Table Bases.
pub const BASES_P: f64 = 0.33;

/// The per-coefficient probability range of the d0 sweep and the AAPD experiments.
pub const ALL_P: (f64, f64) = (0.01, 0.15);

/// The d0 values of the sweep: 0.1, 0.2, ..., 0.9.
pub fn d0_values() -> Vec<f64> {
    (1..=9).map(|i| i as f64 / 10.0).collect()
}

/// `tp` or `tr`.
pub fn policy_slug(p: ResolutionPolicy) -> &'static str {
    match p {
        ResolutionPolicy::Predictive => "tp",
        ResolutionPolicy::Reactive => "tr",
        ResolutionPolicy::None => "none",
    }
}

/// The key of a Table Bases cell.
pub fn bases_key(setup: &Setup, faults: &str) -> String {
    format!("bases/{}/{faults}", setup.slug())
}

/// The key of a d0-sweep scenario.
pub fn d0_key(setup: &Setup, policy: ResolutionPolicy, d0: f64) -> String {
    format!("d0/{}/{}/{d0:.1}", setup.slug(), policy_slug(policy))
}

/// The key of an AAPD scenario.
pub fn aapd_key(setup: &Setup, policy: ResolutionPolicy) -> String {
    format!("aapd/{}/{}", setup.slug(), policy_slug(policy))
}

/// The setup of Fig AAPD_Dets.
pub fn deltas_setup() -> Setup {
    Setup { algorithm: Algorithm::Gpf, arena: ArenaKind::Open, robots: 10 }
}

/// One scenario of a campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Its key.
    pub key: String,
    /// The scenario.
    pub scenario: Scenario,
}

fn bases_entries(duration_s: Option<f64>) -> Vec<Entry> {
    let mut v = Vec::new();
    for setup in Setup::all() {
        for faults in BASES_FAULTS {
            let mut s = setup.scenario(duration_s);
            s.degradation.faults = match faults.split_once('-') {
                None => FaultModel::None,
                Some((kind, pct)) => {
                    let share = pct.parse::<f64>().expect("a percentage") / 100.0;
                    if kind == "motor" {
                        FaultModel::Motor { share, p: BASES_P }
                    } else {
                        FaultModel::Sensor { share, p: BASES_P }
                    }
                }
            };
            v.push(Entry { key: bases_key(&setup, faults), scenario: s });
        }
    }
    v
}

fn degrading(
    setup: &Setup,
    duration_s: Option<f64>,
    detector: DetectorKind,
    policy: ResolutionPolicy,
) -> Scenario {
    let mut s = setup.scenario(duration_s);
    s.degradation.faults = FaultModel::All { p_min: ALL_P.0, p_max: ALL_P.1 };
    s.detector.kind = detector;
    s.resolution.policy = policy;
    s
}

fn d0_entries(duration_s: Option<f64>, policies: &[ResolutionPolicy]) -> Vec<Entry> {
    let mut v = Vec::new();
    for setup in Setup::all() {
        for &policy in policies {
            for d0 in d0_values() {
                let mut s = degrading(&setup, duration_s, DetectorKind::Ideal, policy);
                s.detector.d0 = d0;
                v.push(Entry { key: d0_key(&setup, policy, d0), scenario: s });
            }
        }
    }
    v
}

fn aapd_entry(setup: &Setup, duration_s: Option<f64>, policy: ResolutionPolicy) -> Entry {
    Entry { key: aapd_key(setup, policy), scenario: degrading(setup, duration_s, DetectorKind::Aapd, policy) }
}

/// The scenarios `experiments` need, each once (AAPD_Dets' scenario is Table AAPD's
/// T_P scenario of GPF, open, N = 10; Table AAPD needs the T_R* half of the d0 sweep).
pub fn entries(experiments: &[Experiment], duration_s: Option<f64>) -> Vec<Entry> {
    let mut v = Vec::new();
    let (tp, tr) = (ResolutionPolicy::Predictive, ResolutionPolicy::Reactive);
    for e in experiments {
        match e {
            Experiment::TableBases => v.extend(bases_entries(duration_s)),
            Experiment::D0Sweep => v.extend(d0_entries(duration_s, &[tp, tr])),
            Experiment::AapdDeltas => v.push(aapd_entry(&deltas_setup(), duration_s, tp)),
            Experiment::AapdCompare => {
                for setup in Setup::all() {
                    v.push(aapd_entry(&setup, duration_s, tp));
                    v.push(aapd_entry(&setup, duration_s, tr));
                }
                v.extend(d0_entries(duration_s, &[tr]));
            }
        }
    }
    let mut seen = std::collections::HashSet::new();
    v.retain(|e| seen.insert(e.key.clone()));
    v
}

/// One trial of a campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The scenario key.
    pub key: String,
    /// The seed.
    pub seed: u64,
    /// The scenario.
    pub scenario: Scenario,
}

/// Every trial of `experiments` with seeds `1..=replicates`, in a canonical order (by key,
/// then seed) that shards slice.
pub fn jobs(experiments: &[Experiment], replicates: u64, duration_s: Option<f64>) -> Vec<Job> {
    let mut entries = entries(experiments, duration_s);
    entries.sort_by(|a, b| a.key.cmp(&b.key));
    let mut v = Vec::new();
    for e in entries {
        for seed in 1..=replicates {
            v.push(Job { key: e.key.clone(), seed, scenario: e.scenario.clone() });
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_campaign_has_the_papers_size_and_valid_scenarios() {
        assert_eq!(entries(&[Experiment::TableBases], None).len(), 84);
        assert_eq!(entries(&[Experiment::D0Sweep], None).len(), 216);
        assert_eq!(entries(&[Experiment::AapdDeltas], None).len(), 1);
        // 24 AAPD scenarios plus the 108 T_R* scenarios of the sweep.
        assert_eq!(entries(&[Experiment::AapdCompare], None).len(), 24 + 108);
        let all = entries(&Experiment::ALL, None);
        assert_eq!(all.len(), 84 + 216 + 24);
        for e in &all {
            e.scenario.validate().unwrap_or_else(|err| panic!("{}: {err:?}", e.key));
        }
        let j = jobs(&Experiment::ALL, 10, None);
        assert_eq!(j.len(), 3240);
        assert!(j.iter().all(|j| (1..=10).contains(&j.seed)));
    }

    #[test]
    fn keys_say_what_they_run() {
        let all = entries(&Experiment::ALL, Some(60.0));
        let get = |k: &str| &all.iter().find(|e| e.key == k).unwrap().scenario;
        let s = get("bases/lpf-constrained-n20/sensor-60");
        assert_eq!(s.degradation.faults, FaultModel::Sensor { share: 0.6, p: 0.33 });
        assert_eq!(s.trial.duration_s, 60.0);
        let s = get("d0/gpf-open-n10/tr/0.7");
        assert_eq!(
            (s.detector.kind, s.detector.d0, s.resolution.policy),
            (DetectorKind::Ideal, 0.7, ResolutionPolicy::Reactive)
        );
        let s = get("aapd/gpf-open-n10/tp");
        assert_eq!(
            (s.detector.kind, s.resolution.policy),
            (DetectorKind::Aapd, ResolutionPolicy::Predictive)
        );
        assert_eq!(s.degradation.faults, FaultModel::All { p_min: 0.01, p_max: 0.15 });
    }
}
