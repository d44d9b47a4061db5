//! `swarm bench-ipc`: ipc trials of growing N, and an event ping-pong between two
//! processes measured in the same run as the floor of what one wake-up costs.

use std::process::Stdio;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use swarm_protocol::{Exchange, Scenario};

use super::error::IpcError;
use super::figures::{load_average, Communication, Latency, ProcessFigures};
use super::options::IpcOptions;
use super::services::{clean_up_run, make_node, run_config, service_name, Svc};

/// One row of the table: one trial.
#[derive(Clone, Debug)]
pub struct BenchRow {
    /// Robots.
    pub n: u32,
    /// The window-exchange policy.
    pub exchange: Exchange,
    /// The machine's load average over the minute before the trial, if known.
    pub load_1min: Option<f64>,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Tick latency, wall.
    pub latency: Latency,
    /// Wake-ups of all processes per tick.
    pub wakeups_per_tick: f64,
    /// Mean CPU seconds per agent process over the trial.
    pub cpu_per_agent_s: f64,
    /// Mean CPU microseconds per agent process per tick, its start-up included.
    pub cpu_per_agent_tick_us: f64,
    /// Of them, those of its ticks: its start-up (before its first tick) excluded.
    pub cpu_per_agent_tick_only_us: f64,
    /// CPU seconds of the world process.
    pub cpu_world_s: f64,
    /// Peak resident set sizes of every process of the run summed, kB (the orchestrator's
    /// is this process's, the largest of all rows so far): pages that processes share
    /// count once for each.
    pub peak_rss_sum_kb: u64,
    /// Files of the run in /dev/shm at the end of the tick loop; `None` where the world
    /// did not count them (a run stopped early).
    pub shm_files: Option<u64>,
}

impl BenchRow {
    /// The row of a trial of `n` robots under `exchange` from its `communication` section.
    pub fn of(n: u32, exchange: Exchange, load_1min: Option<f64>, c: &Communication) -> Self {
        let agents: Vec<_> = c.processes.iter().filter(|p| p.role.starts_with("agent")).collect();
        let mean = |cpu: &dyn Fn(&ProcessFigures) -> f64| {
            agents.iter().map(|p| cpu(p)).sum::<f64>() / agents.len().max(1) as f64
        };
        let cpu_per_agent_s = mean(&|p| p.cpu_s);
        let per_tick = |cpu_s: f64| cpu_s / c.ticks.max(1) as f64 * 1e6;
        Self {
            n,
            exchange,
            load_1min,
            real_time_factor: c.real_time_factor,
            latency: c.tick_latency,
            wakeups_per_tick: c.wakeups.per_tick,
            cpu_per_agent_s,
            cpu_per_agent_tick_us: per_tick(cpu_per_agent_s),
            cpu_per_agent_tick_only_us: per_tick(mean(&|p| p.cpu_s - p.startup_cpu_s)),
            cpu_world_s: c.processes.iter().find(|p| p.role == "world").map_or(0.0, |p| p.cpu_s),
            peak_rss_sum_kb: c.processes.iter().map(|p| p.peak_rss_kb).sum(),
            shm_files: (c.shared_memory.files > 0).then_some(c.shared_memory.files),
        }
    }
}

fn ports(node: &Node<Svc>, out: &str, inp: &str) -> Result<(Notifier<Svc>, Listener<Svc>), IpcError> {
    let ev = |name: &str| {
        node.service_builder(&service_name(name)?)
            .event()
            .max_listeners(1)
            .max_notifiers(1)
            .max_nodes(2)
            .open_or_create()
            .map_err(|e| IpcError::shared_memory("ping-pong event", e))
    };
    let tx = ev(out)?.notifier_builder().create().map_err(|e| IpcError::shared_memory("notifier", e))?;
    let rx = ev(inp)?.listener_builder().create().map_err(|e| IpcError::shared_memory("listener", e))?;
    Ok((tx, rx))
}

/// `swarm __pong RUN_ID`: answers every ping until a pause of a second.
pub fn pong_main(run_id: &str) -> Result<(), IpcError> {
    let cfg = run_config(run_id)?;
    let node = make_node(&cfg, "pong")?;
    let (tx, rx) = ports(&node, "bench/pong", "bench/ping")?;
    tx.notify().map_err(|e| IpcError::messaging("sending the hello", e))?;
    loop {
        let got = rx
            .timed_wait(|_| {}, Duration::from_secs(1))
            .map_err(|e| IpcError::messaging("waiting for a ping", e))?;
        if got == 0 {
            return Ok(());
        }
        tx.notify().map_err(|e| IpcError::messaging("answering a ping", e))?;
    }
}

