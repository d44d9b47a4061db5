//! An agent process (`swarm __agent ROBOT`): one robot's [`Controller`], hosted by a
//! [`RobotHost`], between its channel to the world (observations down, commands up,
//! [`super::channel_segment`]) and the peer boards (beacons and behavioural windows,
//! [`super::board`]).
//!
//! Per tick: wake on its channel's doorbell, read observation `t`, read the beacons and
//! windows of `t - 1` of the robots its radio of `t - 1` reached (see
//! [`swarm_protocol::radio`]) in robot-id order, step, write beacon `t` (and window `t`
//! when due) on its board, then send command `t`, then ring the world's doorbell.
//!
//! The process runs in phases, each a method of `AgentProcess`: the hello (its ports
//! exist), the ticks, and the report.
//!
//! It opens its services within the start-up deadline
//! ([`super::supervision::start_up_deadlines`]) or exits with an error that says so; a
//! wait an interrupt cuts short (SIGSTOP and SIGCONT, a debugger) is retried; only the
//! world's stop request or the orchestrator's end (its stdin) stop it.

use std::time::{Duration, Instant};

use iceoryx2::prelude::{Config, Node};

use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{
    Beacon, Command, Exchange, Observation, Radio, RobotId, Scenario, SensedLink, MAX_BEACON_LINKS,
};

use super::board::{all_created, BoardWriter};
use super::board_reader::BoardReader;
use super::channel_segment::COMMANDS;
use super::control::{read_frame, write_frame, Handoff};
use super::error::IpcError;
use super::figures::{cpu_seconds, AgentReport, ProcessFigures};
use super::names::{self, HELLO_TICK};
use super::services::{make_node, run_config, AgentPorts, Svc};
use super::supervision::{start_up_deadlines, watch_stdin, StopFlags};
use crate::controller::Controller;
use crate::host::RobotHost;

/// How long an agent sleeps in one wait before it checks whether the orchestrator is gone.
const SLICE: Duration = Duration::from_millis(100);
/// How long an agent waits between two tries to open a service at start-up.
const RETRY: Duration = Duration::from_millis(20);

/// Runs the agent process of `robot` with the controller `factory(robot, scenario, seed)`:
/// hand-off from stdin, report to stdout.
pub fn main<C: Controller>(
    robot: RobotId,
    factory: impl FnOnce(RobotId, &Scenario, u64) -> C,
) -> Result<(), IpcError> {
    let mut stdin = std::io::stdin();
    let h: Handoff =
        read_frame(&mut stdin).map_err(|e| IpcError::control_plane("reading the hand-off from stdin", e))?;
    let orphaned = watch_stdin(stdin);
    let scenario = h.scenario()?;
    let cfg = run_config(&h.run_id)?;
    let node = make_node(&cfg, &names::agent_node(robot))?;
    let Some(mut proc) = AgentProcess::open(&node, &cfg, &h, &scenario, robot, orphaned.clone())? else {
        return Ok(()); // the orchestrator went away during start-up: nobody to report to
    };
    let controller = factory(robot, &scenario, h.seed);
    let host = RobotHost::new(robot, controller);
    let startup_cpu_s = cpu_seconds();
    proc.hello()?;
    let report = proc.run(host, startup_cpu_s)?;
    drop(proc);
    drop(node);
    if orphaned.orphaned() {
        return Ok(()); // nobody to report to
    }
    write_frame(&mut std::io::stdout().lock(), &report)
        .map_err(|e| IpcError::control_plane("writing the report to stdout", e))
}

/// An agent process between its hand-off and its report: its ports and boards, and
/// what it counted. Its fields drop in order, boards before ports.
struct AgentProcess {
    readers: BoardReader,
    writer: BoardWriter,
    ports: AgentPorts,
    robot: RobotId,
    n: usize,
    /// Its radio of the last tick: whose messages of that tick it reads now.
    radio_prev: Radio,
    /// The tick of the observation it reads next.
    next_tick: u64,
    inject_bad_at_tick: u64,
    orphaned: StopFlags,
    commands_sent: u64,
    command_notifies: u64,
    wakeups: u64,
}

