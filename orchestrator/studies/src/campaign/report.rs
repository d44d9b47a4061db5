//! `REPORT.md`: the figures, the tables, and each of the paper's claims with our verdict
//! and the numbers behind it. Generated from the aggregate alone, so it is the same for a
//! resumed, sharded or uninterrupted campaign.

use swarm_protocol::scenario::Suppression;

use super::aggregate::{Aggregate, SizesCell};
use super::claims::claims;
use super::experiments::{Experiment, Setup, BEST_SUPPRESSION, SIZES};
use super::paper;
use super::stats::median_f64;
use super::tables::{names, num, pct_cell};

pub use super::claims::{Claim, CLAIMS};

/// Where our Table Bases and Table AAPD differ most from the paper's.
pub fn differences(agg: &Aggregate) -> String {
    let setups = Setup::all();
    let mut md = String::new();
    if !agg.bases.is_empty() {
        let mut gaps: Vec<(f64, String)> = Vec::new();
        let (mut r_gaps, mut star_gaps) = (vec![], vec![]);
        for c in &agg.bases {
            let (pr, ps) = paper::TABLE_BASES[c.faults][c.setup];
            let name = format!("{}, {}", setups[c.setup].label(), super::experiments::BASES_FAULTS[c.faults]);
            if let Some(r) = c.r {
                r_gaps.push((r - pr).abs());
                gaps.push(((r - pr).abs(), format!("{name}, R: {} vs {pr}", num(Some(r)))));
            }
            if let (Some(r), Some(p)) = (c.r_star, ps) {
                star_gaps.push((r - p).abs());
                gaps.push(((r - p).abs(), format!("{name}, R*: {} vs {p}", num(Some(r)))));
            }
        }
        gaps.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
        let mean = |v: &[f64]| if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 };
        md += &format!(
            "## Where we differ most\n\nTable Bases: the mean gap |ours - paper's| is {:.1} resources per robot over the {} `R` cells and {:.1} over the {} `R*` cells. The largest (ours vs the paper's): {}.\n\n",
            mean(&r_gaps),
            r_gaps.len(),
            mean(&star_gaps),
            star_gaps.len(),
            gaps.iter().take(6).map(|g| g.1.clone()).collect::<Vec<_>>().join("; ")
        );
    }
    if !agg.aapd.is_empty() {
        let mut gaps: Vec<(f64, String)> = agg
            .aapd
            .iter()
            .filter_map(|a| {
                let (p, _) = paper::table_aapd(a.setup);
                a.vs_tr.zip(p).map(|(o, p)| {
                    (
                        (o - p).abs(),
                        format!(
                            "{}: {} vs {}",
                            setups[a.setup].label(),
                            pct_cell(Some(o)),
                            pct_cell(Some(p))
                        ),
                    )
                })
            })
            .collect();
        gaps.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
        md += &format!(
            "Table AAPD, T_P against T_R, the largest gaps (ours vs the paper's): {}.\n\n",
            gaps.iter().take(4).map(|g| g.1.clone()).collect::<Vec<_>>().join("; ")
        );
    }
    if !md.is_empty() {
        md += "Known causes: the paper ran Gazebo with its own navigation, whose details it does not publish; ours is a 2-D disc simulator whose controllers are our design (the README's table of interpretations lists each choice with its reason). Two systematic differences stand out: small GPF swarms in the constrained arena collect more in ours, and sensor-afflicted robots (`R*` under sensor faults) collect less; neither cause has been isolated yet (candidates: our avoidance and corridor behaviour, and how fast a shrinking range stops our robots from finding nests).\n\n";
    }
    md
}