/// Round trips of an event between this process and a child: `Listener::timed_wait` on
/// both sides, as the tick protocol waits.
pub fn ping_pong(round_trips: usize) -> Result<Latency, IpcError> {
    let run_id = format!("pp{:x}", std::process::id());
    let result = (|| {
        super::launcher::prepare(&run_id)?;
        let cfg = run_config(&run_id)?;
        let node = make_node(&cfg, "ping")?;
        let (tx, rx) = ports(&node, "bench/ping", "bench/pong")?;
        let exe = std::env::current_exe().map_err(|e| IpcError::NoExecutable(e.to_string()))?;
        let mut child =
            std::process::Command::new(&exe).args(["__pong", &run_id]).stdin(Stdio::null()).spawn().map_err(
                |e| IpcError::Spawn {
                    process: format!("[\"__pong\", {run_id:?}]"),
                    exe: exe.display().to_string(),
                    detail: e.to_string(),
                },
            )?;
        let mut lat = Vec::with_capacity(round_trips);
        let r = (|| {
            if rx
                .timed_wait(|_| {}, Duration::from_secs(10))
                .map_err(|e| IpcError::messaging("waiting for the hello", e))?
                == 0
            {
                return Err(IpcError::DidNotStart("pong".into()));
            }
            for k in 0..round_trips + round_trips / 10 {
                let t = Instant::now();
                tx.notify().map_err(|e| IpcError::messaging("sending a ping", e))?;
                while rx
                    .timed_wait(|_| {}, Duration::from_secs(2))
                    .map_err(|e| IpcError::messaging("waiting for the pong", e))?
                    == 0
                {}
                if k >= round_trips / 10 {
                    lat.push(t.elapsed().as_nanos() as u64);
                }
            }
            Ok(())
        })();
        let _ = child.wait();
        r?;
        Ok(Latency::of(&mut lat))
    })();
    clean_up_run(&run_id);
    result
}

/// The table's columns, with the widths of their cells.
const COLUMNS: [(&str, usize); 14] = [
    ("N", 4),
    ("exchange", 8),
    ("load 1m", 7),
    ("x realtime", 10),
    ("p50 us", 9),
    ("p99 us", 9),
    ("wakeups/tick", 12),
    ("CPU/agent s", 11),
    ("CPU/agent/tick us", 17),
    ("ticks only us", 13),
    ("CPU world s", 11),
    ("peak RSS sum MB", 15),
    ("shm files", 9),
    ("N*rtt/cores us", 14),
];

/// One line of the table: `cells` right-aligned under [`COLUMNS`].
fn line(cells: &[String]) -> String {
    let cells = cells.iter().zip(COLUMNS).map(|(c, (_, w))| format!("{c:>w$}"));
    cells.collect::<Vec<_>>().join(" ")
}

/// The cells of `row`; `floor_us`: N x the event round trip / cores, the wake-ups' floor.
fn cells(row: &BenchRow, floor_us: f64) -> Vec<String> {
    vec![
        row.n.to_string(),
        row.exchange.name().to_string(),
        row.load_1min.map_or("-".into(), |l| format!("{l:.1}")),
        format!("{:.1}", row.real_time_factor),
        format!("{:.1}", row.latency.p50_us),
        format!("{:.1}", row.latency.p99_us),
        format!("{:.2}", row.wakeups_per_tick),
        format!("{:.3}", row.cpu_per_agent_s),
        format!("{:.1}", row.cpu_per_agent_tick_us),
        format!("{:.1}", row.cpu_per_agent_tick_only_us),
        format!("{:.3}", row.cpu_world_s),
        format!("{:.0}", row.peak_rss_sum_kb as f64 / 1024.0),
        row.shm_files.map_or("-".into(), |f| f.to_string()),
        format!("{floor_us:.1}"),
    ]
}

/// Runs one ipc trial of each of `scenarios` with `seed`, after an event ping-pong as the
/// floor of a wake-up, and prints the table, a row per trial as it ends. A trial the
/// machine cannot hold is refused before any runs.
pub fn run(scenarios: &[Scenario], seed: u64) -> Result<Vec<BenchRow>, IpcError> {
    for s in scenarios {
        super::launcher::refuse_what_cannot_fit(s)?;
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let rtt = ping_pong(20_000)?;
    println!(
        "event ping-pong (Listener::timed_wait, two processes): p50 {:.1} us, mean {:.1} us, p99 {:.1} us; {cores} cores",
        rtt.p50_us, rtt.mean_us, rtt.p99_us
    );
    println!("{}", line(&COLUMNS.map(|(name, _)| name.to_string())));
    let mut rows = Vec::new();
    for s in scenarios {
        let load = load_average().map(|l| l[0]);
        let r = super::launcher::run(s, seed, &IpcOptions::default())?;
        let c = r.communication.expect("ipc results carry figures");
        let row = BenchRow::of(s.trial.robots, s.communication.exchange, load, &c);
        println!("{}", line(&cells(&row, s.trial.robots as f64 * rtt.mean_us / cores as f64)));
        rows.push(row);
    }
    Ok(rows)
}
