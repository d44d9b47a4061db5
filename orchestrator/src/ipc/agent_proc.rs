//! An agent process (`swarm __agent ROBOT`): one robot's [`Controller`], hosted by a
//! [`RobotHost`], between its observation service, the peer services (beacons and
//! behavioural windows) and the command service.
//!
//! Per tick: wake on the observation's event, read observation `t`, take the beacons of
//! `t - 1` in robot-id order (the host keeps those its radio of `t - 1` reached, see
//! [`swarm_protocol::radio`]), step, publish beacon `t` (and window `t` when due), then
//! command `t`, then wake the world.
//!
//! The process runs in phases, each a method of [`AgentProcess`]: the hello (its ports
//! exist), the ticks (with a re-subscription after a reset under `local` exchange), and
//! the report.
//!
//! It opens its services within the start-up deadline
//! ([`super::supervision::start_up_deadlines`]) or exits with an error that says so; a
//! wait an interrupt cuts short (SIGSTOP and SIGCONT, a debugger) is retried; only the
//! world's stop request or the orchestrator's end (its stdin) stop it.

use std::time::{Duration, Instant};

use iceoryx2::prelude::{Config, MessagingPattern, Node};
use iceoryx2::service::Service;

use swarm_protocol::message::obs_flags;
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, RobotId, Scenario};

use super::cells::CellGrid;
use super::control::{read_frame, write_frame, Handoff};
use super::error::IpcError;
use super::figures::{cpu_seconds, AgentReport, ProcessFigures};
use super::names::{self, event, HELLO_TICK, RESUBSCRIBED_TICK};
use super::peer::PeerLink;
use super::services::{last_peer_service, make_node, run_config, service_name, AgentPorts, Svc};
use super::supervision::{start_up_deadlines, wait_once, watch_stdin, StopFlags};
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

/// An agent process between its hand-off and its report: its ports and peer links, and
/// what it counted. Its fields drop in order, links before ports.
struct AgentProcess<'n> {
    beacons: PeerLink<'n, Beacon>,
    /// AAPD runs only.
    windows: Option<PeerLink<'n, BehaviouralWindow>>,
    ports: AgentPorts,
    robot: RobotId,
    n: usize,
    cells: Option<CellGrid>,
    inject_bad_at_tick: u64,
    orphaned: StopFlags,
    /// The world asked this agent to exit.
    stop: bool,
    commands_sent: u64,
    command_notifies: u64,
    wakeups: u64,
}

impl<'n> AgentProcess<'n> {
    /// Opens the agent's ports and peer links once the world has created them, within
    /// the start-up deadline; `None` if the orchestrator went away first.
    fn open(
        node: &'n Node<Svc>,
        cfg: &Config,
        h: &Handoff,
        scenario: &Scenario,
        robot: RobotId,
        orphaned: StopFlags,
    ) -> Result<Option<Self>, IpcError> {
        let n = scenario.trial.robots as usize;
        let (_, timeout) = start_up_deadlines(n);
        let deadline = Instant::now() + timeout;
        let cells = CellGrid::of(scenario);
        if !await_world(cfg, n, cells, deadline, timeout, &orphaned)? {
            return Ok(None);
        }
        // each try once (a zero timeout): this loop checks the stop flags between tries
        let Some(ports) = retry_until(deadline, &orphaned, || {
            AgentPorts::open(node, cfg, robot, n, cells, Duration::ZERO)
        })?
        else {
            return Ok(None);
        };
        let start = h.initial_positions.get(robot as usize).copied();
        let open_beacons = || PeerLink::<Beacon>::open(node, robot, n, cells, start);
        let Some(beacons) = retry_until(deadline, &orphaned, open_beacons)? else {
            return Ok(None);
        };
        let windows = if scenario.detector.kind == DetectorKind::Aapd {
            let open_windows = || PeerLink::<BehaviouralWindow>::open(node, robot, n, cells, start);
            let Some(w) = retry_until(deadline, &orphaned, open_windows)? else {
                return Ok(None);
            };
            Some(w)
        } else {
            None
        };
        Ok(Some(Self {
            beacons,
            windows,
            ports,
            robot,
            n,
            cells,
            inject_bad_at_tick: h.inject_bad_at_tick,
            orphaned,
            stop: false,
            commands_sent: 0,
            command_notifies: 0,
            wakeups: 0,
        }))
    }

    fn send(&mut self, c: Command) -> Result<(), IpcError> {
        let s = self.ports.cmd_pub.loan_uninit().map_err(|e| IpcError::messaging("loaning a command", e))?;
        s.write_payload(c).send().map_err(|e| IpcError::messaging("sending a command", e))?;
        self.commands_sent += 1;
        Ok(())
    }

    fn notify_world(&mut self) -> Result<(), IpcError> {
        self.ports.cmd_notify.notify().map_err(|e| IpcError::messaging("waking the world", e))?;
        self.command_notifies += 1;
        Ok(())
    }

    /// Hello: tells the world this agent's ports exist.
    fn hello(&mut self) -> Result<(), IpcError> {
        self.send(Command::idle(HELLO_TICK, self.robot))?;
        self.notify_world()
    }

    /// Waits once for an event on the observation service; returns true if it was `go`.
    fn wait(&mut self, what: &str) -> Result<bool, IpcError> {
        let (mut go, mut stop) = (false, false);
        // an interrupted wait (SIGSTOP and SIGCONT) is no failure: the events it did not
        // collect are still pending, the caller's loop waits again
        wait_once(
            &self.ports.obs_listen,
            |id| match id.as_value() {
                event::GO => go = true,
                event::STOP => stop = true,
                _ => {}
            },
            SLICE,
        )
        .map_err(|e| IpcError::messaging(what, e))?;
        self.stop |= stop;
        self.wakeups += 1;
        Ok(go)
    }

