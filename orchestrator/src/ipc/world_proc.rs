//! The world process (`swarm __world`): owns the [`World`], publishes each robot's
//! observation, waits for every live agent's command, steps, and supervises the agents.
//!
//! An agent whose node has died (SIGKILL, crash) is found by a dead-node sweep that runs
//! only when the commands stall; an agent alive but silent for longer than the agent
//! timeout (SIGSTOP, a hang) is given up on as well. Either way its robot gets no command
//! any more, which the world treats as "stand still".

use std::io::Read;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::cells::CellGrid;
use super::control::{read_frame, write_frame, Handoff, STOP_BYTE};
use super::names::{self, event, HELLO_TICK, RESUBSCRIBED_TICK};
use iceoryx2::prelude::*;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Command, RobotId};
use swarm_world::World;

use super::figures::{Death, Latency, ProcessFigures, WorldReport};
use super::services::{err, make_node, run_config, shared_memory_footprint, sweep_nodes, WorldPorts};
use super::IpcError;
use crate::results::TrialResults;

/// How long the world waits in one `Listener::timed_wait`.
const SLICE: Duration = Duration::from_millis(10);
/// Commands stalled this long: sweep for dead nodes (and again after as long).
const STALL: Duration = Duration::from_millis(40);

/// Raised by [`watch_stdin`].
#[derive(Clone, Default)]
pub(crate) struct StopFlags {
    /// Stop: the orchestrator asked, or is gone.
    pub stop: Arc<AtomicBool>,
    /// The orchestrator is gone (end of file on stdin): nobody else will clean up.
    pub orphaned: Arc<AtomicBool>,
}

