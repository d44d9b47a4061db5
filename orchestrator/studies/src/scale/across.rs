//! The grid's runs split over domains: the "Across domains" table, the rows of
//! `domains.csv` and the findings the document draws from them. A grid without split
//! runs has none of them, so its outputs are those of a study that never split.

use std::collections::BTreeMap;

use serde::Serialize;

use super::fit::median_f64;
use super::measure::Point;
use super::study::{policy_of, unsplit_key};
use super::tables::number;
use swarm_orchestrator::Transport;

/// The points split over domains (each beside its one-domain run, where that is on
/// record), and the others: the grid every other section shows.
pub fn partition(points: &[Point]) -> (Vec<Point>, Vec<Point>) {
    let (mut split, one): (Vec<Point>, Vec<Point>) = points.iter().cloned().partition(|p| p.split.is_some());
    for p in &mut split {
        let key = unsplit_key(p);
        if let Some(o) = one.iter().find(|o| unsplit_key(o) == key) {
            p.beside(o);
        }
    }
    (split, one)
}

/// One row of `domains.csv`: a run split over domains, beside its one-domain run.
#[derive(Clone, Debug, Serialize)]
pub struct DomainRow {
    /// `global` or `local`.
    pub exchange: String,
    /// `R_c`, m (local only).
    pub range_m: Option<f64>,
    /// Robots.
    pub n: u32,
    /// Seed.
    pub seed: u64,
    /// Domains.
    pub domains: u32,
    /// Ticks simulated.
    pub ticks: u64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Tick latency, median (us).
    pub tick_p50_us: f64,
    /// Tick latency, 99th percentile (us).
    pub tick_p99_us: f64,
    /// The one-domain run's real-time factor.
    pub one_domain_real_time_factor: Option<f64>,
    /// The one-domain run's tick latency, median (us).
    pub one_domain_tick_p50_us: Option<f64>,
    /// The one-domain run's tick latency, 99th percentile (us).
    pub one_domain_tick_p99_us: Option<f64>,
    /// Tick p50 less the one-domain run's (us).
    pub added_tick_p50_us: Option<f64>,
    /// Frames the gateways sent, summed.
    pub bridged_messages: u64,
    /// Their bytes.
    pub bridged_bytes: u64,
    /// Of them, beacon and window frames.
    pub board_messages: u64,
    /// Their bytes.
    pub board_bytes: u64,
    /// Of them, observation and command frames.
    pub control_messages: u64,
    /// Their bytes.
    pub control_bytes: u64,
    /// Bridged bytes per tick.
    pub bridged_bytes_per_tick: f64,
    /// The load model's frames.
    pub model_messages: u64,
    /// The load model's bytes.
    pub model_bytes: u64,
    /// The load model's bytes per tick.
    pub model_bytes_per_tick: f64,
    /// The gateways' frames equal the model's, kind by kind.
    pub bridged_equals_model: bool,
    /// Every count of the run (services and gateways) equals the model's.
    pub model_exact: bool,
    /// The run's results equal the in-process trial's, byte for byte.
    pub equals_inproc: Option<bool>,
    /// A gateway lost its peer.
    pub gateway_lost: bool,
    /// Agents the world gave up on.
    pub deaths: usize,
    /// What differed from the model, if anything.
    pub model_mismatch: String,
}

