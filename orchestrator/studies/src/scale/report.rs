//! The study's outputs: `scale.csv`, `trade-off.csv`, `scale.md`, the plots (PNG and SVG)
//! and `COMMUNICATION.md`.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::fit::{growth_exponent, median_f64};
use super::measure::Point;
use super::model::{per_robot, predicted_neighbours};
use super::policy::PolicyRow;
use super::{grid_scenario, policy_of, ScaleStudy};
use crate::campaign::figures::{both, Res};
use swarm_orchestrator::Transport;

/// A metric of the grid: its column, its label, and how to read it off a point.
pub struct Metric {
    /// Column name.
    pub name: &'static str,
    /// Axis label.
    pub label: &'static str,
    /// The value, if the point's transport measures it.
    pub get: fn(&Point) -> Option<f64>,
}

/// The metrics plotted and fitted against `N`.
pub const METRICS: &[Metric] = &[
    Metric { name: "real_time_factor", label: "x real time", get: |p| Some(p.real_time_factor) },
    Metric { name: "tick_p50_us", label: "tick p50 (us)", get: |p| Some(p.tick_p50_us) },
    Metric { name: "tick_p99_us", label: "tick p99 (us)", get: |p| Some(p.tick_p99_us) },
    Metric { name: "wakeups_per_tick", label: "wake-ups / tick", get: |p| p.wakeups_per_tick },
    Metric { name: "messages_per_tick", label: "messages / tick", get: |p| p.messages_per_tick },
    Metric {
        name: "published_bytes_per_tick_per_robot",
        label: "bytes sent / tick / robot",
        get: |p| p.published_bytes_per_tick_per_robot,
    },
    Metric {
        name: "delivered_bytes_per_tick_per_robot",
        label: "bytes handed / tick / robot",
        get: |p| Some(p.delivered_bytes_per_tick_per_robot),
    },
    Metric {
        name: "cpu_per_agent_per_tick_us",
        label: "CPU / agent / tick (us)",
        get: |p| p.cpu_per_agent_per_tick_us,
    },
    Metric { name: "agent_startup_cpu_s", label: "agent start-up CPU (s)", get: |p| p.agent_startup_cpu_s },
    Metric { name: "shm_reserved_mb", label: "shared memory reserved (MB)", get: |p| p.shm_reserved_mb },
    Metric { name: "shm_touched_mb", label: "shared memory touched (MB)", get: |p| p.shm_touched_mb },
    Metric {
        name: "matches_per_update",
        label: "m(p, W) per robot per update",
        get: |p| Some(p.matches_per_update),
    },
    Metric { name: "update_step_us", label: "agent step on an update tick (us)", get: |p| p.update_step_us },
];

/// A series: one transport and one policy.
type SeriesKey = (Transport, String);

/// Medians over seeds: series -> N -> metric index -> median.
fn medians(points: &[Point]) -> BTreeMap<SeriesKey, BTreeMap<u32, Vec<Option<f64>>>> {
    let mut groups: BTreeMap<SeriesKey, BTreeMap<u32, Vec<&Point>>> = BTreeMap::new();
    for p in points {
        groups.entry((p.transport, policy_of(p))).or_default().entry(p.n).or_default().push(p);
    }
    groups
        .into_iter()
        .map(|(k, by_n)| {
            let m = by_n
                .into_iter()
                .map(|(n, ps)| {
                    let v = METRICS
                        .iter()
                        .map(|m| median_f64(&ps.iter().filter_map(|p| (m.get)(p)).collect::<Vec<_>>()))
                        .collect();
                    (n, v)
                })
                .collect();
            (k, m)
        })
        .collect()
}

fn cell(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(x) if x.abs() >= 100.0 => format!("{x:.0}"),
        Some(x) if x.abs() >= 1.0 => format!("{x:.1}"),
        Some(x) => format!("{x:.3}"),
    }
}

