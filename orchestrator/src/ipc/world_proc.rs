//! The world process (`swarm __world`): owns the [`World`], publishes each robot's
//! observation, waits for every live agent's command, steps, and supervises the agents.
//!
//! An agent whose node has died (SIGKILL, crash) is found by a dead-node sweep that runs
//! only when the commands stall; an agent alive but silent for longer than the agent
//! timeout (SIGSTOP, a hang) is given up on as well. Either way its robot gets no command
//! any more, which the world treats as "stand still".
//!
//! The process runs in phases, each a method of `WorldProcess`: the hello (every
//! agent's ports exist), the ticks (the observations, then the commands), and the
//! shutdown (every agent asked to exit).
//!
//! An agent that never says hello, or dies before its first command, is a failed start
//! ([`IpcError::StartFailed`]), not a robot's death. Every phase checks the stop
//! flags at least every 100 ms; an interrupted wait is retried; the agent timeout adapts
//! to the load (`AgentTimeout`).

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Command, RobotId};
use swarm_world::World;

use super::board::create_boards;
use super::control::{read_frame, write_frame, Handoff};
use super::domain::{domain_node, Domains};
use super::error::IpcError;
use super::figures::{cpu_seconds, Death, Latency, ProcessFigures, WorldReport};
use super::names;
use super::services::{
    gateway_tick_notifier, make_node, run_config, shared_memory_footprint, sweep_nodes, WorldPorts,
};
use super::supervision::{
    clean_up_in_place, sleep_unless_stopped, start_up_deadlines, tick_period, watch_stdin, AgentTimeout,
    StopFlags,
};
use crate::results::TrialResults;

mod start;

/// How long the world waits in one `Listener::timed_wait`.
const SLICE: Duration = Duration::from_millis(10);
/// Commands stalled this long: sweep for dead nodes (and again after as long).
const STALL: Duration = Duration::from_millis(40);
/// Hellos stalled this long: sweep for agents that died before theirs.
const HELLO_STALL: Duration = Duration::from_millis(500);

/// Runs the world process: hand-off from stdin, report to stdout.
pub fn main() -> Result<(), IpcError> {
    // Sensing in this thread alone: the agents' processes have the cores (split over two
    // threads, N = 500 under local exchange ran at 2.8x real time against 3.4x, medians
    // of 3, docs/IPC.md). Only fails if a pool exists already, which then decides.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    let mut stdin = std::io::stdin();
    let h: Handoff =
        read_frame(&mut stdin).map_err(|e| IpcError::control_plane("reading the hand-off from stdin", e))?;
    let stop = watch_stdin(stdin);
    let scenario = h.scenario()?;
    let cfg = run_config(&h.run_id)?;
    let node = make_node(&cfg, names::WORLD_NODE)?;
    let n = scenario.trial.robots as usize;
    let mut ports = WorldPorts::create(&node, n)?;
    if h.split.is_some() {
        ports.gateway_tick = Some(gateway_tick_notifier(&node)?);
    }
    // held until every agent was asked to stop, so the boards outlive any agent
    let boards = create_boards(&node, n, scenario.detector.kind == DetectorKind::Aapd)?;
    let world = World::new(&scenario, h.seed).map_err(|e| IpcError::Scenario(e.to_string()))?;
    let mut proc = WorldProcess::new(&h, &scenario, &cfg, ports, world, stop.clone());
    // stopped during the hello: the tick loop below ends at once, with partial results
    proc.hello()?;
    let ticks = proc.run_ticks(scenario.ticks())?;
    // Measured while every agent's ports still exist; not once asked to stop: listing
    // the files of a large run takes seconds (800,000 files at N = 1000), with the user
    // waiting.
    let shared_memory = match ticks.interrupted {
        true => Default::default(),
        false => shared_memory_footprint(&h.run_id),
    };
    let results = TrialResults::from_world(&scenario, h.seed, &proc.world);
    let stop_notifies = proc.stop_agents()?;
    let report = proc.report(results, ticks, stop_notifies, shared_memory);
    drop(proc);
    drop(boards);
    drop(node);
    if stop.orphaned() {
        clean_up_in_place(&cfg, &h.run_id);
        return Ok(());
    }
    write_frame(&mut std::io::stdout().lock(), &report)
        .map_err(|e| IpcError::control_plane("writing the report to stdout", e))
}