/// The rows of `domains.csv`, one per split run.
pub fn rows(split: &[Point]) -> Vec<DomainRow> {
    let row = |p: &Point| {
        let s = p.split.as_ref()?;
        let one = s.one_domain.as_ref();
        Some(DomainRow {
            exchange: p.exchange.clone(),
            range_m: p.range_m,
            n: p.n,
            seed: p.seed,
            domains: s.domains,
            ticks: p.ticks,
            real_time_factor: p.real_time_factor,
            tick_p50_us: p.tick_p50_us,
            tick_p99_us: p.tick_p99_us,
            one_domain_real_time_factor: one.map(|o| o.real_time_factor),
            one_domain_tick_p50_us: one.map(|o| o.tick_p50_us),
            one_domain_tick_p99_us: one.map(|o| o.tick_p99_us),
            added_tick_p50_us: s.added_tick_p50_us,
            bridged_messages: s.bridged.messages,
            bridged_bytes: s.bridged.bytes,
            board_messages: s.boards.messages,
            board_bytes: s.boards.bytes,
            control_messages: s.control.messages,
            control_bytes: s.control.bytes,
            bridged_bytes_per_tick: s.bridged_bytes_per_tick,
            model_messages: s.model.messages,
            model_bytes: s.model.bytes,
            model_bytes_per_tick: s.model_bytes_per_tick,
            bridged_equals_model: s.model_exact,
            model_exact: p.model_exact,
            equals_inproc: p.equals_inproc,
            gateway_lost: s.gateways.iter().any(|g| g.lost),
            deaths: p.deaths,
            model_mismatch: p.model_mismatch.clone(),
        })
    };
    split.iter().filter_map(row).collect()
}

/// Policy, `N` and domains (1: the one-domain ipc runs of a policy and `N` that were split).
type Group<'a> = BTreeMap<(String, u32, u32), Vec<&'a Point>>;

fn groups<'a>(split: &'a [Point], one: &'a [Point]) -> Group<'a> {
    let mut g: Group = BTreeMap::new();
    for p in split {
        let d = p.split.as_ref().map_or(1, |s| s.domains);
        g.entry((policy_of(p), p.n, d)).or_default().push(p);
    }
    let wanted: Vec<(String, u32)> = g.keys().map(|(pol, n, _)| (pol.clone(), *n)).collect();
    for p in one.iter().filter(|p| p.transport == Transport::Ipc) {
        if wanted.contains(&(policy_of(p), p.n)) {
            g.entry((policy_of(p), p.n, 1)).or_default().push(p);
        }
    }
    g
}

fn med(ps: &[&Point], f: impl Fn(&Point) -> Option<f64>) -> Option<f64> {
    median_f64(&ps.iter().filter_map(|p| f(p)).collect::<Vec<_>>())
}

fn cell(v: Option<f64>) -> String {
    v.map_or("-".into(), number)
}

/// `yes` when every run of `ps` holds `f`, `no` when none does, `k of n` otherwise.
fn share(ps: &[&Point], f: impl Fn(&Point) -> bool) -> String {
    match ps.iter().filter(|p| f(p)).count() {
        k if k == ps.len() => "yes".into(),
        0 => "no".into(),
        k => format!("{k} of {}", ps.len()),
    }
}

/// The "Across domains" table in Markdown (medians over seeds), empty without split runs.
pub fn table(split: &[Point], one: &[Point]) -> String {
    if split.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "| exchange | N | domains | x real time | tick p50 (us) | tick p99 (us) | added p50 (us) | bridged messages / tick | bridged bytes / tick | model bytes / tick | equal to model | results equal inproc |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |\n",
    );
    let g = groups(split, one);
    for ((pol, n, d), ps) in &g {
        let p50 = med(ps, |p| Some(p.tick_p50_us));
        let base = g.get(&(pol.clone(), *n, 1)).and_then(|o| med(o, |p| Some(p.tick_p50_us)));
        let per_tick = |f: fn(&super::split::Split) -> u64| {
            move |p: &Point| p.split.as_ref().map(|s| f(s) as f64 / p.ticks.max(1) as f64)
        };
        md += &format!(
            "| {pol} | {n} | {d} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            cell(med(ps, |p| Some(p.real_time_factor))),
            cell(p50),
            cell(med(ps, |p| Some(p.tick_p99_us))),
            if *d > 1 {
                p50.zip(base).map_or("-".into(), |(a, b)| format!("{:+.0}", a - b))
            } else {
                "-".into()
            },
            cell(med(ps, per_tick(|s| s.bridged.messages))),
            cell(med(ps, per_tick(|s| s.bridged.bytes))),
            cell(med(ps, per_tick(|s| s.model.bytes))),
            share(ps, |p| p.model_exact),
            share(ps, |p| p.equals_inproc == Some(true)),
        );
    }
    md
}