fn csv_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.replace(',', ";"),
        serde_json::Value::Array(a) => a.iter().map(csv_value).collect::<Vec<_>>().join(" "),
        other => other.to_string(),
    }
}

/// Rows of serialisable structs as CSV (header from the first row's fields).
fn to_csv<T: serde::Serialize>(rows: &[T]) -> String {
    let values: Vec<serde_json::Map<String, serde_json::Value>> = rows
        .iter()
        .filter_map(|r| match serde_json::to_value(r) {
            Ok(serde_json::Value::Object(m)) => Some(m),
            _ => None,
        })
        .collect();
    let Some(first) = values.first() else { return String::new() };
    // the columns that name a row first, then the rest in name order
    const FIRST: [&str; 6] = ["policy", "transport", "exchange", "range_m", "n", "seed"];
    let mut keys: Vec<&String> =
        FIRST.iter().filter_map(|k| first.get_key_value(*k).map(|(k, _)| k)).collect();
    keys.extend(first.keys().filter(|k| !FIRST.contains(&k.as_str())));
    let mut out = keys.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(",") + "\n";
    for m in &values {
        out += &keys.iter().map(|k| m.get(*k).map_or(String::new(), csv_value)).collect::<Vec<_>>().join(",");
        out.push('\n');
    }
    out
}

/// The median over seeds of `get` for one transport, policy and `n` (`None` if no point
/// of them has the figure).
pub fn median_at(
    points: &[Point],
    transport: Transport,
    policy: &str,
    n: u32,
    get: fn(&Point) -> Option<f64>,
) -> Option<f64> {
    let v: Vec<f64> = points
        .iter()
        .filter(|p| p.transport == transport && policy_of(p) == policy && p.n == n)
        .filter_map(get)
        .collect();
    median_f64(&v)
}

/// The grid table (medians over seeds) in Markdown.
pub fn grid_table(points: &[Point]) -> String {
    let shown = [0usize, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12];
    let mut md = String::from("| transport | exchange | N | neighbours |");
    for &i in &shown {
        md += &format!(" {} |", METRICS[i].label);
    }
    md += "\n| --- | --- | ---: | ---: |";
    md += &" ---: |".repeat(shown.len());
    md.push('\n');
    for ((t, pol), by_n) in medians(points) {
        for (n, v) in by_n {
            md += &format!(
                "| {t} | {pol} | {n} | {} |",
                cell(median_at(points, t, &pol, n, |p| Some(p.neighbours)))
            );
            for &i in &shown {
                md += &format!(" {} |", cell(v[i]));
            }
            md.push('\n');
        }
    }
    md
}

/// The growth exponents `b` of `metric ~ N^b`, per series, in Markdown.
pub fn exponent_table(points: &[Point]) -> String {
    let med = medians(points);
    let mut md = String::from("| metric |");
    for (t, pol) in med.keys() {
        md += &format!(" {t} {pol} |");
    }
    md += "\n| --- |";
    md += &" ---: |".repeat(med.len());
    md.push('\n');
    for (i, m) in METRICS.iter().enumerate() {
        md += &format!("| {} |", m.label);
        for by_n in med.values() {
            let pts: Vec<(f64, f64)> =
                by_n.iter().filter_map(|(n, v)| v[i].map(|y| (*n as f64, y))).collect();
            md += &format!(" {} |", growth_exponent(&pts).map_or("-".into(), |b| format!("{b:.2}")));
        }
        md.push('\n');
    }
    md
}

