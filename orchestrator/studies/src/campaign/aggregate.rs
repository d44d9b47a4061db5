//! From raw trials to the paper's statistics: every slot of every replicate pooled, then
//! the median ("median resources per robot", docs/spec/READING.md).

use swarm_protocol::scenario::{ResolutionPolicy, Suppression};

use super::experiments::{
    aapd_key, bases_key, d0_key, d0_values, deltas_setup, sizes_key, sizes_setups, Condition, Experiment,
    Setup, BASES_FAULTS, BEST_SUPPRESSION,
};
use super::stats::pct;
use super::store::Rows;
use swarm_orchestrator::results::median;

/// A Table Bases cell: pooled medians of normal (`R`) and afflicted (`R*`) slots.
#[derive(Clone, Debug, PartialEq)]
pub struct BasesCell {
    /// Index into [`BASES_FAULTS`].
    pub faults: usize,
    /// Index into [`Setup::all`].
    pub setup: usize,
    /// `R`.
    pub r: Option<f64>,
    /// `R*`.
    pub r_star: Option<f64>,
    /// Median swarm total.
    pub total: Option<f64>,
    /// Trials pooled.
    pub trials: usize,
}

/// A d0-sweep point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Index into [`Setup::all`].
    pub setup: usize,
    /// T_P* or T_R*.
    pub predictive: bool,
    /// d0.
    pub d0: f64,
    /// Pooled median resources per robot.
    pub median: Option<f64>,
    /// Median swarm total.
    pub total: Option<f64>,
    /// Trials pooled.
    pub trials: usize,
}

/// Fig AAPD_Dets.
#[derive(Clone, Debug, PartialEq)]
pub struct Deltas {
    /// Every motor detection's delta.
    pub motor: Vec<f64>,
    /// Every sensor detection's delta.
    pub sensor: Vec<f64>,
    /// Detections with the blamed coefficient still >= the false-detection line.
    pub false_detections: u64,
    /// Trials pooled.
    pub trials: usize,
}

/// A Table AAPD column: T_P, T_R and the best T_R* of one setup.
#[derive(Clone, Debug, PartialEq)]
pub struct AapdRow {
    /// Index into [`Setup::all`].
    pub setup: usize,
    /// T_P's pooled median.
    pub tp: Option<f64>,
    /// T_R's pooled median.
    pub tr: Option<f64>,
    /// The best T_R* of the sweep, and its d0.
    pub best_tr_star: Option<(f64, f64)>,
    /// % of T_P over T_R.
    pub vs_tr: Option<f64>,
    /// % of T_P over the best T_R*.
    pub vs_tr_star: Option<f64>,
    /// Trials pooled (T_P + T_R).
    pub trials: usize,
}

/// One swarm of `aapd-sizes`: a suppression variant, an exchange, a setup; the deltas of
/// its degrading trials and the false detections of its fault-free ones.
#[derive(Clone, Debug, PartialEq)]
pub struct SizesCell {
    /// The suppression variant.
    pub suppression: Suppression,
    /// `R_c` under local exchange; `None` for global.
    pub local_range: Option<f64>,
    /// Algorithm, arena, N.
    pub setup: Setup,
    /// Degrading swarms with T_P: every motor detection's delta.
    pub motor: Vec<f64>,
    /// Degrading swarms with T_P: every sensor detection's delta.
    pub sensor: Vec<f64>,
    /// Fault-free swarms: detections (all false).
    pub false_detections: u64,
    /// Fault-free swarms: robot-hours observed.
    pub robot_hours: f64,
    /// Trials pooled (fault-free + degrading).
    pub trials: usize,
}

impl SizesCell {
    /// Fault-free detections per 10 robot-hours; `None` before any trial.
    pub fn false_per_10_robot_hours(&self) -> Option<f64> {
        (self.robot_hours > 0.0).then(|| 10.0 * self.false_detections as f64 / self.robot_hours)
    }
}