/// The findings of the split runs: the model's exactness and equality with in process,
/// then, at the largest split `N`, what the split costs per tick and what crosses.
fn findings(split: &[Point], one: &[Point]) -> String {
    let exact = split.iter().filter(|p| p.split.as_ref().is_some_and(|s| s.model_exact)).count();
    let equal = split.iter().filter(|p| p.equals_inproc == Some(true)).count();
    let mut md = format!(
        "- **Model, across domains.** The frames the gateways sent, kind by kind, equal the load model's in {exact} of {} \
         split runs{}; the results of {equal} of them equal their in-process trial's byte for byte.\n",
        split.len(),
        if exact == split.len() { "" } else { " (see the mismatch column of domains.csv)" }
    );
    let g = groups(split, one);
    let Some(nmax) = split.iter().map(|p| p.n).max() else { return md };
    let dmax = split.iter().filter(|p| p.n == nmax).filter_map(|p| p.split.as_ref()).map(|s| s.domains).max();
    let dmax = dmax.unwrap_or(2);
    let mut bytes = Vec::new();
    for ((pol, _, _), ps) in g.iter().filter(|((_, n, d), _)| *n == nmax && *d == dmax) {
        let base = g.get(&(pol.clone(), nmax, 1)).map(|v| v.as_slice()).unwrap_or_default();
        let sp = |f: fn(&super::split::Split) -> f64| med(ps, |p| p.split.as_ref().map(f));
        let per_tick = sp(|s| s.bridged_bytes_per_tick).unwrap_or(0.0);
        let boards = sp(|s| s.boards.bytes as f64 / s.bridged.bytes.max(1) as f64).unwrap_or(0.0);
        let (p50, p50_1) = (med(ps, |p| Some(p.tick_p50_us)), med(base, |p| Some(p.tick_p50_us)));
        md += &format!(
            "- **N = {nmax}, {pol}, over {dmax} domains:** tick p50 {} us against {} us in one domain ({}), \
             p99 {} against {} us; {}x real time against {}x. The gateways carry {:.1} kB per tick, {:.0}% of it \
             beacons and windows, the rest mostly the observations and commands of the robots outside the world's \
             domain.\n",
            cell(p50),
            cell(p50_1),
            p50.zip(p50_1).map_or("-".into(), |(a, b)| match a - b {
                d if d < 0.0 => format!(
                    "{d:+.0} us: the split run was the faster here, over {} on this machine; more seeds would \
                     tell whether that holds",
                    if ps.len() == 1 { "1 seed".to_string() } else { format!("{} seeds", ps.len()) }
                ),
                d => format!("{d:+.0} us"),
            }),
            cell(med(ps, |p| Some(p.tick_p99_us))),
            cell(med(base, |p| Some(p.tick_p99_us))),
            cell(med(ps, |p| Some(p.real_time_factor))),
            cell(med(base, |p| Some(p.real_time_factor))),
            per_tick / 1e3,
            100.0 * boards,
        );
        bytes.push((pol.clone(), per_tick, med(ps, |p| Some(p.neighbours)).unwrap_or(0.0)));
    }
    if let Some((_, global, _)) = bytes.iter().find(|(p, _, _)| p == "global") {
        for (pol, b, k) in bytes.iter().filter(|(p, _, _)| p != "global") {
            let share = 100.0 * b / global.max(1e-9);
            let heard = format!("a robot hears {} of the {} others", number(*k), nmax - 1);
            md += &if share >= 99.5 {
                format!(
                    "- Under {pol} the gateways carry as much as under global at N = {nmax}: {heard}, and \
                     each board is still heard in every other domain.\n"
                )
            } else {
                format!(
                    "- Under {pol} the gateways carry {share:.0}% of what they carry under global at N = {nmax}: \
                     {heard}, and a board crosses only to a domain where some robot heard it.\n"
                )
            };
        }
    }
    md
}