impl StopFlags {
    pub fn stop(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
    pub fn orphaned(&self) -> bool {
        self.orphaned.load(Ordering::SeqCst)
    }
}

/// Watches stdin on a thread: the stop byte or end-of-file (the orchestrator is gone)
/// raise the returned flags.
pub(crate) fn watch_stdin(mut stdin: impl Read + Send + 'static) -> StopFlags {
    let flags = StopFlags::default();
    let f = flags.clone();
    std::thread::spawn(move || {
        let mut b = [0u8; 1];
        loop {
            match stdin.read(&mut b) {
                Ok(1) if b[0] == STOP_BYTE => break,
                Ok(1) => continue,
                _ => {
                    f.orphaned.store(true, Ordering::SeqCst);
                    break;
                }
            }
        }
        f.stop.store(true, Ordering::SeqCst);
    });
    flags
}

fn plausible(c: &Command, tick: u64) -> bool {
    c.fault_ignoring_robot(tick).is_none()
}

/// Runs the world process: hand-off from stdin, report to stdout.
pub fn main() -> Result<(), IpcError> {
    let mut stdin = std::io::stdin();
    let h: Handoff = read_frame(&mut stdin).map_err(|e| err("reading the hand-off", e))?;
    let stop = watch_stdin(stdin);
    let scenario = h.scenario().map_err(IpcError)?;
    let n = scenario.trial.robots as usize;
    let cfg = run_config(&h.run_id)?;
    let node = make_node(&cfg, names::WORLD_NODE)?;
    let ports =
        WorldPorts::create(&node, n, scenario.detector.kind == DetectorKind::Aapd, CellGrid::of(&scenario))?;
    let mut world = World::new(&scenario, h.seed).map_err(|e| IpcError(e.to_string()))?;
    let agent_timeout = Duration::from_millis(h.agent_timeout_ms.max(1));
    let local = CellGrid::of(&scenario).is_some();
    let min_tick_wall =
        if h.max_speed > 0.0 { Duration::from_secs_f64(scenario.dt() / h.max_speed) } else { Duration::ZERO };

    // with the test hook, keep draining a robot's channel after its command: the
    // malformed messages must all arrive within their tick to be counted as such
    let inject = h.inject_bad_at_tick != 0;
    let mut live = vec![true; n];
    let mut deaths: Vec<Death> = Vec::new();
    let mut wakeups = 0u64;
    let mut commands_received = 0u64;
    let mut commands_from_dead = 0u64;

    // Hello: every agent's ports exist before tick 0 (history is 0: nothing sent before
    // a subscriber connects would arrive).
    let mut hello = vec![false; n];
    let mut last_hello_sweep = Instant::now();
    let hello_deadline = Instant::now() + Duration::from_secs(30) + Duration::from_millis(100 * n as u64);
    while hello.iter().any(|h| !h) && !stop.stop() {
        if Instant::now() > hello_deadline {
            for (robot, _) in hello.iter().enumerate().filter(|(_, h)| !**h) {
                live[robot] = false;
                deaths.push(Death { robot: robot as u32, tick: 0, cause: "never started".into() });
            }
            break;
        }
        ports.cmd_listen.timed_wait(|_| {}, SLICE).map_err(|e| err("waiting for hellos", e))?;
        wakeups += 1;
        if last_hello_sweep.elapsed() >= Duration::from_millis(500) {
            // An agent that died before its hello must not hold the run up to the deadline.
            // Only when hellos stall: a sweep reads every node's details (about 1 ms per
            // 10 nodes), and start-up is busy enough.
            last_hello_sweep = Instant::now();
            let (_, dead) = sweep_nodes(&cfg)?;
            for robot in 0..n {
                if !hello[robot] && live[robot] && dead.iter().any(|d| *d == names::agent_node(robot as u32))
                {
                    live[robot] = false;
                    hello[robot] = true;
                    deaths.push(Death { robot: robot as u32, tick: 0, cause: "exited".into() });
                }
            }
        }
        for (robot, sub) in ports.cmd_sub.iter().enumerate() {
            while let Some(s) = sub.receive().map_err(|e| err("receiving hellos", e))? {
                commands_received += 1;
                if s.tick == HELLO_TICK && s.robot as usize == robot {
                    hello[robot] = true;
                    last_hello_sweep = Instant::now();
                }
            }
        }
    }

    let mut observations_sent = vec![0u64; n];
    let mut observation_notifies = vec![0u64; n];
    let mut latency_ns: Vec<u64> = Vec::with_capacity(scenario.ticks() as usize);
    let mut wire: Vec<Command> = Vec::with_capacity(2 * n);
    let mut have = vec![false; n];
    // robots that re-subscribe first this tick (local exchange), and those not yet done
    let (mut first, mut waiting) = (vec![false; n], vec![false; n]);
    let mut interrupted = false;
    let started = Instant::now();
    let startup_cpu_s = super::figures::cpu_seconds();
    for tick in 0..scenario.ticks() {
        if stop.stop() {
            interrupted = true;
            break;
        }
        let t0 = Instant::now();
        wire.clear();
        // Local exchange: a robot that was reset (repaired, or replaced and placed
        // elsewhere) re-subscribes to the cells around it before anyone sends this tick.
        for (f, o) in first.iter_mut().zip(world.observations()) {
            *f = local && o.has(swarm_protocol::message::obs_flags::RESET);
        }
        let resets = first.iter().any(|f| *f);
        for phase in [true, false] {
            if phase && !resets {
                continue;
            }
            waiting.fill(false);
            for (robot, obs) in world.observations().iter().enumerate() {
                if !live[robot] || first[robot] != phase {
                    continue;
                }
                let sample = ports.obs_pub[robot].loan_uninit().map_err(|e| err("loan observation", e))?;
                sample.write_payload(*obs).send().map_err(|e| err("send observation", e))?;
                observations_sent[robot] += 1;
                ports.obs_notify[robot].notify().map_err(|e| err("notify agent", e))?;
                observation_notifies[robot] += 1;
                waiting[robot] = phase;
            }
            let deadline = Instant::now() + agent_timeout;
            while waiting.iter().any(|w| *w) && Instant::now() < deadline {
                ports
                    .cmd_listen
                    .timed_wait(|_| {}, SLICE)
                    .map_err(|e| err("waiting for re-subscriptions", e))?;
                wakeups += 1;
                for (r, sub) in ports.cmd_sub.iter().enumerate() {
                    if !waiting[r] {
                        continue;
                    }
                    // up to the re-subscription only: the agent's command of the tick comes
                    // after it, on the same channel, and belongs to the loop below
                    while let Some(s) = sub.receive().map_err(|e| err("receiving re-subscriptions", e))? {
                        commands_received += 1;
                        if s.tick == RESUBSCRIBED_TICK && s.robot as usize == r {
                            waiting[r] = false;
                            break;
                        }
                        wire.push(*s); // malformed: the world refuses and counts it
                    }
                }
            }
            if phase {
                for (robot, notifier) in ports.obs_notify.iter().enumerate() {
                    if first[robot] && live[robot] {
                        notifier
                            .notify_with_custom_event_id(EventId::new(event::GO))
                            .map_err(|e| err("go", e))?;
                    }
                }
            }
        }
        have.iter_mut().for_each(|h| *h = false);
        let mut need = live.iter().filter(|l| **l).count();
        let mut got = 0;
        let mut last_progress = t0;
        let mut last_sweep = t0;
        while got < need {
            ports.cmd_listen.timed_wait(|_| {}, SLICE).map_err(|e| err("waiting for commands", e))?;
            wakeups += 1;
            for (r, sub) in ports.cmd_sub.iter().enumerate() {
                if have[r] && !inject {
                    continue;
                }
                while let Some(s) = sub.receive().map_err(|e| err("receiving commands", e))? {
                    let mut c = *s;
                    drop(s);
                    commands_received += 1;
                    if !live[r] {
                        commands_from_dead += 1;
                        continue;
                    }
                    if c.robot as usize != r {
                        // on another robot's channel: an unknown robot, whoever it claims to be
                        c.robot = RobotId::MAX;
                    } else if plausible(&c, tick) && !have[r] {
                        have[r] = true;
                        got += 1;
                        last_progress = Instant::now();
                    }
                    // everything else goes to the world too, which refuses and counts it
                    wire.push(c);
                }
            }
            if got == need {
                break;
            }
            let now = Instant::now();
            let mut give_up = |robot: usize, cause: &str, live: &mut [bool]| {
                live[robot] = false;
                deaths.push(Death { robot: robot as u32, tick, cause: cause.into() });
            };
            if now - last_progress >= STALL && now - last_sweep >= STALL {
                last_sweep = now;
                let (alive, _) = sweep_nodes(&cfg)?;
                for robot in 0..n {
                    if live[robot]
                        && !have[robot]
                        && !alive.iter().any(|a| *a == names::agent_node(robot as u32))
                    {
                        give_up(robot, "exited", &mut live);
                        need -= 1;
                    }
                }
            }
            if now - t0 >= agent_timeout {
                for robot in 0..n {
                    if live[robot] && !have[robot] {
                        give_up(robot, "timeout", &mut live);
                        need -= 1;
                    }
                }
            }
        }
        world.step(&wire);
        if let Some(rest) = min_tick_wall.checked_sub(t0.elapsed()) {
            std::thread::sleep(rest);
        }
        latency_ns.push(t0.elapsed().as_nanos() as u64);
    }
    let wall_s = started.elapsed().as_secs_f64();
    // Measured while every agent's ports still exist.
    let shared_memory = shared_memory_footprint(&h.run_id);
    let results = TrialResults::from_world(&scenario, h.seed, &world);

    // Ask every agent to exit, until no agent node is alive (a stopped one never will:
    // the orchestrator kills it after a grace period).
    let stop_deadline = Instant::now() + Duration::from_millis(1000);
    let mut stop_notifies = 0u64;
    loop {
        for notifier in &ports.obs_notify {
            if notifier.notify_with_custom_event_id(EventId::new(event::STOP)).is_ok() {
                stop_notifies += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
        let (alive, _) = sweep_nodes(&cfg)?;
        let waiting = (0..n).filter(|&r| live[r] && alive.iter().any(|a| *a == names::agent_node(r as u32)));
        if waiting.count() == 0 || Instant::now() > stop_deadline {
            break;
        }
    }
    let report = WorldReport {
        results_json: results.to_json(),
        interrupted,
        ticks: world.tick(),
        wall_s,
        latency: Latency::of(&mut latency_ns),
        observations_sent,
        observation_notifies,
        stop_notifies,
        commands_received,
        commands_from_dead,
        deaths,
        process: ProcessFigures { startup_cpu_s, ..ProcessFigures::of_self("world", wakeups) },
        shared_memory,
    };
    drop(ports);
    drop(node);
    if stop.orphaned() {
        // The orchestrator died: the agents exit on their own end of file; once they
        // have, clean up in its place.
        let deadline = Instant::now() + Duration::from_secs(2);
        while sweep_nodes(&cfg).is_ok_and(|(alive, _)| !alive.is_empty()) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        super::services::clean_up_run(&h.run_id);
        return Ok(());
    }
    write_frame(&mut std::io::stdout().lock(), &report).map_err(|e| err("writing the report", e))
}