/// The model beside the measurement: whole-run counts (exact) and steady-state bytes
/// per robot per tick and per 50 s round.
pub fn model_table(study: &ScaleStudy, points: &[Point]) -> String {
    let mut md = String::from(
        "| transport | exchange | N | runs with exact counts | neighbours (measured) | neighbours (uniform-spread prediction) | bytes handed / robot / tick: model | measured (run mean) | bytes handed / robot / 50 s round: model | bytes sent / robot / tick: model | measured | messages / tick: model | measured |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mut groups: BTreeMap<(Transport, String, u32), Vec<&Point>> = BTreeMap::new();
    for p in points {
        groups.entry((p.transport, policy_of(p), p.n)).or_default().push(p);
    }
    for ((t, pol, n), ps) in groups {
        let policy = study.policies.iter().find(|q| q.label() == pol).copied().unwrap_or(study.policies[0]);
        let s = grid_scenario(study, n, &policy);
        let k = median_f64(&ps.iter().map(|p| p.neighbours).collect::<Vec<_>>()).unwrap_or(0.0);
        let area = s.arena.width * s.arena.height * s.arena.scale * s.arena.scale;
        let predicted = match s.communication.exchange {
            swarm_protocol::Exchange::Global => (n - 1) as f64,
            swarm_protocol::Exchange::Local => predicted_neighbours(n as u64, s.communication.range_m, area),
        };
        let m = per_robot(&s, k);
        let measured =
            median_f64(&ps.iter().map(|p| p.delivered_bytes_per_tick_per_robot).collect::<Vec<_>>());
        let sent =
            median_f64(&ps.iter().filter_map(|p| p.published_bytes_per_tick_per_robot).collect::<Vec<_>>());
        // what a robot publishes, plus its observation from the world
        let sent_model = if t == Transport::Ipc {
            Some(m.sent_bytes_per_tick + m.observation_bytes_per_tick)
        } else {
            None
        };
        let msgs = median_f64(&ps.iter().filter_map(|p| p.messages_per_tick).collect::<Vec<_>>());
        let msgs_model = (t == Transport::Ipc).then_some(n as f64 * m.sent_messages_per_tick);
        md += &format!(
            "| {t} | {pol} | {n} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            ps.iter().filter(|p| p.model_exact).count(),
            ps.len(),
            cell(Some(k)),
            cell(Some(predicted)),
            cell(Some(m.delivered_bytes_per_tick)),
            cell(measured),
            cell(Some(m.delivered_bytes_per_round)),
            cell(sent_model),
            cell(sent),
            cell(msgs_model),
            cell(msgs),
        );
    }
    md
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.2}"))
}

fn iqr(v: Option<[f64; 2]>) -> String {
    v.map_or("-".into(), |[a, b]| format!("[{a:.2}, {b:.2}]"))
}

/// The trade-off table in Markdown.
pub fn trade_off_table(rows: &[PolicyRow]) -> String {
    let mut md = String::from(
        "| exchange | N | arena scale | neighbours | suppressing windows / update | bytes handed / robot / tick | motor delta median [IQR] (detections) | sensor delta median [IQR] (detections) | false detections / robot-hour (fault-free) | median resources per robot, T_P | median swarm total, T_P | trials |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: |\n",
    );
    for r in rows {
        md += &format!(
            "| {} | {} | {:.2} | {:.1} | {:.1} | {:.0} | {} {} ({}) | {} {} ({}) | {:.2} (of {:.1} h) | {} | {} | {} |\n",
            r.policy,
            r.n,
            r.arena_scale,
            r.neighbours,
            r.suppressors_per_update,
            r.delivered_bytes_per_tick_per_robot,
            opt(r.motor_delta_median),
            iqr(r.motor_delta_iqr),
            r.motor_detections,
            opt(r.sensor_delta_median),
            iqr(r.sensor_delta_iqr),
            r.sensor_detections,
            r.false_per_robot_hour,
            r.fault_free_robot_hours,
            opt(r.median_resources_tp),
            opt(r.median_total_tp),
            r.trials
        );
    }
    md
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn grid_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, points: &[Point]) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let med = medians(points);
    let panels = root.split_evenly((4, 4));
    for (i, (panel, m)) in panels.iter().zip(METRICS).enumerate() {
        let series: Vec<(String, Vec<(f64, f64)>)> = med
            .iter()
            .map(|((t, pol), by_n)| {
                let pts = by_n
                    .iter()
                    .filter_map(|(n, v)| v[i].filter(|y| *y > 0.0).map(|y| (*n as f64, y)))
                    .collect();
                (format!("{t} {pol}"), pts)
            })
            .collect();
        let all: Vec<&(f64, f64)> = series.iter().flat_map(|(_, p)| p).collect();
        if all.is_empty() {
            continue;
        }
        let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
        let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
        let mut chart = ChartBuilder::on(panel)
            .caption(m.label, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(52)
            .build_cartesian_2d((x0 * 0.8..x1 * 1.25).log_scale(), (y0 * 0.7..y1 * 1.4).log_scale())?;
        chart.configure_mesh().x_desc("N").x_labels(6).y_labels(6).draw()?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        }
        if i == 0 {
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        }
    }
    root.present()?;
    Ok(())
}

