//! `swarm bench-ipc`: ipc trials of growing N, and an event ping-pong between two
//! processes measured in the same run as the floor of what one wake-up costs.

use std::process::Stdio;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use swarm_protocol::Scenario;

use super::error::IpcError;
use super::figures::Latency;
use super::options::IpcOptions;
use super::services::{clean_up_run, make_node, run_config, service_name, Svc};

/// One row of the table.
#[derive(Clone, Debug)]
pub struct BenchRow {
    /// Robots.
    pub n: u32,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Tick latency, wall.
    pub latency: Latency,
    /// Wake-ups of all processes per tick.
    pub wakeups_per_tick: f64,
    /// Mean CPU seconds per agent process over the trial.
    pub cpu_per_agent_s: f64,
    /// CPU seconds of the world process.
    pub cpu_world_s: f64,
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

/// Runs the benchmark and prints its table.
pub fn run(ns: &[u32], duration_s: f64, seed: u64) -> Result<Vec<BenchRow>, IpcError> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let rtt = ping_pong(20_000)?;
    println!(
        "event ping-pong (Listener::timed_wait, two processes): p50 {:.1} us, mean {:.1} us, p99 {:.1} us; {cores} cores",
        rtt.p50_us, rtt.mean_us, rtt.p99_us
    );
    println!(
        "{:>4} {:>10} {:>9} {:>9} {:>12} {:>12} {:>18} {:>12} {:>18}",
        "N",
        "x realtime",
        "p50 us",
        "p99 us",
        "wakeups/tick",
        "CPU/agent s",
        "CPU/agent/tick us",
        "CPU world s",
        "N*rtt/cores us"
    );
    let mut rows = Vec::new();
    for &n in ns {
        let mut s = Scenario::default();
        s.trial.robots = n;
        s.trial.duration_s = duration_s;
        let r = super::launcher::run(&s, seed, &IpcOptions::default())?;
        let c = r.communication.expect("ipc results carry figures");
        let agents: Vec<f64> =
            c.processes.iter().filter(|p| p.role.starts_with("agent")).map(|p| p.cpu_s).collect();
        let row = BenchRow {
            n,
            real_time_factor: c.real_time_factor,
            latency: c.tick_latency,
            wakeups_per_tick: c.wakeups.per_tick,
            cpu_per_agent_s: agents.iter().sum::<f64>() / agents.len().max(1) as f64,
            cpu_world_s: c.processes.iter().find(|p| p.role == "world").map_or(0.0, |p| p.cpu_s),
        };
        println!(
            "{:>4} {:>10.0} {:>9.1} {:>9.1} {:>12.2} {:>12.3} {:>18.1} {:>12.3} {:>18.1}",
            n,
            row.real_time_factor,
            row.latency.p50_us,
            row.latency.p99_us,
            row.wakeups_per_tick,
            row.cpu_per_agent_s,
            row.cpu_per_agent_s / c.ticks.max(1) as f64 * 1e6,
            row.cpu_world_s,
            n as f64 * rtt.mean_us / cores as f64
        );
        rows.push(row);
    }
    Ok(rows)
}
