//! `swarm scale`: how the cost of the swarm and of its detector's window exchange grow
//! with `N`, across processes and in one, and what a local exchange costs in detection
//! quality. Beyond the paper.
//!
//! - [`model`]: the analytic load model (messages and bytes from the protocol);
//! - [`measure`]: one grid point, measured, with the model's counts checked against it;
//! - [`fit`]: growth exponents;
//! - [`policy`]: the global-versus-local trade-off (deltas, false detections, T_P);
//! - [`report`]: CSV, Markdown and plots; [`doc`]: `COMMUNICATION.md`.
//!
//! Every finished grid point is appended to `points.jsonl` (and every policy trial to
//! `policy-trials.csv`) as it finishes: an interrupted study keeps them and a rerun with
//! the same output directory skips them.

pub mod doc;
pub mod fit;
pub mod measure;
pub mod model;
pub mod policy;
pub mod report;

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

use swarm_protocol::{Exchange, Scenario};

use measure::Point;
use policy::{Policy, PolicyRow, PolicyStudy};
use swarm_orchestrator::Transport;

use swarm_orchestrator::ipc::IpcOptions;

/// Everything `swarm scale` varies.
#[derive(Clone, Debug)]
pub struct ScaleStudy {
    /// Swarm sizes of the grid.
    pub robots: Vec<u32>,
    /// Transports of the grid.
    pub transports: Vec<Transport>,
    /// Exchange policies of the grid.
    pub policies: Vec<Policy>,
    /// Seeds `1..=seeds` per grid point.
    pub seeds: u64,
    /// Simulated seconds per grid trial.
    pub duration_s: f64,
    /// Robots per paper-sized arena for constant density (`None`: the paper's arena).
    pub density_robots: Option<u32>,
    /// The trade-off study (`None`: skipped).
    pub trade_off: Option<PolicyStudy>,
    /// Output directory.
    pub out: PathBuf,
    /// Where to write `COMMUNICATION.md` (its figures link into `out`).
    pub doc: PathBuf,
    /// The command line, for the report.
    pub command: String,
    /// Agent timeout of ipc runs, ms.
    pub agent_timeout_ms: u64,
    /// Show progress on stderr.
    pub progress: bool,
}

/// The scenario of a grid point (see [`policy::study_scenario`]).
pub fn grid_scenario(study: &ScaleStudy, n: u32, policy: &Policy) -> Scenario {
    policy::study_scenario(n, study.duration_s, study.density_robots, policy)
}

fn point_key(n: u32, transport: Transport, policy: &str, seed: u64, duration_s: f64, scale: f64) -> String {
    format!("{n}/{transport}/{policy}/{seed}/{duration_s}/{scale}")
}

fn policy_of(p: &Point) -> String {
    match p.range_m {
        Some(r) => Policy { exchange: Exchange::Local, range_m: r }.label(),
        None => "global".into(),
    }
}

/// The points already in `path` (lines that do not parse are skipped and reported).
pub fn read_points(path: &Path) -> Result<Vec<Point>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        match serde_json::from_str::<Point>(line) {
            Ok(p) => out.push(p),
            Err(e) => eprintln!("warning: {}:{}: not a grid point, skipped ({e})", path.display(), i + 1),
        }
    }
    Ok(out)
}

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

/// Runs the study and writes every output.
pub fn run(study: &ScaleStudy) -> Result<Outcome, String> {
    std::fs::create_dir_all(&study.out).map_err(|e| format!("cannot create {}: {e}", study.out.display()))?;
    let store = study.out.join("points.jsonl");
    let mut points = read_points(&store)?;
    let done: HashSet<String> = points
        .iter()
        .map(|p| point_key(p.n, p.transport, &policy_of(p), p.seed, p.ticks as f64, p.arena_scale))
        .collect();
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&store)
        .map_err(|e| format!("cannot open {}: {e}", store.display()))?;
    let ipc = IpcOptions { agent_timeout_ms: study.agent_timeout_ms, ..IpcOptions::default() };
    let mut todo = Vec::new();
    for &n in &study.robots {
        for policy in &study.policies {
            let s = grid_scenario(study, n, policy);
            for &t in &study.transports {
                for seed in 1..=study.seeds {
                    let k = point_key(n, t, &policy.label(), seed, s.ticks() as f64, s.arena.scale);
                    if !done.contains(&k) {
                        todo.push((s.clone(), t, seed, policy.label()));
                    }
                }
            }
        }
    }
    let mut failures = Vec::new();
    let mut interrupted = false;
    let total = todo.len();
    for (i, (s, t, seed, label)) in todo.into_iter().enumerate() {
        let what = format!("N = {} {} {label} seed {seed}", s.trial.robots, t.name());
        match measure::measure(&s, seed, t, &ipc) {
            Ok(p) => {
                if study.progress {
                    eprintln!(
                        "[{}/{total}] {what}: {:.0}x real time, tick p50 {:.0} us, {:.1} kB handed per robot per tick{}",
                        i + 1,
                        p.real_time_factor,
                        p.tick_p50_us,
                        p.delivered_bytes_per_tick_per_robot / 1e3,
                        if p.model_exact { String::new() } else { format!(", MODEL DIFFERS: {}", p.model_mismatch) }
                    );
                }
                let line = serde_json::to_string(&p).expect("a point serialises");
                writeln!(file, "{line}").map_err(|e| format!("cannot write {}: {e}", store.display()))?;
                file.flush().map_err(|e| format!("cannot write {}: {e}", store.display()))?;
                points.push(p);
            }
            Err(measure::MeasureError::Interrupted) => {
                eprintln!("[{}/{total}] {what}: interrupted; the study stops, keeping what finished", i + 1);
                interrupted = true;
                break;
            }
            Err(e) => {
                eprintln!("[{}/{total}] {what}: failed: {e}", i + 1);
                failures.push(format!("{what}: {e}"));
            }
        }
    }
    let mut trade_off = Vec::new();
    if let Some(po) = study.trade_off.as_ref().filter(|_| !interrupted) {
        let (rows, failed) = policy::run(po, &study.out.join("policy-trials.csv"), study.progress)?;
        if failed > 0 {
            failures.push(format!("{failed} trade-off trials failed (see above); their cells pool the rest"));
        }
        trade_off = rows;
    }
    let wanted: HashSet<String> = study
        .robots
        .iter()
        .flat_map(|&n| {
            study.policies.iter().flat_map(move |p| {
                let s = grid_scenario(study, n, p);
                study.transports.iter().flat_map(move |t| {
                    let s = s.clone();
                    (1..=study.seeds)
                        .map(move |seed| point_key(n, *t, &p.label(), seed, s.ticks() as f64, s.arena.scale))
                })
            })
        })
        .collect();
    // only this study's points go into its outputs (an earlier run may have kept others)
    points.retain(|p| {
        wanted.contains(&point_key(p.n, p.transport, &policy_of(p), p.seed, p.ticks as f64, p.arena_scale))
    });
    let written = report::write_all(study, &points, &trade_off, &failures)?;
    Ok(Outcome { points, trade_off, failures, written, interrupted })
}