fn draw_policies<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    c: &mut ChartContext<'_, DB, Cartesian2d<LogCoord<f64>, Y>>,
    rows: &[PolicyRow],
    policies: &[String],
    get: fn(&PolicyRow) -> Option<f64>,
) -> Res
where
    DB::ErrorType: 'static,
{
    for (k, p) in policies.iter().enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f64, f64)> =
            rows.iter().filter(|r| &r.policy == p).filter_map(|r| get(r).map(|y| (r.n as f64, y))).collect();
        c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?
            .label(p.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        c.draw_series(pts.iter().map(|&q| Circle::new(q, 3, col.filled())))?;
    }
    Ok(())
}

fn trade_off_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, rows: &[PolicyRow]) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 4));
    type Get = fn(&PolicyRow) -> Option<f64>;
    let specs: [(&str, Get, bool); 4] = [
        ("median delta at detection (motor solid, sensor dashed)", |r| r.motor_delta_median, false),
        ("false detections / robot-hour (fault-free)", |r| Some(r.false_per_robot_hour), false),
        ("median resources per robot, T_P", |r| r.median_resources_tp, false),
        ("bytes handed / robot / tick", |r| Some(r.delivered_bytes_per_tick_per_robot), true),
    ];
    let mut policies: Vec<String> = rows.iter().map(|r| r.policy.clone()).collect();
    policies.dedup();
    for (panel, (title, get, log)) in panels.iter().zip(specs) {
        let ns: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
        let (x0, x1) = ns.iter().fold((f64::MAX, f64::MIN), |a, &n| (a.0.min(n), a.1.max(n)));
        let ys: Vec<f64> =
            rows.iter().filter_map(get).chain(rows.iter().filter_map(|r| r.sensor_delta_median)).collect();
        let y1 = ys.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-3) * 1.2;
        let mut b = ChartBuilder::on(panel);
        b.caption(title, ("sans-serif", 14)).margin(8).x_label_area_size(28).y_label_area_size(52);
        let x = (x0 * 0.8..x1 * 1.25).log_scale();
        if log {
            let y0 = rows.iter().filter_map(get).fold(f64::MAX, f64::min).max(1.0) * 0.5;
            let mut c = b.build_cartesian_2d(x, (y0..y1 * 2.0).log_scale())?;
            c.configure_mesh().x_desc("N").y_labels(5).draw()?;
            draw_policies(&mut c, rows, &policies, get)?;
            c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        } else {
            let mut c = b.build_cartesian_2d(x, 0.0..y1)?;
            c.configure_mesh().x_desc("N").draw()?;
            draw_policies(&mut c, rows, &policies, get)?;
            if title.starts_with("median delta") {
                for (k, p) in policies.iter().enumerate() {
                    let col = COLOURS[k % COLOURS.len()];
                    let pts: Vec<(f64, f64)> = rows
                        .iter()
                        .filter(|r| &r.policy == p)
                        .filter_map(|r| r.sensor_delta_median.map(|y| (r.n as f64, y)))
                        .collect();
                    c.draw_series(DashedLineSeries::new(pts, 6, 4, col.stroke_width(2)))?;
                }
            }
        }
    }
    root.present()?;
    Ok(())
}

