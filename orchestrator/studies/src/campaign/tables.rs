//! The tables of a campaign as CSV and Markdown, ours beside the paper's: Table Bases
//! (`R`, `R*`), the d0 sweep (T_P*, T_R*), the deltas at AAPD's detections, Table AAPD
//! (T_P, T_R, the best T_R*) and the swarm sizes of each suppression variant.

use swarm_protocol::scenario::Suppression;

use super::aggregate::{AapdRow, Aggregate, Deltas, SizesCell};
use super::experiments::{self, d0_values, Experiment, Setup, BASES_FAULTS, BEST_SUPPRESSION};
use super::paper;
use super::stats::{median_f64, summary};

/// The experiment list the aggregate covers, by name.
pub fn names(experiments: &[Experiment]) -> String {
    experiments.iter().map(|e| e.name()).collect::<Vec<_>>().join(", ")
}

/// A number as the tables print it: `7.5`, `10`, `-` for none.
pub fn num(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{}", (v * 100.0).round() / 100.0))
}

/// A number as the CSV tables hold it: rounded as [`num`] rounds it, an empty cell for
/// none (pandas reads it as NaN, and the column stays numeric).
pub fn csv_num(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| num(Some(v)))
}

/// A percentage as the CSV tables hold it: a whole number, signed only when negative, an
/// empty cell for none.
pub fn csv_pct(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{}", v.round() + 0.0))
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
    paper::TABLE_BASES[faults][setup]
}

/// Table Deltas (Fig AAPD_Dets): quartiles of delta at detection, motor and sensor.
fn deltas_table(d: &Deltas) -> (String, String) {
    let mut csv = String::from("kind,detections,q1,median,q3,paper_median\n");
    let mut md = String::from("| kind | detections | ours: median delta | IQR | the paper's median |\n| --- | ---: | ---: | --- | ---: |\n");
    for (kind, v, paper) in
        [("motor", &d.motor, paper::MEDIAN_DELTA_MOTOR), ("sensor", &d.sensor, paper::MEDIAN_DELTA_SENSOR)]
    {
        match summary(v) {
            Some(s) => {
                csv += &format!("{kind},{},{:.3},{:.3},{:.3},{paper}\n", s.count, s.q1, s.median, s.q3);
                md += &format!(
                    "| {kind} | {} | {:.2} | [{:.2}, {:.2}] | {paper} |\n",
                    s.count, s.median, s.q1, s.q3
                );
            }
            None => {
                csv += &format!("{kind},0,,,,{paper}\n");
                md += &format!("| {kind} | 0 | - | - | {paper} |\n");
            }
        }
    }
    md += &format!("\n{} trials; {} false detections.\n\n", d.trials, d.false_detections);
    (csv, md)
}

/// Table AAPD: T_P and T_R against the best T_R* of the d0 sweep, per setup.
fn aapd_table(rows: &[AapdRow]) -> (String, String) {
    let setups = Setup::all();
    let mut csv = String::from("algorithm,arena,robots,median_T_P,median_T_R,best_T_R_star,best_d0,ours_vs_T_R_pct,paper_vs_T_R_pct,ours_vs_best_T_R_star_pct,paper_vs_best_T_R_star_pct,trials\n");
    let mut md = String::from("Median resources per robot with AAPD, and the % difference of T_P's median against T_R's and the best T_R*'s: ours / the paper's. The best T_R* is the sweep's highest T_R* median of the setup (the lowest d0 among ties); a % of a zero median is undefined (--).\n\n| setup | T_P | T_R | best T_R* (d0) | T_P vs T_R | T_P vs best T_R* |\n| --- | ---: | ---: | ---: | ---: | ---: |\n");
    for a in rows {
        let s = &setups[a.setup];
        let (ptr, pstar) = paper::table_aapd(a.setup);
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            experiments::alg_name(s.algorithm),
            s.arena.name(),
            s.robots,
            csv_num(a.tp),
            csv_num(a.tr),
            csv_num(a.best_tr_star.map(|b| b.0)),
            a.best_tr_star.map_or(String::new(), |b| format!("{:.1}", b.1)),
            csv_pct(a.vs_tr),
            csv_pct(ptr),
            csv_pct(a.vs_tr_star),
            csv_pct(pstar),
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

/// The deltas and false detections of each suppression variant across swarm sizes.
fn sizes_table(cells: &[SizesCell]) -> (String, String) {
    let mut csv = String::from("suppression,exchange,algorithm,arena,robots,motor_detections,motor_q1,motor_median,motor_q3,sensor_detections,sensor_q1,sensor_median,sensor_q3,fault_free_detections,fault_free_robot_hours,false_per_10_robot_hours,trials\n");
    let quartiles = |v: &[f64]| match summary(v) {
        Some(s) => format!("{},{:.3},{:.3},{:.3}", s.count, s.q1, s.median, s.q3),
        None => "0,,,".into(),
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
            s.arena.name(),
            s.robots,
            quartiles(&c.motor),
            quartiles(&c.sensor),
            c.false_detections,
            c.robot_hours,
            c.false_per_10_robot_hours().map_or(String::new(), |v| format!("{v:.2}")),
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
    let mut out = Vec::new();
    if !agg.bases.is_empty() {
        let (csv, md) = bases_table(agg);
        out.push(("table-bases".to_string(), csv, md));
    }
    if !agg.sweep.is_empty() {
        let (csv, md) = sweep_table(agg);
        out.push(("d0-sweep".to_string(), csv, md));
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

/// Table Bases: `R` of normal and `R*` of afflicted robots, ours / the paper's.
fn bases_table(agg: &Aggregate) -> (String, String) {
    let setups = Setup::all();
    let mut csv = String::from(
        "algorithm,arena,robots,faults,ours_R,paper_R,ours_R_star,paper_R_star,ours_median_total,trials\n",
    );
    for c in &agg.bases {
        let s = &setups[c.setup];
        let (pr, ps) = paper_bases(c.faults, c.setup);
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            experiments::alg_name(s.algorithm),
            s.arena.name(),
            s.robots,
            BASES_FAULTS[c.faults],
            csv_num(c.r),
            pr,
            csv_num(c.r_star),
            csv_num(ps),
            csv_num(c.total),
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
    (csv, md)
}

/// The d0 sweep: median resources per robot against d0, T_P* / T_R*.
fn sweep_table(agg: &Aggregate) -> (String, String) {
    let setups = Setup::all();
    let mut csv =
        String::from("algorithm,arena,robots,resolution,d0,median_resources_per_robot,median_total,trials\n");
    for p in &agg.sweep {
        let s = &setups[p.setup];
        csv += &format!(
            "{},{},{},{},{:.1},{},{},{}\n",
            experiments::alg_name(s.algorithm),
            s.arena.name(),
            s.robots,
            if p.predictive { "T_P*" } else { "T_R*" },
            p.d0,
            csv_num(p.median),
            csv_num(p.total),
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
    (csv, md + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_as_the_tables_print_them() {
        assert_eq!(pct_cell(Some(64.2)), "+64");
        assert_eq!(pct_cell(Some(-6.0)), "-6");
        assert_eq!(pct_cell(Some(-0.2)), "0");
        assert_eq!(num(Some(7.5)), "7.5");
        assert_eq!((csv_num(None), csv_num(Some(0.52750000001))), (String::new(), "0.53".to_string()));
        assert_eq!(
            [csv_pct(Some(450.2)), csv_pct(Some(-6.0)), csv_pct(Some(-0.2)), csv_pct(None)],
            ["450", "-6", "0", ""]
        );
    }
}
