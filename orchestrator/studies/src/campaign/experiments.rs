//! The paper's experiments, as lists of (scenario key, scenario) and seeds.
//!
//! A scenario key names a scenario for good: `bases/gpf-open-n5/motor-40`,
//! `d0/lpf-constrained-n10/tr/0.7`, `aapd/gpf-open-n10/tp` (the paper's suppression sum),
//! `aapd/gpf-open-n10/tp/heard` (a normalised suppression),
//! `sizes/heard/local-3/gpf-open-n50/degrading`. Replicates `R` are the seeds `1..=R`
//! (the learning seeds of `Y_M`, `Y_S` start at 1001 and never meet them).

use swarm_protocol::scenario::{
    Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy, Suppression,
};
use swarm_protocol::{Exchange, Scenario};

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
    /// Beyond the paper: AAPD's detection quality against swarm size, for each
    /// suppression variant.
    AapdSizes,
}

impl Experiment {
    /// All of them: the paper's four in its order, then ours.
    pub const ALL: [Experiment; 5] = [
        Experiment::TableBases,
        Experiment::D0Sweep,
        Experiment::AapdDeltas,
        Experiment::AapdCompare,
        Experiment::AapdSizes,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Experiment::TableBases => "table-bases",
            Experiment::D0Sweep => "d0-sweep",
            Experiment::AapdDeltas => "aapd-deltas",
            Experiment::AapdCompare => "aapd-compare",
            Experiment::AapdSizes => "aapd-sizes",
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
        format!("{}-{}-n{}", alg_name(self.algorithm), self.arena.name(), self.robots)
    }

    /// `GPF open N=5`.
    pub fn label(&self) -> String {
        format!("{} {} N={}", alg_name(self.algorithm).to_uppercase(), self.arena.name(), self.robots)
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

/// The normalised suppression that the report sets beside the paper's sum in Fig
/// AAPD_Dets and Table AAPD: the variant that held detection quality flattest across
/// swarm sizes in `aapd-sizes` (docs/CALIBRATION.md has the measurement).
pub const BEST_SUPPRESSION: Suppression = Suppression::Heard;

/// The swarm sizes of `aapd-sizes`.
pub const SIZES: [u32; 4] = [5, 10, 20, 50];

/// `aapd-sizes` under local exchange: the radio ranges `R_c` (m) and the sizes, GPF open.
pub const LOCAL_RANGES: [f64; 2] = [3.0, 5.0];
/// See [`LOCAL_RANGES`].
pub const LOCAL_SIZES: [u32; 2] = [20, 50];

/// The key of an AAPD scenario; the paper's sum keeps the paper's key.
pub fn aapd_key(setup: &Setup, policy: ResolutionPolicy, suppression: Suppression) -> String {
    match suppression {
        Suppression::Sum => format!("aapd/{}/{}", setup.slug(), policy_slug(policy)),
        v => format!("aapd/{}/{}/{}", setup.slug(), policy_slug(policy), v.name()),
    }
}

/// A swarm of `aapd-sizes`: fault-free (false detections) or degrading (deltas).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Condition {
    /// No degradation, AAPD, no resolution: every detection is false.
    FaultFree,
    /// Every coefficient degrading as in the sweep, AAPD with T_P (as Fig AAPD_Dets).
    Degrading,
}

impl Condition {
    /// `fault-free` / `degrading`.
    pub fn slug(self) -> &'static str {
        match self {
            Condition::FaultFree => "fault-free",
            Condition::Degrading => "degrading",
        }
    }
}

/// `global`, or `local-3` for local exchange with `R_c` = 3 m.
pub fn exchange_slug(local_range: Option<f64>) -> String {
    local_range.map_or("global".into(), |r| format!("local-{r}"))
}

/// The key of an `aapd-sizes` scenario.
pub fn sizes_key(
    suppression: Suppression,
    local_range: Option<f64>,
    setup: &Setup,
    condition: Condition,
) -> String {
    format!(
        "sizes/{}/{}/{}/{}",
        suppression.name(),
        exchange_slug(local_range),
        setup.slug(),
        condition.slug()
    )
}

