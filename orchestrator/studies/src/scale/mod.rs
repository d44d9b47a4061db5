//! `swarm scale`: how the cost of the swarm and of its detector's window exchange grow
//! with `N`, across processes and in one, and what a local exchange costs in detection
//! quality. Beyond the paper.
//!
//! - [`model`]: the analytic load model (messages and bytes from the protocol);
//! - [`measure`]: one grid point, measured, with the model's counts checked against it;
//! - [`fit`]: growth exponents;
//! - [`policy`]: the global-versus-local trade-off (deltas, false detections, T_P);
//! - [`split`]: a point split over domains: its gateways' figures against their model;
//! - [`study`]: what the study is asked to do, and the keys of its grid points;
//! - [`points`]: the grid points on record;
//! - [`tables`], [`csv`], [`plots`]: Markdown tables, CSV and figures; [`across`]: the
//!   runs split over domains; [`doc`]: `COMMUNICATION.md`; [`report`]: writes them all;
//! - [`error`]: why a study stopped.
//!
//! Every finished grid point is appended to `points.jsonl` (and every policy trial to
//! `policy-trials.csv`) as it finishes: an interrupted study keeps them and a rerun with
//! the same output directory skips them.

pub mod across;
pub mod csv;
pub mod doc;
pub mod error;
pub mod fit;
pub mod measure;
pub mod model;
pub mod plots;
pub mod points;
pub mod policy;
pub mod report;
pub mod split;
pub mod study;
pub mod tables;

use std::collections::HashSet;
use std::path::PathBuf;

use swarm_protocol::Scenario;

pub use error::ScaleError;
pub use points::read_points;
pub use study::{grid_scenario, ScaleStudy};

use measure::{MeasureError, Point};
use points::PointLog;
use policy::PolicyRow;
use study::{key_of, point_key, split_key};
use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::IpcOptions;
use swarm_orchestrator::Transport;

/// What a study produced.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Every grid point (those of earlier runs too).
    pub points: Vec<Point>,
    /// The trade-off table.
    pub trade_off: Vec<PolicyRow>,
    /// Grid points or trials that failed now.
    pub failures: Vec<String>,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Ctrl-C stopped the study: the outputs hold what finished before it.
    pub interrupted: bool,
}

/// A grid point: its scenario, transport, seed, policy label and domains (1: not split).
type Todo = (Scenario, Transport, u64, String, u32);

/// Every grid point of `study` with its key, in grid order: each ipc point right before
/// its splits over [`ScaleStudy::domains`].
fn grid(study: &ScaleStudy) -> Vec<(Todo, String)> {
    let mut grid = Vec::new();
    for &n in &study.robots {
        for policy in &study.policies {
            let s = grid_scenario(study, n, policy);
            for &t in &study.transports {
                let splits = if t == Transport::Ipc { study.domains.as_slice() } else { &[] };
                for seed in 1..=study.seeds {
                    let k = point_key(n, t, &policy.label(), seed, s.ticks() as f64, s.arena.scale);
                    for &d in std::iter::once(&1).chain(splits) {
                        grid.push(((s.clone(), t, seed, policy.label(), d), split_key(k.clone(), d)));
                    }
                }
            }
        }
    }
    grid
}

/// Every grid point of `study` whose key is not in `done`, in grid order.
fn todo(study: &ScaleStudy, done: &HashSet<String>) -> Vec<Todo> {
    grid(study).into_iter().filter(|(_, k)| !done.contains(k)).map(|(t, _)| t).collect()
}

/// The keys of every grid point of `study`: only these go into its outputs.
fn wanted(study: &ScaleStudy) -> HashSet<String> {
    grid(study).into_iter().map(|(_, k)| k).collect()
}

/// The progress line of a finished point.
fn progress_line(p: &Point) -> String {
    format!(
        "{}x real time, tick p50 {:.0} us, {:.1} kB handed per robot per tick{}{}",
        tables::number(p.real_time_factor),
        p.tick_p50_us,
        p.delivered_bytes_per_tick_per_robot / 1e3,
        p.split.as_ref().map_or(String::new(), |s| format!(
            ", {:.1} kB bridged per tick{}",
            s.bridged_bytes_per_tick / 1e3,
            s.added_tick_p50_us.map_or(String::new(), |a| format!(", {a:+.0} us p50 against one domain"))
        )),
        if p.model_exact { String::new() } else { format!(", MODEL DIFFERS: {}", p.model_mismatch) }
    )
}

/// Measures every point of `todo`, appending each to `log` as it finishes; returns the
/// failures and whether Ctrl-C stopped it.
fn measure_grid(
    study: &ScaleStudy,
    todo: Vec<Todo>,
    log: &mut PointLog,
    points: &mut Vec<Point>,
) -> Result<(Vec<String>, bool), ScaleError> {
    let unsplit = IpcOptions { agent_timeout_ms: study.agent_timeout_ms, ..IpcOptions::default() };
    let mut failures = Vec::new();
    let total = todo.len();
    for (i, (s, t, seed, label, d)) in todo.into_iter().enumerate() {
        let n = s.trial.robots;
        let over = if d > 1 { format!(" over {d} domains") } else { String::new() };
        let what = format!("N = {n} {} {label} seed {seed}{over}", t.name());
        let ipc =
            IpcOptions { domains: (d > 1).then(|| Domains::round_robin(n as usize, d)), ..unsplit.clone() };
        match measure::measure(&s, seed, t, &ipc) {
            Ok(mut p) => {
                let base = point_key(n, t, &label, seed, s.ticks() as f64, s.arena.scale);
                if let Some(one) = points.iter().find(|q| q.split.is_none() && key_of(q) == base) {
                    p.beside(one);
                }
                if study.progress {
                    eprintln!("[{}/{total}] {what}: {}", i + 1, progress_line(&p));
                }
                log.append(&p)?;
                points.push(p);
            }
            Err(MeasureError::Interrupted) => {
                eprintln!("[{}/{total}] {what}: interrupted; the study stops, keeping what finished", i + 1);
                return Ok((failures, true));
            }
            Err(e) => {
                eprintln!("[{}/{total}] {what}: failed: {e}", i + 1);
                failures.push(format!("{what}: {e}"));
            }
        }
    }
    Ok((failures, false))
}

/// Runs the study and writes every output.
pub fn run(study: &ScaleStudy) -> Result<Outcome, ScaleError> {
    std::fs::create_dir_all(&study.out).map_err(crate::files::FileError::on("create", &study.out))?;
    let store = study.out.join("points.jsonl");
    let mut points = read_points(&store)?;
    let done: HashSet<String> = points.iter().map(key_of).collect();
    let mut log = PointLog::open(&store)?;
    let (mut failures, interrupted) = measure_grid(study, todo(study, &done), &mut log, &mut points)?;
    let mut trade_off = Vec::new();
    if let Some(po) = study.trade_off.as_ref().filter(|_| !interrupted) {
        let (rows, failed) = policy::run(po, &study.out.join("policy-trials.csv"), study.progress)?;
        if failed > 0 {
            failures.push(format!("{failed} trade-off trials failed (see above); their cells pool the rest"));
        }
        trade_off = rows;
    }
    // only this study's points go into its outputs (an earlier run may have kept others)
    let wanted = wanted(study);
    points.retain(|p| wanted.contains(&key_of(p)));
    let written = report::write_all(study, &points, &trade_off, &failures)?;
    Ok(Outcome { points, trade_off, failures, written, interrupted })
}
