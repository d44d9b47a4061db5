//! From raw trials to the paper's statistics: every slot of every replicate pooled, then
//! the median ("median resources per robot", docs/spec/READING.md).

use swarm_protocol::scenario::{ResolutionPolicy, Suppression};

use super::experiments::{
    self, aapd_key, bases_key, d0_key, d0_values, deltas_setup, sizes_key, sizes_setups, Condition,
    Experiment, Setup, BASES_FAULTS, BEST_SUPPRESSION,
};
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

/// Quartiles of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub count: usize,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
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

/// The percentage by which `a` exceeds `b`; `None` when `b` is 0.
pub fn pct(a: f64, b: f64) -> Option<f64> {
    (b != 0.0).then(|| (a - b) / b * 100.0)
}

/// The median of `values` (`None` if empty), as [`summary`] takes it.
pub fn median_f64(values: &[f64]) -> Option<f64> {
    summary(values).map(|s| s.median)
}

/// Quartiles by linear interpolation between order statistics.
pub fn summary(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
    };
    Some(Summary { count: v.len(), q1: q(0.25), median: q(0.5), q3: q(0.75) })
}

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

/// Aggregates `rows` for `experiments` with seeds `1..=replicates` of `duration_s`.
pub fn aggregate(rows: &Rows, experiments: &[Experiment], replicates: u64, duration_s: f64) -> Aggregate {
    let missing = std::cell::Cell::new(0usize);
    let pool = |key: &str| {
        let mut p = Pool { normal: vec![], faulty: vec![], totals: vec![], trials: 0 };
        for seed in 1..=replicates {
            let Some(row) = rows.get(&(key.to_string(), seed)) else {
                missing.set(missing.get() + 1);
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
    };
    let setups = Setup::all();
    let mut agg = Aggregate { experiments: experiments.to_vec(), replicates, ..Default::default() };
    let deltas = |key: &str| {
        let mut d = Deltas { motor: vec![], sensor: vec![], false_detections: 0, trials: 0 };
        for seed in 1..=replicates {
            match rows.get(&(key.to_string(), seed)) {
                Some(row) => {
                    d.trials += 1;
                    d.motor.extend(&row.motor_deltas);
                    d.sensor.extend(&row.sensor_deltas);
                    d.false_detections += row.counts[1];
                }
                None => missing.set(missing.get() + 1),
            }
        }
        d
    };
    let has = |e| experiments.contains(&e);
    if has(Experiment::TableBases) {
        for (fi, faults) in BASES_FAULTS.iter().enumerate() {
            for (si, setup) in setups.iter().enumerate() {
                let p = pool(&bases_key(setup, faults));
                agg.bases.push(BasesCell {
                    faults: fi,
                    setup: si,
                    r: median(&p.normal),
                    r_star: median(&p.faulty),
                    total: p.total(),
                    trials: p.trials,
                });
            }
        }
    }
    let sweep_policies: &[bool] = if has(Experiment::D0Sweep) {
        &[true, false]
    } else if has(Experiment::AapdCompare) {
        &[false]
    } else {
        &[]
    };
    for (si, setup) in setups.iter().enumerate() {
        for &predictive in sweep_policies {
            let policy = if predictive { ResolutionPolicy::Predictive } else { ResolutionPolicy::Reactive };
            for d0 in d0_values() {
                let p = pool(&d0_key(setup, policy, d0));
                agg.sweep.push(SweepPoint {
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
    if has(Experiment::AapdDeltas) {
        let key = |v| aapd_key(&deltas_setup(), ResolutionPolicy::Predictive, v);
        agg.deltas = Some(deltas(&key(Suppression::Sum)));
        agg.deltas_best = Some(deltas(&key(BEST_SUPPRESSION)));
    }
    if has(Experiment::AapdCompare) {
        let tr_star: Vec<&SweepPoint> = agg.sweep.iter().filter(|p| !p.predictive).collect();
        for (suppression, rows) in [(Suppression::Sum, &mut agg.aapd), (BEST_SUPPRESSION, &mut agg.aapd_best)]
        {
            for (si, setup) in setups.iter().enumerate() {
                let tp = pool(&aapd_key(setup, ResolutionPolicy::Predictive, suppression));
                let tr = pool(&aapd_key(setup, ResolutionPolicy::Reactive, suppression));
                let best = tr_star
                    .iter()
                    .filter(|p| p.setup == si)
                    .filter_map(|p| p.median.map(|m| (m, p.d0)))
                    .fold(None, |best: Option<(f64, f64)>, c| match best {
                        Some(b) if b.0 >= c.0 => Some(b),
                        _ => Some(c),
                    });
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
        }
    }
    if has(Experiment::AapdSizes) {
        for suppression in Suppression::ALL {
            for (local_range, setup) in sizes_setups() {
                let key = |c| sizes_key(suppression, local_range, &setup, c);
                let degrading = deltas(&key(Condition::Degrading));
                let fault_free = deltas(&key(Condition::FaultFree));
                let hours = f64::from(setup.robots) * duration_s / 3600.0;
                agg.sizes.push(SizesCell {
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
    }
    agg.missing = missing.get();
    agg
}

/// The experiment list the aggregate covers, by name.
pub fn names(experiments: &[Experiment]) -> String {
    experiments.iter().map(|e| e.name()).collect::<Vec<_>>().join(", ")
}

/// A number as the tables print it: `7.5`, `10`, `-` for none.
pub fn num(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{}", (v * 100.0).round() / 100.0))
}

/// A percentage as Table AAPD prints it: `+64`, `-6`, `--` for none.
pub fn pct_cell(v: Option<f64>) -> String {
    match v {
        None => "--".into(),
        Some(v) => {
            let r = v.round();
            if r == 0.0 {
                "0".into()
            } else if r > 0.0 {
                format!("+{r}")
            } else {
                format!("{r}")
            }
        }
    }
}

/// `(R, R*)` of the paper for a Table Bases cell.
pub fn paper_bases(faults: usize, setup: usize) -> (f64, Option<f64>) {
    super::paper::TABLE_BASES[faults][setup]
}

fn deltas_table(d: &Deltas) -> (String, String) {
    let mut csv = String::from("kind,detections,q1,median,q3,paper_median\n");
    let mut md = String::from("| kind | detections | ours: median delta | IQR | the paper's median |\n| --- | ---: | ---: | --- | ---: |\n");
    for (kind, v, paper) in [
        ("motor", &d.motor, super::paper::MEDIAN_DELTA_MOTOR),
        ("sensor", &d.sensor, super::paper::MEDIAN_DELTA_SENSOR),
    ] {
        match summary(v) {
            Some(s) => {
                csv += &format!("{kind},{},{:.3},{:.3},{:.3},{paper}\n", s.count, s.q1, s.median, s.q3);
                md += &format!(
                    "| {kind} | {} | {:.2} | [{:.2}, {:.2}] | {paper} |\n",
                    s.count, s.median, s.q1, s.q3
                );
            }
            None => {
                csv += &format!("{kind},0,-,-,-,{paper}\n");
                md += &format!("| {kind} | 0 | - | - | {paper} |\n");
            }
        }
    }
    md += &format!("\n{} trials; {} false detections.\n\n", d.trials, d.false_detections);
    (csv, md)
}

fn aapd_table(rows: &[AapdRow]) -> (String, String) {
    let setups = Setup::all();
    let mut csv = String::from("algorithm,arena,robots,median_T_P,median_T_R,best_T_R_star,best_d0,ours_vs_T_R_pct,paper_vs_T_R_pct,ours_vs_best_T_R_star_pct,paper_vs_best_T_R_star_pct,trials\n");
    let mut md = String::from("Median resources per robot with AAPD, and the % difference of T_P's median against T_R's and the best T_R*'s: ours / the paper's. The best T_R* is the sweep's highest T_R* median of the setup (the lowest d0 among ties); a % of a zero median is undefined (--).\n\n| setup | T_P | T_R | best T_R* (d0) | T_P vs T_R | T_P vs best T_R* |\n| --- | ---: | ---: | ---: | ---: | ---: |\n");
    for a in rows {
        let s = &setups[a.setup];
        let (ptr, pstar) = super::paper::table_aapd(a.setup);
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            experiments::alg_name(s.algorithm),
            experiments::arena_name(s.arena),
            s.robots,
            num(a.tp),
            num(a.tr),
            num(a.best_tr_star.map(|b| b.0)),
            a.best_tr_star.map_or("-".into(), |b| format!("{:.1}", b.1)),
            pct_cell(a.vs_tr),
            pct_cell(ptr),
            pct_cell(a.vs_tr_star),
            pct_cell(pstar),
            a.trials
        );
        md += &format!(
            "| {} | {} | {} | {} | {} / {} | {} / {} |\n",
            s.label(),
            num(a.tp),
            num(a.tr),
            a.best_tr_star.map_or("-".into(), |b| format!("{} ({:.1})", num(Some(b.0)), b.1)),
            pct_cell(a.vs_tr),
            pct_cell(ptr),
            pct_cell(a.vs_tr_star),
            pct_cell(pstar)
        );
    }
    (csv, md + "\n")
}

fn sizes_table(cells: &[SizesCell]) -> (String, String) {
    let mut csv = String::from("suppression,exchange,algorithm,arena,robots,motor_detections,motor_q1,motor_median,motor_q3,sensor_detections,sensor_q1,sensor_median,sensor_q3,fault_free_detections,fault_free_robot_hours,false_per_10_robot_hours,trials\n");
    let quartiles = |v: &[f64]| match summary(v) {
        Some(s) => format!("{},{:.3},{:.3},{:.3}", s.count, s.q1, s.median, s.q3),
        None => "0,-,-,-".into(),
    };
    let med = |v: &[f64]| median_f64(v).map_or("-".into(), |m| format!("{m:.2}"));
    let mut md = String::from("Median delta of AAPD's detections in degrading swarms (T_P, every coefficient p ~ U[0.01, 0.15]) and detections per 10 robot-hours in fault-free swarms (all false), per suppression variant.\n\n| exchange | setup |");
    for v in Suppression::ALL {
        md += &format!(" {0}: motor delta | {0}: sensor delta | {0}: false / 10 rh |", v.name());
    }
    md += "\n| --- | --- |";
    md += &" ---: |".repeat(3 * Suppression::ALL.len());
    md += "\n";
    for c in cells {
        let s = &c.setup;
        csv += &format!(
            "{},{},{},{},{},{},{},{},{:.2},{},{}\n",
            c.suppression.name(),
            experiments::exchange_slug(c.local_range),
            experiments::alg_name(s.algorithm),
            experiments::arena_name(s.arena),
            s.robots,
            quartiles(&c.motor),
            quartiles(&c.sensor),
            c.false_detections,
            c.robot_hours,
            c.false_per_10_robot_hours().map_or("-".into(), |v| format!("{v:.2}")),
            c.trials,
        );
    }
    for c in cells.iter().filter(|c| c.suppression == Suppression::ALL[0]) {
        md += &format!("| {} | {} |", experiments::exchange_slug(c.local_range), c.setup.label());
        for v in Suppression::ALL {
            let Some(x) = cells
                .iter()
                .find(|x| x.suppression == v && x.local_range == c.local_range && x.setup == c.setup)
            else {
                md += " | | |";
                continue;
            };
            let f = x.false_per_10_robot_hours().map_or("-".into(), |f| format!("{f:.1}"));
            md += &format!(" {} | {} | {f} |", med(&x.motor), med(&x.sensor));
        }
        md += "\n";
    }
    (csv, md + "\n")
}

/// The tables as `(file stem, CSV, Markdown)`.
pub fn tables(agg: &Aggregate) -> Vec<(String, String, String)> {
    let setups = Setup::all();
    let mut out = Vec::new();
    if !agg.bases.is_empty() {
        let mut csv = String::from("algorithm,arena,robots,faults,ours_R,paper_R,ours_R_star,paper_R_star,ours_median_total,trials\n");
        for c in &agg.bases {
            let s = &setups[c.setup];
            let (pr, ps) = paper_bases(c.faults, c.setup);
            csv += &format!(
                "{},{},{},{},{},{},{},{},{},{}\n",
                experiments::alg_name(s.algorithm),
                experiments::arena_name(s.arena),
                s.robots,
                BASES_FAULTS[c.faults],
                num(c.r),
                pr,
                num(c.r_star),
                ps.map_or("-".into(), |v| v.to_string()),
                num(c.total),
                c.trials
            );
        }
        let mut md = String::new();
        for (what, star) in [("R, normal robots", false), ("R*, afflicted robots", true)] {
            md += &format!("Median resources per robot, {what}: ours / the paper's.\n\n| faults |");
            for s in &setups {
                md += &format!(" {} |", s.label());
            }
            md += "\n| --- |";
            md += &" ---: |".repeat(setups.len());
            md += "\n";
            for (fi, faults) in BASES_FAULTS.iter().enumerate() {
                if star && fi == 0 {
                    continue;
                }
                md += &format!("| {faults} |");
                for c in agg.bases.iter().filter(|c| c.faults == fi) {
                    let (pr, ps) = paper_bases(fi, c.setup);
                    let (o, p) = if star { (c.r_star, ps) } else { (c.r, Some(pr)) };
                    md += &format!(" {} / {} |", num(o), p.map_or("--".into(), |v| v.to_string()));
                }
                md += "\n";
            }
            md += "\n";
        }
        out.push(("table-bases".to_string(), csv, md));
    }
    if !agg.sweep.is_empty() {
        let mut csv = String::from(
            "algorithm,arena,robots,resolution,d0,median_resources_per_robot,median_total,trials\n",
        );
        for p in &agg.sweep {
            let s = &setups[p.setup];
            csv += &format!(
                "{},{},{},{},{:.1},{},{},{}\n",
                experiments::alg_name(s.algorithm),
                experiments::arena_name(s.arena),
                s.robots,
                if p.predictive { "T_P*" } else { "T_R*" },
                p.d0,
                num(p.median),
                num(p.total),
                p.trials
            );
        }
        let both = agg.sweep.iter().any(|p| p.predictive);
        let mut md = format!(
            "Median resources per robot against d0 ({}); the paper gives this only as a figure.\n\n| setup |",
            if both { "T_P* / T_R*" } else { "T_R*" }
        );
        for d0 in d0_values() {
            md += &format!(" {d0:.1} |");
        }
        md += "\n| --- |";
        md += &" ---: |".repeat(9);
        md += "\n";
        for (si, s) in setups.iter().enumerate() {
            md += &format!("| {} |", s.label());
            for d0 in d0_values() {
                let get = |pred: bool| {
                    agg.sweep
                        .iter()
                        .find(|p| p.setup == si && p.predictive == pred && p.d0 == d0)
                        .and_then(|p| p.median)
                };
                if both {
                    md += &format!(" {} / {} |", num(get(true)), num(get(false)));
                } else {
                    md += &format!(" {} |", num(get(false)));
                }
            }
            md += "\n";
        }
        out.push(("d0-sweep".to_string(), csv, md + "\n"));
    }
    if let Some(d) = &agg.deltas {
        let (csv, md) = deltas_table(d);
        out.push(("aapd-deltas".to_string(), csv, md));
    }
    if let Some(d) = &agg.deltas_best {
        let (csv, md) = deltas_table(d);
        out.push((format!("aapd-deltas-{}", BEST_SUPPRESSION.name()), csv, md));
    }
    if !agg.aapd.is_empty() {
        let (csv, md) = aapd_table(&agg.aapd);
        out.push(("table-aapd".to_string(), csv, md));
    }
    if !agg.aapd_best.is_empty() {
        let (csv, md) = aapd_table(&agg.aapd_best);
        out.push((format!("table-aapd-{}", BEST_SUPPRESSION.name()), csv, md));
    }
    if !agg.sizes.is_empty() {
        let (csv, md) = sizes_table(&agg.sizes);
        out.push(("aapd-sizes".to_string(), csv, md));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_and_percentages() {
        let s = summary(&[0.1, 0.2, 0.3, 0.4, 0.5]).unwrap();
        assert_eq!((s.q1, s.median, s.q3), (0.2, 0.3, 0.4));
        assert_eq!(pct(3.0, 2.0), Some(50.0));
        assert_eq!(pct(3.0, 0.0), None);
        assert_eq!(pct_cell(Some(64.2)), "+64");
        assert_eq!(pct_cell(Some(-6.0)), "-6");
        assert_eq!(pct_cell(Some(-0.2)), "0");
        assert_eq!(num(Some(7.5)), "7.5");
    }
}