/// The setups of `aapd-sizes` with their exchange: every algorithm and arena at every
/// size of [`SIZES`] under global exchange, then GPF open under local exchange.
pub fn sizes_setups() -> Vec<(Option<f64>, Setup)> {
    let mut v = Vec::new();
    for arena in [ArenaKind::Open, ArenaKind::Constrained] {
        for algorithm in [Algorithm::Gpf, Algorithm::Lpf] {
            for robots in SIZES {
                v.push((None, Setup { algorithm, arena, robots }));
            }
        }
    }
    for r in LOCAL_RANGES {
        for robots in LOCAL_SIZES {
            v.push((Some(r), Setup { algorithm: Algorithm::Gpf, arena: ArenaKind::Open, robots }));
        }
    }
    v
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

fn aapd_entry(
    setup: &Setup,
    duration_s: Option<f64>,
    policy: ResolutionPolicy,
    suppression: Suppression,
) -> Entry {
    let mut scenario = degrading(setup, duration_s, DetectorKind::Aapd, policy);
    scenario.detector.suppression = suppression;
    Entry { key: aapd_key(setup, policy, suppression), scenario }
}

fn sizes_entries(duration_s: Option<f64>) -> Vec<Entry> {
    let mut v = Vec::new();
    for suppression in Suppression::ALL {
        for (local, setup) in sizes_setups() {
            for condition in [Condition::FaultFree, Condition::Degrading] {
                let mut s = match condition {
                    Condition::FaultFree => {
                        let mut s = setup.scenario(duration_s);
                        s.detector.kind = DetectorKind::Aapd;
                        s
                    }
                    Condition::Degrading => {
                        degrading(&setup, duration_s, DetectorKind::Aapd, ResolutionPolicy::Predictive)
                    }
                };
                s.detector.suppression = suppression;
                if let Some(r) = local {
                    s.communication.exchange = Exchange::Local;
                    s.communication.range_m = r;
                }
                v.push(Entry { key: sizes_key(suppression, local, &setup, condition), scenario: s });
            }
        }
    }
    v
}

/// The scenarios `experiments` need, each once (AAPD_Dets' scenarios are Table AAPD's
/// T_P scenarios of GPF, open, N = 10; Table AAPD needs the T_R* half of the d0 sweep).
/// Fig AAPD_Dets and Table AAPD run with the paper's sum and with [`BEST_SUPPRESSION`].
pub fn entries(experiments: &[Experiment], duration_s: Option<f64>) -> Vec<Entry> {
    let mut v = Vec::new();
    let (tp, tr) = (ResolutionPolicy::Predictive, ResolutionPolicy::Reactive);
    for e in experiments {
        match e {
            Experiment::TableBases => v.extend(bases_entries(duration_s)),
            Experiment::D0Sweep => v.extend(d0_entries(duration_s, &[tp, tr])),
            Experiment::AapdDeltas => {
                for suppression in [Suppression::Sum, BEST_SUPPRESSION] {
                    v.push(aapd_entry(&deltas_setup(), duration_s, tp, suppression));
                }
            }
            Experiment::AapdCompare => {
                for suppression in [Suppression::Sum, BEST_SUPPRESSION] {
                    for setup in Setup::all() {
                        v.push(aapd_entry(&setup, duration_s, tp, suppression));
                        v.push(aapd_entry(&setup, duration_s, tr, suppression));
                    }
                }
                v.extend(d0_entries(duration_s, &[tr]));
            }
            Experiment::AapdSizes => v.extend(sizes_entries(duration_s)),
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

/// The canonical order of experiments, each once.
pub fn canonical(experiments: &[Experiment]) -> Vec<Experiment> {
    Experiment::ALL.into_iter().filter(|e| experiments.contains(e)).collect()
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
        assert_eq!(entries(&[Experiment::AapdDeltas], None).len(), 2);
        // 24 AAPD scenarios per suppression plus the 108 T_R* scenarios of the sweep.
        assert_eq!(entries(&[Experiment::AapdCompare], None).len(), 2 * 24 + 108);
        // 3 variants x (16 global + 4 local setups) x 2 conditions.
        assert_eq!(entries(&[Experiment::AapdSizes], None).len(), 120);
        let all = entries(&Experiment::ALL, None);
        assert_eq!(all.len(), 84 + 216 + 48 + 120);
        for e in &all {
            e.scenario.validate().unwrap_or_else(|err| panic!("{}: {err:?}", e.key));
        }
        let j = jobs(&Experiment::ALL, 10, None);
        assert_eq!(j.len(), 4680);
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
        assert_eq!(s.detector.suppression, Suppression::Sum);
        let s = get("aapd/gpf-open-n10/tp/heard");
        assert_eq!(s.detector.suppression, Suppression::Heard);
        let s = get("sizes/swarm/local-3/gpf-open-n50/fault-free");
        assert_eq!((s.trial.robots, s.detector.kind), (50, DetectorKind::Aapd));
        assert_eq!((s.communication.exchange, s.communication.range_m), (Exchange::Local, 3.0));
        assert_eq!((s.degradation.faults, s.resolution.policy), (FaultModel::None, ResolutionPolicy::None));
        let s = get("sizes/sum/global/lpf-constrained-n5/degrading");
        assert_eq!((s.trial.algorithm, s.trial.arena), (Algorithm::Lpf, ArenaKind::Constrained));
        assert_eq!(
            (s.resolution.policy, s.communication.exchange),
            (ResolutionPolicy::Predictive, Exchange::Global)
        );
    }
}