/// Everything a report needs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Aggregate {
    /// The campaign's experiments.
    pub experiments: Vec<Experiment>,
    /// Replicates per scenario.
    pub replicates: u64,
    /// Expected trials with no row.
    pub missing: usize,
    /// Table Bases (if run).
    pub bases: Vec<BasesCell>,
    /// The d0 sweep (T_P* and T_R* if the sweep ran; T_R* only for aapd-compare).
    pub sweep: Vec<SweepPoint>,
    /// Fig AAPD_Dets (if run), the paper's suppression sum.
    pub deltas: Option<Deltas>,
    /// Table AAPD (if run), the paper's suppression sum.
    pub aapd: Vec<AapdRow>,
    /// Fig AAPD_Dets with [`BEST_SUPPRESSION`].
    pub deltas_best: Option<Deltas>,
    /// Table AAPD with [`BEST_SUPPRESSION`].
    pub aapd_best: Vec<AapdRow>,
    /// `aapd-sizes` (if run), in the order of [`Suppression::ALL`] then [`sizes_setups`].
    pub sizes: Vec<SizesCell>,
}

impl Aggregate {
    /// The same aggregate with the [`BEST_SUPPRESSION`] results in place of the paper's
    /// (to check the paper's claims against them).
    pub fn with_best_suppression(&self) -> Aggregate {
        Aggregate { deltas: self.deltas_best.clone(), aapd: self.aapd_best.clone(), ..self.clone() }
    }
}

/// The resources of one scenario's trials, pooled over its replicates.
struct Pool {
    normal: Vec<u32>,
    faulty: Vec<u32>,
    totals: Vec<u32>,
    trials: usize,
}

impl Pool {
    fn all(&self) -> Vec<u32> {
        let mut v = self.normal.clone();
        v.extend(&self.faulty);
        v
    }
    fn total(&self) -> Option<f64> {
        median(&self.totals)
    }
}

/// The trials on record for seeds `1..=replicates`, counting the expected ones that are
/// missing as they are looked up.
struct Pooling<'a> {
    rows: &'a Rows,
    replicates: u64,
    missing: std::cell::Cell<usize>,
}

impl Pooling<'_> {
    /// The resources of `key`'s trials: normal and afflicted slots apart.
    fn pool(&self, key: &str) -> Pool {
        let mut p = Pool { normal: vec![], faulty: vec![], totals: vec![], trials: 0 };
        for seed in 1..=self.replicates {
            let Some(row) = self.rows.get(&(key.to_string(), seed)) else {
                self.missing.set(self.missing.get() + 1);
                continue;
            };
            p.trials += 1;
            p.totals.push(row.total_resources);
            for (r, a) in row.resources.iter().zip(&row.afflicted) {
                if *a {
                    p.faulty.push(*r)
                } else {
                    p.normal.push(*r)
                }
            }
        }
        p
    }

    /// The deltas at detection of `key`'s trials, and their false detections.
    fn deltas(&self, key: &str) -> Deltas {
        let mut d = Deltas { motor: vec![], sensor: vec![], false_detections: 0, trials: 0 };
        for seed in 1..=self.replicates {
            match self.rows.get(&(key.to_string(), seed)) {
                Some(row) => {
                    d.trials += 1;
                    d.motor.extend(&row.motor_deltas);
                    d.sensor.extend(&row.sensor_deltas);
                    d.false_detections += row.counts[1];
                }
                None => self.missing.set(self.missing.get() + 1),
            }
        }
        d
    }
}

/// Aggregates `rows` for `experiments` with seeds `1..=replicates` of `duration_s`.
pub fn aggregate(rows: &Rows, experiments: &[Experiment], replicates: u64, duration_s: f64) -> Aggregate {
    let pooling = Pooling { rows, replicates, missing: std::cell::Cell::new(0) };
    let mut agg = Aggregate { experiments: experiments.to_vec(), replicates, ..Default::default() };
    let has = |e| experiments.contains(&e);
    if has(Experiment::TableBases) {
        agg.bases = bases_cells(&pooling);
    }
    let sweep_policies: &[bool] = if has(Experiment::D0Sweep) {
        &[true, false]
    } else if has(Experiment::AapdCompare) {
        &[false]
    } else {
        &[]
    };
    agg.sweep = sweep_points(&pooling, sweep_policies);
    if has(Experiment::AapdDeltas) {
        let key = |v| aapd_key(&deltas_setup(), ResolutionPolicy::Predictive, v);
        agg.deltas = Some(pooling.deltas(&key(Suppression::Sum)));
        agg.deltas_best = Some(pooling.deltas(&key(BEST_SUPPRESSION)));
    }
    if has(Experiment::AapdCompare) {
        agg.aapd = aapd_rows(&pooling, &agg.sweep, Suppression::Sum);
        agg.aapd_best = aapd_rows(&pooling, &agg.sweep, BEST_SUPPRESSION);
    }
    if has(Experiment::AapdSizes) {
        agg.sizes = sizes_cells(&pooling, duration_s);
    }
    agg.missing = pooling.missing.get();
    agg
}