/// The document's "Across domains" section (empty without split runs).
pub fn section(split: &[Point], one: &[Point]) -> String {
    if split.is_empty() {
        return String::new();
    }
    let mut ks: Vec<u32> = split.iter().filter_map(|p| p.split.as_ref()).map(|s| s.domains).collect();
    ks.sort_unstable();
    ks.dedup();
    let ks: Vec<String> = ks.iter().map(|k| k.to_string()).collect();
    let mut md = String::from("## Across domains\n\n");
    md += &format!(
        "Every ipc point of the grid also ran split over K = {} iceoryx2 domains: robot i in domain i mod K, \
         the world in domain 0, every other domain bridged to the world's by a gateway process over Zenoh \
         (loopback TCP on this one machine; `orchestrator/bridge`). A robot outside domain 0 gets its \
         observation and sends its command through two gateways every tick; its beacon and window cross \
         only to a domain where some robot heard it. Medians over seeds; added p50: the split run's tick \
         p50 less the one-domain run's; bridged: the frames the gateways sent, summed over them (their \
         encoded bytes, Zenoh's own framing not counted); model: `swarm_bridge::model::bridged` fed the \
         radios of the in-process run of the same trial; equal to model: every count of the run, the \
         gateways' frames with them. Per run: domains.csv.\n\n",
        ks.join(", ")
    );
    md += &findings(split, one);
    md += "\n";
    md += &table(split, one);
    md += "\n";
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scale::split::{Carried, Split};
    use crate::scale::study::key_of;

    fn point(p50: f64, domains: Option<u32>) -> Point {
        let bridged = Carried { messages: 9, bytes: 900 };
        Point {
            n: 5,
            transport: Transport::Ipc,
            exchange: "global".into(),
            ticks: 60,
            arena_scale: 1.0,
            seed: 1,
            tick_p50_us: p50,
            model_exact: true,
            equals_inproc: Some(true),
            split: domains.map(|d| Split {
                domains: d,
                bridged,
                model: bridged,
                model_exact: true,
                ..Split::default()
            }),
            ..Point::default()
        }
    }

    #[test]
    fn a_point_in_one_domain_keeps_its_record_and_key_and_makes_no_section() {
        let p = point(100.0, None);
        let json = serde_json::to_string(&p).unwrap();
        assert!(!json.contains("split"), "{json}");
        assert_eq!(serde_json::from_str::<Point>(&json).unwrap(), p);
        assert_eq!(key_of(&p), "5/ipc/global/1/60/1");
        assert_eq!(table(&[], std::slice::from_ref(&p)), "");
        assert_eq!(section(&[], &[p]), "");
    }

    #[test]
    fn a_split_point_sits_beside_its_run_in_one_domain() {
        let points = [point(100.0, None), point(250.0, Some(2))];
        assert_eq!(key_of(&points[1]), "5/ipc/global/1/60/1/2-domains");
        let (split, one) = partition(&points);
        assert_eq!((split.len(), one.len()), (1, 1));
        let s = split[0].split.as_ref().unwrap();
        assert_eq!(s.added_tick_p50_us, Some(150.0));
        assert_eq!(s.one_domain.map(|o| o.tick_p50_us), Some(100.0));
        let t = table(&split, &one);
        assert!(t.contains("| global | 5 | 1 | 0.000 | 100 |"), "{t}");
        assert!(
            t.contains("| global | 5 | 2 | 0.000 | 250 | 0.000 | +150 | 0.150 | 15.0 | 15.0 | yes | yes |"),
            "{t}"
        );
        assert_eq!(rows(&split).len(), 1);
        assert!(section(&split, &one).contains("in 1 of 1 split runs"));
    }
}
