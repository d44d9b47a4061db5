//! The study's Markdown tables: the grid's medians, the growth exponents, the model beside
//! the measurement and the trade-off of the exchange policies.

use std::collections::BTreeMap;

use super::fit::{growth_exponent, median_f64};
use super::measure::Point;
use super::model::{per_robot, predicted_neighbours};
use super::policy::PolicyRow;
use super::study::{grid_scenario, policy_of, ScaleStudy};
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
pub type SeriesKey = (Transport, String);

/// Medians over seeds: series -> N -> metric index -> median.
pub fn medians(points: &[Point]) -> BTreeMap<SeriesKey, BTreeMap<u32, Vec<Option<f64>>>> {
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

/// `x` with the digits its size warrants: none from 100, one from 1, three below (a
/// real-time factor of a large swarm is below 1).
pub fn number(x: f64) -> String {
    match x.abs() {
        a if a >= 100.0 => format!("{x:.0}"),
        a if a >= 1.0 => format!("{x:.1}"),
        _ => format!("{x:.3}"),
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or("-".into(), number)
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