    /// The ticks, until the world or the orchestrator says stop; then the report.
    fn run<C: Controller>(
        &mut self,
        mut host: RobotHost<C>,
        startup_cpu_s: f64,
    ) -> Result<AgentReport, IpcError> {
        while !self.stop && !self.orphaned.stop() {
            self.wait("waiting for an observation")?;
            loop {
                let obs = match self
                    .ports
                    .obs_sub
                    .receive()
                    .map_err(|e| IpcError::messaging("receiving an observation", e))?
                {
                    Some(s) => *s,
                    None => break,
                };
                self.tick(&mut host, &obs)?;
            }
        }
        Ok(self.report(&host, startup_cpu_s))
    }

    /// One tick: hear, step, send.
    fn tick<C: Controller>(&mut self, host: &mut RobotHost<C>, obs: &Observation) -> Result<(), IpcError> {
        let t = obs.tick;
        self.beacons.drain(t)?;
        if let Some(w) = self.windows.as_mut() {
            w.drain(t)?;
        }
        if self.cells.is_some() && obs.has(obs_flags::RESET) {
            self.resubscribe(obs)?;
        }
        let (bs, ws): (&[Beacon], &[BehaviouralWindow]) = match (t, self.windows.as_mut()) {
            (0, _) => (&[], &[]),
            (_, None) => (self.beacons.of_tick(t - 1), &[]),
            (_, Some(w)) => (self.beacons.of_tick(t - 1), w.of_tick(t - 1)),
        };
        let reply = host.tick(obs, bs, ws);
        // local exchange: send from this tick's cell, hear the next tick's neighbours
        self.follow(obs, t)?;
        if let (Some(link), Some(w)) = (self.windows.as_mut(), reply.window) {
            link.publish(w)?;
        }
        if self.inject_bad_at_tick != 0 && t == self.inject_bad_at_tick {
            self.inject_bad_messages(reply.beacon, reply.command)?;
        }
        self.beacons.publish(reply.beacon)?;
        self.send(reply.command)?;
        // one wake-up per command: the world may take this command by polling and
        // publish the next observation before this notification, so one wake of this
        // agent can answer two ticks
        self.notify_world()
    }

    fn follow(&mut self, obs: &Observation, t: u64) -> Result<(), IpcError> {
        let pose = Some([obs.pose[0], obs.pose[1]]);
        self.beacons.follow(pose, t)?;
        if let Some(w) = self.windows.as_mut() {
            w.follow(pose, t)?;
        }
        Ok(())
    }

    /// Possibly somewhere else now (a replacement placed in the base): hear the new
    /// neighbourhood before anyone sends this tick (the world waits for it), then wait
    /// for the world's go, so that another re-subscribing agent does not send before
    /// this one hears it.
    fn resubscribe(&mut self, obs: &Observation) -> Result<(), IpcError> {
        self.follow(obs, obs.tick)?;
        self.send(Command::idle(RESUBSCRIBED_TICK, self.robot))?;
        self.notify_world()?;
        let mut go = false;
        while !go && !self.stop && !self.orphaned.stop() {
            go = self.wait("waiting to go on")?;
        }
        Ok(())
    }

    /// The test hook: one beacon and one command each with a wrong tick, an unknown
    /// robot and a non-finite value, sent before the real ones (on one publisher, in
    /// order, so they all reach the world within the same tick).
    fn inject_bad_messages(&mut self, beacon: Beacon, command: Command) -> Result<(), IpcError> {
        let mut b = [beacon; 3];
        b[0].tick += 5;
        b[1].robot = self.n as RobotId + 7;
        b[2].link_count = 1;
        b[2].links[0].distance = f64::NAN;
        let mut c = [command; 3];
        c[0].tick += 5;
        c[1].robot = self.n as RobotId + 7;
        c[2].v = f64::NAN;
        for (b, c) in b.into_iter().zip(c) {
            self.beacons.publish_unheld(b)?;
            self.send(c)?;
        }
        Ok(())
    }

    fn report<C>(&self, host: &RobotHost<C>, startup_cpu_s: f64) -> AgentReport {
        let windows = self.windows.as_ref();
        AgentReport {
            robot: self.robot,
            commands_sent: self.commands_sent,
            command_notifies: self.command_notifies,
            beacons_sent: self.beacons.sent,
            beacons_received: self.beacons.received,
            beacons_rejected: self.beacons.rejected,
            windows_sent: windows.map_or(0, |w| w.sent),
            windows_received: windows.map_or(0, |w| w.received),
            windows_rejected: windows.map(|w| w.rejected).unwrap_or_default(),
            delivered: host.delivered(),
            cell_opens: self.beacons.cell_figures().0 + windows.map_or(0, |w| w.cell_figures().0),
            process: ProcessFigures {
                startup_cpu_s,
                ..ProcessFigures::of_self(&names::agent_node(self.robot), self.wakeups)
            },
        }
    }
}

/// Waits until the world has created every service (it creates the last peer service
/// last), polling cheaply (`does_exist`; a failed open formats the whole config) and ever
/// less often, so a thousand agents waiting for a slow world do not load the machine.
/// False if the orchestrator went away first; an error past `deadline`.
fn await_world(
    cfg: &Config,
    n: usize,
    cells: Option<CellGrid>,
    deadline: Instant,
    timeout: Duration,
    flags: &StopFlags,
) -> Result<bool, IpcError> {
    let last = service_name(&last_peer_service(names::BEACON_KIND, n, cells))?;
    let mut pause = Duration::from_millis(1);
    loop {
        if flags.stop() {
            return Ok(false);
        }
        if Svc::does_exist(&last, cfg, MessagingPattern::PublishSubscribe).unwrap_or(false) {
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