/// How the tick loop ended.
struct Ticks {
    interrupted: bool,
    wall_s: f64,
    startup_cpu_s: f64,
    latency_ns: Vec<u64>,
}

/// The world process between its hand-off and its report: the world, the ports, and
/// what it knows of every agent.
struct WorldProcess<'c> {
    cfg: &'c Config,
    ports: WorldPorts,
    world: World,
    stop: StopFlags,
    n: usize,
    timeout: AgentTimeout,
    /// The world runs no tick faster than this (the `max_speed` option).
    min_tick_wall: Duration,
    /// Show the ticks' progress on stderr (the hand-off's `progress`).
    progress: bool,
    /// With the test hook, keep draining a robot's channel after its command: the
    /// malformed messages must all arrive within their tick to be counted as such.
    inject: bool,
    live: Vec<bool>,
    /// The run's domains, in a split run.
    domains: Option<Domains>,
    /// Some domain is on another host.
    remote_domains: bool,
    deaths: Vec<Death>,
    wakeups: u64,
    commands_received: u64,
    commands_from_dead: u64,
    observations_sent: Vec<u64>,
    /// The commands of this tick as they came, for the world to apply or refuse.
    wire: Vec<Command>,
    /// Robots whose command of this tick has arrived.
    have: Vec<bool>,
}

impl<'c> WorldProcess<'c> {
    fn new(
        h: &Handoff,
        scenario: &swarm_protocol::Scenario,
        cfg: &'c Config,
        ports: WorldPorts,
        world: World,
        stop: StopFlags,
    ) -> Self {
        let n = scenario.trial.robots as usize;
        let min_tick_wall = tick_period(scenario.dt(), h.max_speed);
        Self {
            cfg,
            ports,
            world,
            stop,
            n,
            timeout: AgentTimeout::new(
                Duration::from_millis(h.agent_timeout_ms.max(1)),
                start_up_deadlines(n).0,
                window_reading_every(scenario),
            ),
            min_tick_wall,
            progress: h.progress,
            inject: h.inject_bad_at_tick != 0,
            live: vec![true; n],
            domains: h.split.as_ref().map(|s| s.domains.clone()),
            remote_domains: h.split.as_ref().is_some_and(|s| !s.remote.is_empty()),
            deaths: Vec::new(),
            wakeups: 0,
            commands_received: 0,
            commands_from_dead: 0,
            observations_sent: vec![0; n],
            wire: Vec::with_capacity(2 * n),
            have: vec![false; n],
        }
    }

    /// Whether `nodes` hold robot `robot`'s agent: its own node, or in a split run, for a
    /// robot of another domain, the node the world's gateway holds for that domain.
    fn is_agent_node(&self, nodes: &[String], robot: usize) -> bool {
        let name = match self.remote_domain(robot) {
            Some(d) => domain_node(d),
            None => names::agent_node(robot as u32),
        };
        nodes.contains(&name)
    }

    /// The domain of `robot` if it is not the world's (split runs only).
    fn remote_domain(&self, robot: usize) -> Option<u32> {
        self.domains.as_ref().map(|d| d.of(robot as u32)).filter(|&d| d != 0)
    }