impl AgentProcess {
    /// Opens the agent's ports and boards once the world has created them, within the
    /// start-up deadline; `None` if the orchestrator went away first.
    fn open(
        node: &Node<Svc>,
        cfg: &Config,
        h: &Handoff,
        scenario: &Scenario,
        robot: RobotId,
        orphaned: StopFlags,
    ) -> Result<Option<Self>, IpcError> {
        let n = scenario.trial.robots as usize;
        let (_, timeout) = start_up_deadlines(n);
        let deadline = Instant::now() + timeout;
        if !await_world(cfg, n, deadline, timeout, &orphaned)? {
            return Ok(None);
        }
        // this loop checks the stop flags between tries
        let Some(ports) = retry_until(deadline, &orphaned, || AgentPorts::open(node, robot))? else {
            return Ok(None);
        };
        let windows = scenario.detector.kind == DetectorKind::Aapd;
        let everyone = scenario.communication.exchange == Exchange::Global;
        let Some(writer) = retry_until(deadline, &orphaned, || BoardWriter::open(node, robot, windows))?
        else {
            return Ok(None);
        };
        let open_readers = || {
            let mut r = BoardReader::open(node, robot, n, windows, everyone)?;
            r.open_first_heard(h.first_heard.iter().copied())?;
            Ok(r)
        };
        let Some(readers) = retry_until(deadline, &orphaned, open_readers)? else {
            return Ok(None);
        };
        Ok(Some(Self {
            readers,
            writer,
            ports,
            robot,
            n,
            radio_prev: Radio::default(),
            next_tick: 0,
            inject_bad_at_tick: h.inject_bad_at_tick,
            orphaned,
            commands_sent: 0,
            command_notifies: 0,
            wakeups: 0,
        }))
    }

    fn send(&mut self, c: Command) -> Result<(), IpcError> {
        if !self.ports.channel.send(&c) {
            return Err(IpcError::messaging(
                "sending a command",
                format!("the world has not taken the last {COMMANDS} of this robot's commands"),
            ));
        }
        self.commands_sent += 1;
        Ok(())
    }

    fn notify_world(&mut self) {
        self.ports.world_bell.bell().ring();
        self.command_notifies += 1;
    }

    /// Hello: tells the world this agent's ports exist.
    fn hello(&mut self) -> Result<(), IpcError> {
        self.send(Command::idle(HELLO_TICK, self.robot))?;
        self.notify_world();
        Ok(())
    }

    /// The ticks, until the world or the orchestrator says stop; then the report.
    fn run<C: Controller>(
        &mut self,
        mut host: RobotHost<C>,
        startup_cpu_s: f64,
    ) -> Result<AgentReport, IpcError> {
        while !self.orphaned.stop() {
            // read before the look: an observation written after it rings past it
            let seen = self.ports.channel.bell().rung();
            while let Some(obs) = self.ports.channel.next_observation(&mut self.next_tick) {
                self.tick(&mut host, &obs)?;
            }
            if self.ports.channel.stop_asked() {
                break;
            }
            // a sleep cut short (SIGSTOP and SIGCONT) is no failure: the loop looks again
            self.ports.channel.bell().wait(seen, SLICE);
            self.wakeups += 1;
        }
        Ok(self.report(&host, startup_cpu_s))
    }

    /// One tick: hear, step, send.
    fn tick<C: Controller>(&mut self, host: &mut RobotHost<C>, obs: &Observation) -> Result<(), IpcError> {
        let t = obs.tick;
        let reply = match t {
            0 => host.tick(obs, &[], &[]),
            _ => {
                let (bs, ws) = self.readers.read(t - 1, &self.radio_prev)?;
                let reply = host.tick(obs, bs, ws);
                // before anything of `t` is sent: the senders may write those slots then
                self.readers.confirm_windows(t - 1)?;
                reply
            }
        };
        self.radio_prev = obs.radio;
        self.readers.hold_own(t, reply.beacon, reply.window.copied());
        if let Some(w) = reply.window {
            self.writer.window(t, *w);
        }
        match self.inject_bad_at_tick {
            0 => self.writer.beacon(t, reply.beacon),
            at => self.writer.beacon(t, &bad_beacon(*reply.beacon, t.checked_sub(at), self.n)),
        }
        if self.inject_bad_at_tick != 0 && t == self.inject_bad_at_tick {
            self.inject_bad_commands(reply.command)?;
        }
        self.send(reply.command)?;
        // one ring per command: the world may take this command while looking for
        // others and write the next observation before this ring, so one wake of this
        // agent can answer two ticks
        self.notify_world();
        Ok(())
    }