/// Table Bases: `R` and `R*` per fault level and setup.
fn bases_cells(pooling: &Pooling) -> Vec<BasesCell> {
    let mut out = Vec::new();
    for (fi, faults) in BASES_FAULTS.iter().enumerate() {
        for (si, setup) in Setup::all().iter().enumerate() {
            let p = pooling.pool(&bases_key(setup, faults));
            out.push(BasesCell {
                faults: fi,
                setup: si,
                r: median(&p.normal),
                r_star: median(&p.faulty),
                total: p.total(),
                trials: p.trials,
            });
        }
    }
    out
}

/// The d0 sweep of the ideal detector, for T_P* (`true`) and T_R* (`false`) as asked.
fn sweep_points(pooling: &Pooling, policies: &[bool]) -> Vec<SweepPoint> {
    let mut out = Vec::new();
    for (si, setup) in Setup::all().iter().enumerate() {
        for &predictive in policies {
            let policy = if predictive { ResolutionPolicy::Predictive } else { ResolutionPolicy::Reactive };
            for d0 in d0_values() {
                let p = pooling.pool(&d0_key(setup, policy, d0));
                out.push(SweepPoint {
                    setup: si,
                    predictive,
                    d0,
                    median: median(&p.all()),
                    total: p.total(),
                    trials: p.trials,
                });
            }
        }
    }
    out
}

/// Table AAPD with `suppression`: T_P and T_R per setup against the best T_R* of `sweep`.
fn aapd_rows(pooling: &Pooling, sweep: &[SweepPoint], suppression: Suppression) -> Vec<AapdRow> {
    let tr_star: Vec<&SweepPoint> = sweep.iter().filter(|p| !p.predictive).collect();
    let mut rows = Vec::new();
    for (si, setup) in Setup::all().iter().enumerate() {
        let tp = pooling.pool(&aapd_key(setup, ResolutionPolicy::Predictive, suppression));
        let tr = pooling.pool(&aapd_key(setup, ResolutionPolicy::Reactive, suppression));
        // the highest T_R* median; the lowest d0 among ties
        let best = tr_star.iter().filter(|p| p.setup == si).filter_map(|p| p.median.map(|m| (m, p.d0))).fold(
            None,
            |best: Option<(f64, f64)>, c| match best {
                Some(b) if b.0 >= c.0 => Some(b),
                _ => Some(c),
            },
        );
        let (tpm, trm) = (median(&tp.all()), median(&tr.all()));
        rows.push(AapdRow {
            setup: si,
            tp: tpm,
            tr: trm,
            best_tr_star: best,
            vs_tr: tpm.zip(trm).and_then(|(a, b)| pct(a, b)),
            vs_tr_star: tpm.zip(best).and_then(|(a, b)| pct(a, b.0)),
            trials: tp.trials + tr.trials,
        });
    }
    rows
}

/// `aapd-sizes`: per suppression variant, exchange and setup, the deltas of degrading
/// swarms and the false detections of fault-free ones.
fn sizes_cells(pooling: &Pooling, duration_s: f64) -> Vec<SizesCell> {
    let mut out = Vec::new();
    for suppression in Suppression::ALL {
        for (local_range, setup) in sizes_setups() {
            let key = |c| sizes_key(suppression, local_range, &setup, c);
            let degrading = pooling.deltas(&key(Condition::Degrading));
            let fault_free = pooling.deltas(&key(Condition::FaultFree));
            let hours = f64::from(setup.robots) * duration_s / 3600.0;
            out.push(SizesCell {
                suppression,
                local_range,
                setup,
                motor: degrading.motor,
                sensor: degrading.sensor,
                false_detections: fault_free.false_detections,
                robot_hours: fault_free.trials as f64 * hours,
                trials: degrading.trials + fault_free.trials,
            });
        }
    }
    out
}
