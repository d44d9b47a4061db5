//! The paper's seven claims, each checked against a campaign's aggregate with a verdict
//! and the numbers behind it, ours beside the paper's.

use swarm_protocol::scenario::{Algorithm, ArenaKind};

use super::aggregate::{Aggregate, Deltas};
use super::experiments::{Experiment, Setup};
use super::paper;
use super::stats::median_f64;
use super::tables::{num, pct_cell};

/// One of the paper's claims, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// The claim, in the paper's words (shortened).
    pub claim: &'static str,
    /// `holds`, `partly`, `does not hold` or `not run`.
    pub verdict: &'static str,
    /// Our numbers behind the verdict.
    pub ours: String,
    /// The paper's numbers for the same.
    pub papers: String,
}

/// The seven claims the report checks, in order.
pub const CLAIMS: [&str; 7] = [
    "A constrained arena delivers fewer resources than the open one",
    "LPF needs more than 5 robots",
    "Motor faults stop their robot, while sensor faults are milder",
    "T_P* peaks at 0.6 < d0 < 0.8, while T_R* falls for d0 > 0.6",
    "AAPD detects at median delta 0.63 (motor) and 0.52 (sensor)",
    "T_P beats T_R, except LPF with N = 5",
    "T_P is within -16% ... +50% of the best T_R*",
];

fn verdict(hits: usize, of: usize) -> &'static str {
    if of == 0 {
        "not run"
    } else if hits == of {
        "holds"
    } else if hits * 3 >= of * 2 {
        "mostly holds"
    } else if hits * 3 >= of {
        "partly holds"
    } else {
        "does not hold"
    }
}

fn not_run(claim: &'static str) -> Claim {
    Claim { claim, verdict: "not run", ours: "-".into(), papers: "-".into() }
}

fn setup_index(a: Algorithm, arena: ArenaKind, n: u32) -> usize {
    Setup::all().iter().position(|s| s.algorithm == a && s.arena == arena && s.robots == n).expect("a setup")
}

/// Checks every claim against the aggregate.
pub fn claims(agg: &Aggregate) -> Vec<Claim> {
    let mut out = Vec::new();
    if agg.experiments.contains(&Experiment::TableBases) {
        out.push(constrained_arena_delivers_less(agg));
        out.push(lpf_needs_more_than_five(agg));
        out.push(motor_faults_stop_sensor_faults_milder(agg));
    } else {
        out.extend(CLAIMS[..3].iter().map(|c| not_run(c)));
    }
    if agg.experiments.contains(&Experiment::D0Sweep) {
        out.push(sweep_peaks(agg));
    } else {
        out.push(not_run(CLAIMS[3]));
    }
    match &agg.deltas {
        Some(d) => out.push(deltas_at_detection(d)),
        None => out.push(not_run(CLAIMS[4])),
    }
    if !agg.aapd.is_empty() {
        out.push(tp_beats_tr(agg));
        out.push(tp_near_best_tr_star(agg));
    } else {
        out.extend(CLAIMS[5..].iter().map(|c| not_run(c)));
    }
    out
}

/// Claim 1, from Table Bases without faults: `R` lower in the constrained arena.
fn constrained_arena_delivers_less(agg: &Aggregate) -> Claim {
    let bases = |fi: usize, si: usize| agg.bases.iter().find(|c| c.faults == fi && c.setup == si);
    let (mut hits, mut of, mut ours, mut papers) = (0, 0, vec![], vec![]);
    for a in [Algorithm::Gpf, Algorithm::Lpf] {
        for n in [5, 10, 20] {
            let (o, c) = (setup_index(a, ArenaKind::Open, n), setup_index(a, ArenaKind::Constrained, n));
            let (ro, rc) = (bases(0, o).and_then(|x| x.r), bases(0, c).and_then(|x| x.r));
            of += 1;
            if let (Some(ro), Some(rc)) = (ro, rc) {
                hits += (rc < ro) as usize;
            }
            let name = format!("{} N={n}", if a == Algorithm::Gpf { "GPF" } else { "LPF" });
            ours.push(format!("{name}: {} vs {}", num(ro), num(rc)));
            papers.push(format!("{name}: {} vs {}", paper::TABLE_BASES[0][o].0, paper::TABLE_BASES[0][c].0));
        }
    }
    Claim {
        claim: CLAIMS[0],
        verdict: verdict(hits, of),
        ours: format!("R open vs constrained, no faults: {}; lower in {hits} of {of}", ours.join("; ")),
        papers: papers.join("; "),
    }
}