fn two(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

/// How the paper's suppression sum scales with N, and whether each variant holds
/// detection quality flat: generated from the `aapd-sizes` cells.
pub fn sizes_section(agg: &Aggregate) -> String {
    let mut md = String::from("## Beyond the paper: the detector across swarm sizes\n\n");
    md += "The population update of a signature `p_i` is `dx_i = m(p_i, W_0) (1 + k3 max_y m(p_i, y)) - k1 sum_j m(p_i, W_j) - k2`. A healthy signature meets its own window and the `N - 1` others' windows about equally (`m_h` each), so its update is about `m_h (1 + k3 m_Y - k1 (N - 1)) - k2`: the stimulation is one window's worth, the suppression `N - 1` windows' worth. With the paper's `k1` (motor 0.24, sensor 0.18) that balance is struck near N = 10. At N = 5 a robot whose `gamma` stays at `r_max`, as its neighbours' do, gets `5 (1 - 0.18 x 4) - 0.3 = 1.1 > 1` at its first update (the sensor window's `s = 5`): every healthy robot is flagged, by the paper's own equation. At N = 20 the suppression is about twice that at N = 10 (`k1 x 19` against `k1 x 9`), so a degrading behaviour that a few others share is held down until it is extreme and deltas fall.\n\n";
    md += "Two normalised variants (`detector.suppression`, beyond the paper) keep the weight of the whole sum what it is at `N_ref = 10` (`detector.reference_n`): `swarm` weighs each window by `k1 (N_ref - 1) / (N - 1)`, `heard` by `k1 (N_ref - 1) / n`, `n` the windows the robot actually received for the update (which also follows local exchange and robots that stopped publishing). Both are as decentralised as the paper's sum: each robot uses only the windows it received. At N = 10 `swarm` is the sum exactly; `heard` is the sum while all nine others publish, but a robot repaired under T_P publishes no window for its first 50 s (it has no 300 samples yet), and `heard` then weighs the windows that did arrive more, where the sum simply has fewer: so under T_P `heard` suppresses more than the sum even at N = 10, and detects later.\n\n";
    let get = |v: Suppression, local: Option<f64>, setup: &Setup| {
        agg.sizes.iter().find(|c| c.suppression == v && c.local_range == local && c.setup == *setup)
    };
    let global: Vec<&SizesCell> = agg.sizes.iter().filter(|c| c.local_range.is_none()).collect();
    md += "| suppression | false / 10 robot-hours, worst setup at N = 5, 10, 20, 50 | motor median delta at N = 5, 10, 20, 50 (GPF open) | sensor median delta (GPF open) | largest motor / sensor gap to N = 10 (any setup, N = 5, 20, 50) |\n| --- | --- | --- | --- | --- |\n";
    for v in Suppression::ALL {
        let worst: Vec<String> = SIZES
            .iter()
            .map(|&n| {
                let w = global
                    .iter()
                    .filter(|c| c.suppression == v && c.setup.robots == n)
                    .filter_map(|c| c.false_per_10_robot_hours())
                    .fold(None, |a: Option<f64>, b| Some(a.map_or(b, |a| a.max(b))));
                w.map_or("-".into(), |w| format!("{w:.1}"))
            })
            .collect();
        let gpf_open = |n: u32| Setup {
            algorithm: swarm_protocol::Algorithm::Gpf,
            arena: swarm_protocol::ArenaKind::Open,
            robots: n,
        };
        let series = |motor: bool| -> Vec<String> {
            SIZES
                .iter()
                .map(|&n| {
                    two(get(v, None, &gpf_open(n))
                        .and_then(|c| median_f64(if motor { &c.motor } else { &c.sensor })))
                })
                .collect()
        };
        let (gm, gs) = gap_to_ten(&global, v);
        md += &format!(
            "| `{}` | {} | {} | {} | {} / {} |\n",
            v.name(),
            worst.join(", "),
            series(true).join(", "),
            series(false).join(", "),
            two(gm),
            two(gs)
        );
    }
    md += "\n";
    let local: Vec<&SizesCell> = agg.sizes.iter().filter(|c| c.local_range.is_some()).collect();
    if !local.is_empty() {
        md += &format!("Under local exchange (GPF open; windows and beacons reach only robots within `R_c`), `{}` against global exchange:\n\n| R_c | N | false / 10 robot-hours | motor delta (global) | sensor delta (global) |\n| ---: | ---: | ---: | --- | --- |\n", BEST_SUPPRESSION.name());
        for c in local.iter().filter(|c| c.suppression == BEST_SUPPRESSION) {
            let g = get(BEST_SUPPRESSION, None, &c.setup);
            let m = |c: Option<&SizesCell>, motor: bool| {
                c.and_then(|c| median_f64(if motor { &c.motor } else { &c.sensor }))
            };
            md += &format!(
                "| {} | {} | {} | {} ({}) | {} ({}) |\n",
                c.local_range.unwrap_or(0.0),
                c.setup.robots,
                c.false_per_10_robot_hours().map_or("-".into(), |f| format!("{f:.1}")),
                two(m(Some(c), true)),
                two(m(g, true)),
                two(m(Some(c), false)),
                two(m(g, false))
            );
        }
        md += "\n";
    }
    md
}

/// The largest |median delta at N - median delta at N = 10| over N = 5, 20, 50 and every
/// global setup, motor and sensor, for variant `v`.
fn gap_to_ten(cells: &[&SizesCell], v: Suppression) -> (Option<f64>, Option<f64>) {
    let mut gaps = (None::<f64>, None::<f64>);
    for c in cells.iter().filter(|c| c.suppression == v && c.setup.robots != 10) {
        let ten = cells.iter().find(|t| {
            t.suppression == v
                && t.setup.robots == 10
                && t.setup.algorithm == c.setup.algorithm
                && t.setup.arena == c.setup.arena
        });
        let Some(ten) = ten else { continue };
        for (motor, slot) in [(true, &mut gaps.0), (false, &mut gaps.1)] {
            let pick = |x: &SizesCell| median_f64(if motor { &x.motor } else { &x.sensor });
            if let (Some(a), Some(b)) = (pick(c), pick(ten)) {
                let g = (a - b).abs();
                *slot = Some(slot.map_or(g, |s: f64| s.max(g)));
            }
        }
    }
    gaps
}

/// The whole report, Markdown. `figures` are the stems drawn under `figures/`; `command`
/// is how to regenerate it.
pub fn render(
    agg: &Aggregate,
    tables: &[(String, String, String)],
    figures: &[&str],
    duration_s: f64,
    command: &str,
) -> String {
    let table = |stem: &str| tables.iter().find(|t| t.0 == stem).map(|t| t.2.clone());
    let figure = |stem: &str, alt: &str| {
        figures
            .contains(&stem)
            .then(|| format!("![{alt}](figures/{stem}.png)\n\n([SVG](figures/{stem}.svg))\n\n"))
    };
    let mut md = String::from("# Reproducing \"Anticipating Degradation\" (O'Keeffe, RA-L 2025)\n\n");
    md += &format!(
        "Generated by `{command}`. Experiments: {}; {} replicates per scenario (seeds 1..={}); {duration_s} simulated seconds per trial; every slot of every replicate pooled before taking a median. {}\n\n",
        names(&agg.experiments),
        agg.replicates,
        agg.replicates,
        if agg.missing == 0 { "Every trial is on record.".to_string() } else { format!("**{} trials are missing** (failed or not yet run): the numbers below pool what there is.", agg.missing) }
    );
    md += "## The paper's claims\n\n| claim | verdict | ours | the paper's |\n| --- | --- | --- | --- |\n";
    for c in claims(agg) {
        md += &format!("| {} | **{}** | {} | {} |\n", c.claim, c.verdict, c.ours, c.papers);
    }
    md += "\nVerdicts: `holds` in every case counted, `mostly holds` in at least two thirds, `partly holds` in at least one third. Our controllers, arena physics and learned repertoires are not the paper's (the project README lists every interpretation), so cell values differ while the trends are what is compared.\n\n";
    md += &differences(agg);
    if let Some(t) = table("table-bases") {
        md += "## Table Bases: unchecked faults\n\nFaults: none, or motor (d_l, d_r) or sensor (d_S) of 20, 40, 60 % of the swarm dropping with p = 0.33 per second; no detection.\n\n";
        md += &t;
    }
    if agg.experiments.contains(&Experiment::D0Sweep) {
        md += "## Fig PFDDRAnalysis: the ideal detector swept over d0\n\nEvery coefficient of every robot drops with its own p ~ U[0.01, 0.15] per second; a robot with any coefficient below d0 is resolved by T_P* (return and repair) or T_R* (shut down and replaced).\n\n";
        md += &figure("d0-sweep", "median resources per robot against d0").unwrap_or_default();
        md += &table("d0-sweep").unwrap_or_default();
    }
    if agg.deltas.is_some() {
        md += "## Fig AAPD_Dets: delta at AAPD's detections\n\nN = 10, GPF, open, degrading as in the sweep, AAPD with T_P (a repaired robot can be detected again).\n\n";
        md += &figure("aapd-deltas", "box plots of delta").unwrap_or_default();
        md += &table("aapd-deltas").unwrap_or_default();
    }
    if !agg.aapd.is_empty() {
        md += "## Fig AAPDAnalysis and Table AAPD: AAPD with T_P and T_R against the best T_R*\n\n";
        md += &figure("aapd-compare", "T_P, T_R and best T_R* per setup").unwrap_or_default();
        md += &table("table-aapd").unwrap_or_default();
    }
    let best = BEST_SUPPRESSION.name();
    if agg.deltas_best.is_some() || !agg.aapd_best.is_empty() {
        md += &format!("## Fig AAPD_Dets and Table AAPD with `{best}` suppression (beyond the paper)\n\nThe same trials with `detector.suppression = \"{best}\"`, the normalised variant that holds detection quality flattest across swarm sizes (next section). The paper's claims checked against these results:\n\n| claim | verdict | ours | the paper's |\n| --- | --- | --- | --- |\n");
        let shadow = agg.with_best_suppression();
        for c in claims(&shadow).into_iter().skip(4).filter(|c| c.verdict != "not run") {
            md += &format!("| {} | **{}** | {} | {} |\n", c.claim, c.verdict, c.ours, c.papers);
        }
        md += "\n";
        md += &table(&format!("aapd-deltas-{best}")).unwrap_or_default();
        md += &table(&format!("table-aapd-{best}")).unwrap_or_default();
    }
    if !agg.sizes.is_empty() {
        md += &sizes_section(agg);
        md += &figure("aapd-sizes", "median delta and false detections against N per suppression variant")
            .unwrap_or_default();
        md += &table("aapd-sizes").unwrap_or_default();
    }
    md += "## Files\n\n`trials.csv` holds one row per trial (scenario key, seed, per-slot resources, afflicted slots, detection deltas, resolution counts); `tables/` the tables above as CSV and Markdown; `figures/` each figure as PNG and SVG.\n";
    md
}