    /// Why `robot` is given up on once its node is gone: its agent exited, or, in
    /// another domain, the gateway that carried it is gone.
    fn gone(&self, robot: usize) -> &'static str {
        match self.remote_domain(robot) {
            Some(_) => "domain lost",
            None => "exited",
        }
    }

    /// Runs the trial's `ticks`, or until the orchestrator asks to stop (then the partial
    /// results list every agent whose node is no longer alive).
    fn run_ticks(&mut self, ticks: u64) -> Result<Ticks, IpcError> {
        let mut latency_ns = Vec::with_capacity(ticks.min(1 << 20) as usize);
        let mut interrupted = false;
        let started = Instant::now();
        let startup_cpu_s = cpu_seconds();
        let mut progress = crate::progress::Progress::new(self.progress, ticks, "ticks");
        for tick in 0..ticks {
            if self.stop.stop() {
                interrupted = true;
                break;
            }
            let t0 = Instant::now();
            let deaths = self.deaths.len();
            self.wire.clear();
            self.publish_observations()?;
            // asked to stop while waiting: the tick is abandoned, not stepped
            if !self.collect_commands(tick, t0)? {
                interrupted = true;
                break;
            }
            if tick == 0 && self.deaths.len() > deaths {
                return Err(self.first_tick_failure());
            }
            self.world.step(&self.wire);
            if self.deaths.len() == deaths {
                self.timeout.record(tick, t0.elapsed());
            }
            // in slices: a stop request or the orchestrator's death ends any pacing sleep
            sleep_unless_stopped(self.min_tick_wall.saturating_sub(t0.elapsed()), &self.stop);
            latency_ns.push(t0.elapsed().as_nanos() as u64);
            progress.inc(1);
        }
        progress.finish();
        if interrupted {
            self.note_dead_agents()?;
        }
        Ok(Ticks { interrupted, wall_s: started.elapsed().as_secs_f64(), startup_cpu_s, latency_ns })
    }

    /// Interrupted: every live robot whose agent's node is gone is listed as a death.
    fn note_dead_agents(&mut self) -> Result<(), IpcError> {
        let (alive, _) = sweep_nodes(self.cfg)?;
        let tick = self.world.tick();
        for robot in 0..self.n {
            if self.live[robot] && !self.is_agent_node(&alive, robot) {
                self.give_up(robot, tick, self.gone(robot));
            }
        }
        Ok(())
    }

    /// Publishes the observation of every live robot and wakes its agent.
    fn publish_observations(&mut self) -> Result<(), IpcError> {
        for (robot, obs) in self.world.observations().iter().enumerate() {
            if !self.live[robot] {
                continue;
            }
            // written and its agent's doorbell rung
            self.ports.channels[robot].publish(obs);
            self.observations_sent[robot] += 1;
        }
        self.wake_gateway()
    }

    /// In a split run, wakes the world's gateway: the observations (or stop requests)
    /// of this round are all out.
    fn wake_gateway(&self) -> Result<(), IpcError> {
        match &self.ports.gateway_tick {
            Some(n) => n.notify().map(|_| ()).map_err(|e| IpcError::messaging("waking the gateway", e)),
            None => Ok(()),
        }
    }

    /// Waits for the command of `tick` of every live robot, giving up on those whose
    /// node died or that stayed silent past the agent timeout; false if asked to stop
    /// first.
    fn collect_commands(&mut self, tick: u64, t0: Instant) -> Result<bool, IpcError> {
        self.have.fill(false);
        let mut need = self.live.iter().filter(|l| **l).count();
        let mut got = 0;
        let mut last_progress = t0;
        let mut last_sweep = t0;
        let timeout = self.timeout.at(tick);
        while got < need {
            if self.stop.stop() {
                return Ok(false);
            }
            // read before the channels: a command sent after the look rings past it
            let seen = self.ports.bell.bell().rung();
            let before = got;
            got += self.receive_commands(tick);
            if got > before {
                last_progress = Instant::now();
            }
            if got == need {
                break;
            }
            self.ports.bell.bell().wait(seen, SLICE);
            self.wakeups += 1;
            let now = Instant::now();
            if now - last_progress >= STALL && now - last_sweep >= STALL {
                last_sweep = now;
                let (alive, _) = sweep_nodes(self.cfg)?;
                for robot in 0..self.n {
                    if self.live[robot] && !self.have[robot] && !self.is_agent_node(&alive, robot) {
                        self.give_up(robot, tick, self.gone(robot));
                        need -= 1;
                    }
                }
            }
            if now - t0 >= timeout {
                for robot in 0..self.n {
                    if self.live[robot] && !self.have[robot] {
                        self.give_up(robot, tick, "timeout");
                        need -= 1;
                    }
                }
            }
        }
        Ok(true)
    }

    /// Takes what is on every robot's command channel into the wire; returns how many
    /// robots' first plausible command of `tick` came with it.
    fn receive_commands(&mut self, tick: u64) -> usize {
        let mut got = 0;
        for (r, channel) in self.ports.channels.iter().enumerate() {
            if self.have[r] && !self.inject {
                continue;
            }
            while let Some(mut c) = channel.take() {
                self.commands_received += 1;
                if !self.live[r] {
                    self.commands_from_dead += 1;
                    continue;
                }
                if c.robot as usize != r {
                    // on another robot's channel: an unknown robot, whoever it claims to be
                    c.robot = RobotId::MAX;
                } else if c.fault_ignoring_robot(tick).is_none() && !self.have[r] {
                    self.have[r] = true;
                    got += 1;
                }
                // everything else goes to the world too, which refuses and counts it
                self.wire.push(c);
            }
        }
        got
    }

    fn give_up(&mut self, robot: usize, tick: u64, cause: &str) {
        self.live[robot] = false;
        self.deaths.push(Death { robot: robot as u32, tick, cause: cause.into() });
    }

    /// Asks every agent to exit, until no live agent's node is alive (a stopped one never
    /// will: the orchestrator kills it after a grace period). Returns the stop requests
    /// delivered.
    fn stop_agents(&self) -> Result<u64, IpcError> {
        let deadline = Instant::now() + Duration::from_millis(1000);
        let mut stop_notifies = 0u64;
        loop {
            for channel in &self.ports.channels {
                channel.ask_to_stop();
                stop_notifies += 1;
            }
            self.wake_gateway()?;
            std::thread::sleep(Duration::from_millis(20));
            let (alive, _) = sweep_nodes(self.cfg)?;
            // the agents of other domains are their gateways' to see out
            let waiting = (0..self.n).filter(|&r| {
                self.live[r] && self.remote_domain(r).is_none() && self.is_agent_node(&alive, r)
            });
            if waiting.count() == 0 || Instant::now() > deadline {
                return Ok(stop_notifies);
            }
        }
    }

    fn report(
        &mut self,
        results: TrialResults,
        mut ticks: Ticks,
        stop_notifies: u64,
        shared_memory: super::services::SharedMemory,
    ) -> WorldReport {
        WorldReport {
            results_json: results.to_json(),
            interrupted: ticks.interrupted,
            ticks: self.world.tick(),
            wall_s: ticks.wall_s,
            latency: Latency::of(&mut ticks.latency_ns),
            observations_sent: std::mem::take(&mut self.observations_sent),
            stop_notifies,
            commands_received: self.commands_received,
            commands_from_dead: self.commands_from_dead,
            deaths: std::mem::take(&mut self.deaths),
            process: ProcessFigures {
                startup_cpu_s: ticks.startup_cpu_s,
                ..ProcessFigures::of_self("world", self.wakeups)
            },
            shared_memory,
        }
    }
}

/// Every how many ticks the AAPD detectors read the others' windows (0: never, no
/// detector that sends them).
fn window_reading_every(s: &swarm_protocol::Scenario) -> u64 {
    match s.detector.kind {
        DetectorKind::Aapd => s.ticks_in(s.detector.update_every_s).max(1),
        _ => 0,
    }
}