    /// The test hook: one command each with a wrong tick, an unknown robot and a
    /// non-finite value, sent before the real one (on its channel's queue, in order, so
    /// they all reach the world within the same tick).
    fn inject_bad_commands(&mut self, command: Command) -> Result<(), IpcError> {
        let mut c = [command; 3];
        c[0].tick += 5;
        c[1].robot = self.n as RobotId + 7;
        c[2].v = f64::NAN;
        for c in c {
            self.send(c)?;
        }
        Ok(())
    }

    fn report<C>(&self, host: &RobotHost<C>, startup_cpu_s: f64) -> AgentReport {
        let r = &self.readers;
        AgentReport {
            robot: self.robot,
            commands_sent: self.commands_sent,
            command_notifies: self.command_notifies,
            beacons_sent: self.writer.beacons_sent,
            beacons_received: r.received[0],
            beacons_rejected: r.rejected[0],
            windows_sent: self.writer.windows_sent,
            windows_received: r.received[1],
            windows_rejected: r.rejected[1],
            delivered: host.delivered(),
            board_opens: r.opens,
            board_opens_at_start_up: r.opens_at_start_up,
            process: ProcessFigures {
                startup_cpu_s,
                ..ProcessFigures::of_self(&names::agent_node(self.robot), self.wakeups)
            },
        }
    }
}

/// Waits until the world has created every service (it creates the last robot's board
/// last), polling cheaply (`does_exist`; a failed open formats the whole config) and ever
/// less often, so a thousand agents waiting for a slow world do not load the machine.
/// False if the orchestrator went away first; an error past `deadline`.
fn await_world(
    cfg: &Config,
    n: usize,
    deadline: Instant,
    timeout: Duration,
    flags: &StopFlags,
) -> Result<bool, IpcError> {
    let mut pause = Duration::from_millis(1);
    loop {
        if flags.stop() {
            return Ok(false);
        }
        if all_created(cfg, n) {
            return Ok(true);
        }
        if Instant::now() >= deadline {
            return Err(IpcError::NoWorld { waited_s: timeout.as_secs() });
        }
        std::thread::sleep(pause);
        pause = (pause * 3 / 2).min(SLICE);
    }
}

/// Calls `f` until it succeeds (`Some`), `deadline` passes (its last error) or the
/// process must stop (`None`).
fn retry_until<T>(
    deadline: Instant,
    flags: &StopFlags,
    mut f: impl FnMut() -> Result<T, IpcError>,
) -> Result<Option<T>, IpcError> {
    loop {
        if flags.stop() {
            return Ok(None);
        }
        match f() {
            Ok(v) => return Ok(Some(v)),
            Err(e) if Instant::now() >= deadline => return Err(e),
            Err(_) => std::thread::sleep(RETRY),
        }
    }
}

/// The test hook's beacon of tick `tick`, `since` ticks after the hook's tick: the real
/// one, except on the hook's tick and the two after, when it claims an unknown robot,
/// carries a non-finite distance to each robot (the first 64), or claims a later tick,
/// for the others to refuse: a reader judges the link to it, the one it reads.
fn bad_beacon(real: Beacon, since: Option<u64>, n: usize) -> Beacon {
    let mut b = real;
    match since {
        Some(0) => b.robot = n as RobotId + 7,
        Some(1) => {
            b.link_count = n.min(MAX_BEACON_LINKS) as u32;
            for (id, l) in b.links.iter_mut().take(n).enumerate() {
                *l = SensedLink { id: id as RobotId, _pad: 0, distance: f64::NAN };
            }
        }
        Some(2) => b.tick += 5,
        _ => {}
    }
    b
}