/// Claim 2, from Table Bases without faults: LPF's `R` higher at N = 10 than at N = 5.
fn lpf_needs_more_than_five(agg: &Aggregate) -> Claim {
    let bases = |fi: usize, si: usize| agg.bases.iter().find(|c| c.faults == fi && c.setup == si);
    let (mut hits, mut ours, mut papers) = (0, vec![], vec![]);
    for arena in [ArenaKind::Open, ArenaKind::Constrained] {
        let (five, ten) = (setup_index(Algorithm::Lpf, arena, 5), setup_index(Algorithm::Lpf, arena, 10));
        let (r5, r10) = (bases(0, five).and_then(|x| x.r), bases(0, ten).and_then(|x| x.r));
        if let (Some(a), Some(b)) = (r5, r10) {
            hits += (a < b) as usize;
        }
        let name = arena.name();
        ours.push(format!("{name}: N=5 {} vs N=10 {}", num(r5), num(r10)));
        papers.push(format!(
            "{name}: N=5 {} vs N=10 {}",
            paper::TABLE_BASES[0][five].0,
            paper::TABLE_BASES[0][ten].0
        ));
    }
    Claim {
        claim: CLAIMS[1],
        verdict: verdict(hits, 2),
        ours: format!("LPF R, no faults: {}", ours.join("; ")),
        papers: papers.join("; "),
    }
}

/// Claim 3, from Table Bases: motor `R*` <= 1 everywhere; sensor `R*` above motor `R*`.
fn motor_faults_stop_sensor_faults_milder(agg: &Aggregate) -> Claim {
    let bases = |fi: usize, si: usize| agg.bases.iter().find(|c| c.faults == fi && c.setup == si);
    let (mut stopped, mut milder, mut cells) = (0, 0, 0);
    let (mut pstopped, mut pmilder) = (0, 0);
    for si in 0..12 {
        for level in 0..3 {
            let (m, s) =
                (bases(1 + level, si).and_then(|x| x.r_star), bases(4 + level, si).and_then(|x| x.r_star));
            cells += 1;
            if let (Some(m), Some(s)) = (m, s) {
                stopped += (m <= 1.0) as usize;
                milder += (s > m) as usize;
            }
            let (pm, ps) = (paper::TABLE_BASES[1 + level][si].1, paper::TABLE_BASES[4 + level][si].1);
            pstopped += (pm.unwrap_or(0.0) <= 1.0) as usize;
            pmilder += (ps > pm) as usize;
        }
    }
    Claim {
        claim: CLAIMS[2],
        verdict: verdict(stopped.min(milder), cells),
        ours: format!(
            "motor R* <= 1 in {stopped} of {cells} cells; sensor R* above motor R* in {milder} of {cells}"
        ),
        papers: format!(
            "motor R* <= 1 in {pstopped} of {cells}; sensor R* above motor R* in {pmilder} of {cells}"
        ),
    }
}

/// Claim 4, from the d0 sweep: where T_P* peaks and whether T_R* falls at high d0.
fn sweep_peaks(agg: &Aggregate) -> Claim {
    let (mut peaks, mut falls, mut at) = (0, 0, vec![]);
    for si in 0..12 {
        let curve = |pred: bool| -> Vec<(f64, f64)> {
            agg.sweep
                .iter()
                .filter(|p| p.setup == si && p.predictive == pred)
                .filter_map(|p| p.median.map(|m| (p.d0, m)))
                .collect()
        };
        let tp = curve(true);
        let best = tp.iter().map(|x| x.1).fold(f64::MIN, f64::max);
        let peak: Vec<f64> = tp.iter().filter(|x| x.1 == best).map(|x| x.0).collect();
        if peak.iter().any(|&d| d >= paper::TP_STAR_OPTIMUM.0 - 1e-9 && d <= paper::TP_STAR_OPTIMUM.1 + 1e-9)
        {
            peaks += 1;
        }
        at.push(format!("{:.1}", peak.first().copied().unwrap_or(f64::NAN)));
        let tr = curve(false);
        let plateau = tr.iter().filter(|x| x.0 > 0.25 && x.0 < 0.65).map(|x| x.1).fold(f64::MIN, f64::max);
        if let Some(last) = tr.iter().find(|x| x.0 > 0.85) {
            falls += (last.1 < plateau) as usize;
        }
    }
    Claim {
            claim: CLAIMS[3],
            verdict: verdict(peaks.min(falls), 12),
            ours: format!(
                "T_P* peaks within 0.6 <= d0 <= 0.8 in {peaks} of 12 setups (first peak per setup, in table order: {}); T_R* at d0 = 0.9 is below its best over 0.3-0.6 in {falls} of 12",
                at.join(", ")
            ),
            papers: "\"typically\" in 0.6 < d0 < 0.8 (figure only); T_R* plateaus over 0.3-0.6 and falls above".into(),
        }
}