/// `to` relative to the directory `from` (both made absolute first), for links in a
/// Markdown file that must not name this machine's paths.
pub fn relative(from: &Path, to: &Path) -> PathBuf {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (a, b) = (abs(from), abs(to));
    let (ac, bc): (Vec<Component>, Vec<Component>) = (a.components().collect(), b.components().collect());
    let common = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..ac.len() {
        out.push("..");
    }
    for c in &bc[common..] {
        out.push(c.as_os_str());
    }
    out
}

fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix("model name").map(|v| v.trim_start_matches([' ', '\t', ':']).to_string())
            })
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
    format!("{cores} cores ({cpu}); load average at the end {}", load.unwrap_or_else(|| "unknown".into()))
}

/// Writes every output; returns the files.
pub fn write_all(
    study: &ScaleStudy,
    points: &[Point],
    trade_off: &[PolicyRow],
    failures: &[String],
) -> Result<Vec<PathBuf>, String> {
    let out = &study.out;
    let mut written = Vec::new();
    let mut write = |name: &Path, text: &str| -> Result<(), String> {
        std::fs::write(name, text).map_err(|e| format!("cannot write {}: {e}", name.display()))?;
        written.push(name.to_path_buf());
        Ok(())
    };
    write(&out.join("scale.csv"), &to_csv(points))?;
    if !trade_off.is_empty() {
        write(&out.join("trade-off.csv"), &to_csv(trade_off))?;
    }
    let tables = format!(
        "## Grid (medians over seeds)\n\n{}\n## Growth exponents b of metric ~ N^b\n\n{}\n## Model against measurement\n\n{}\n",
        grid_table(points),
        exponent_table(points),
        model_table(study, points)
    );
    let trade = if trade_off.is_empty() {
        String::new()
    } else {
        format!("## Trade-off\n\n{}\n", trade_off_table(trade_off))
    };
    write(&out.join("scale.md"), &format!("# swarm scale\n\n{tables}{trade}"))?;
    if !points.is_empty() {
        both(out, "scale", (1800, 1600), |a| grid_figure(a, points), |a| grid_figure(a, points))?;
        written.push(out.join("scale.png"));
        written.push(out.join("scale.svg"));
    }
    if !trade_off.is_empty() {
        both(
            out,
            "trade-off",
            (1800, 450),
            |a| trade_off_figure(a, trade_off),
            |a| trade_off_figure(a, trade_off),
        )?;
        written.push(out.join("trade-off.png"));
        written.push(out.join("trade-off.svg"));
    }
    let doc_dir = study.doc.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(doc_dir).map_err(|e| format!("cannot create {}: {e}", doc_dir.display()))?;
    let link = match relative(doc_dir, out) {
        l if l.as_os_str().is_empty() => PathBuf::from("."),
        l => l,
    };
    let doc = super::doc::communication_md(study, points, trade_off, failures, &link, &tables, &machine());
    let doc_path = study.doc.clone();
    std::fs::write(&doc_path, doc).map_err(|e| format!("cannot write {}: {e}", doc_path.display()))?;
    written.push(doc_path);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_links_climb_and_descend() {
        assert_eq!(relative(Path::new("/a/b"), Path::new("/a/c/d")), PathBuf::from("../c/d"));
        assert_eq!(relative(Path::new("/a"), Path::new("/a/x")), PathBuf::from("x"));
    }

    #[test]
    fn csv_has_a_header_and_one_line_per_row() {
        let p = Point { n: 5, transport: Transport::Ipc, ..Point::default() };
        let csv = to_csv(&[p.clone(), p]);
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.starts_with("transport,exchange,range_m,n,seed,"), "{csv}");
    }
}