/// Claim 5: AAPD's median delta at detection, motor and sensor.
fn deltas_at_detection(d: &Deltas) -> Claim {
    let m = median_f64(&d.motor);
    let s = median_f64(&d.sensor);
    let close = |o: Option<f64>, p: f64| o.is_some_and(|o| (o - p).abs() <= 0.05) as usize;
    Claim {
                claim: CLAIMS[4],
                verdict: verdict(close(m, paper::MEDIAN_DELTA_MOTOR) + close(s, paper::MEDIAN_DELTA_SENSOR), 2),
                ours: format!(
                    "median delta motor {} ({} detections), sensor {} ({} detections); within 0.05 of the paper counts as a match",
                    m.map_or("-".into(), |v| format!("{v:.2}")),
                    d.motor.len(),
                    s.map_or("-".into(), |v| format!("{v:.2}")),
                    d.sensor.len()
                ),
                papers: format!("{} / {}", paper::MEDIAN_DELTA_MOTOR, paper::MEDIAN_DELTA_SENSOR),
            }
}

/// Claim 6, from Table AAPD: T_P above T_R except LPF with N = 5.
fn tp_beats_tr(agg: &Aggregate) -> Claim {
    let setups = Setup::all();
    let (mut hits, mut of, mut exceptions, mut lpf5) = (0, 0, vec![], vec![]);
    for a in &agg.aapd {
        let s = &setups[a.setup];
        let beats = matches!((a.tp, a.tr), (Some(p), Some(r)) if p > r);
        if s.algorithm == Algorithm::Lpf && s.robots == 5 {
            lpf5.push(format!("{}: T_P {} vs T_R {}", s.label(), num(a.tp), num(a.tr)));
            continue;
        }
        of += 1;
        if beats {
            hits += 1;
        } else {
            exceptions.push(format!("{} ({} vs {})", s.label(), num(a.tp), num(a.tr)));
        }
    }
    Claim {
        claim: CLAIMS[5],
        verdict: verdict(hits, of),
        ours: format!(
            "T_P > T_R in {hits} of {of} setups other than LPF N=5{}; {}",
            if exceptions.is_empty() {
                String::new()
            } else {
                format!(" (not in: {})", exceptions.join(", "))
            },
            lpf5.join("; ")
        ),
        papers: "T_P above T_R by +64% ... +950% except LPF open N=5 (-60%)".into(),
    }
}

/// Claim 7, from Table AAPD: T_P within -16% ... +50% of the best T_R*.
fn tp_near_best_tr_star(agg: &Aggregate) -> Claim {
    let v: Vec<f64> = agg.aapd.iter().filter_map(|a| a.vs_tr_star).collect();
    let (lo, hi) = paper::TP_VS_BEST_TR_STAR_RANGE;
    let within = v.iter().filter(|&&x| x >= lo - 0.5 && x <= hi + 0.5).count();
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Claim {
            claim: CLAIMS[6],
            verdict: verdict(within, agg.aapd.len()),
            ours: format!(
                "T_P vs best T_R* from {} to {}; within [-16%, +50%] in {within} of {} setups ({} with no defined %)",
                pct_cell(v.first().map(|_| min)),
                pct_cell(v.first().map(|_| max)),
                agg.aapd.len(),
                agg.aapd.len() - v.len()
            ),
            papers: "-16% ... +50% except LPF open N=5 (-78%)".into(),
        }
}
