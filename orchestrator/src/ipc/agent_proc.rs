//! An agent process (`swarm __agent ROBOT`): one robot's [`Agent`] between its
//! observation service, the peer (beacon) service and the command service.
//!
//! Per tick: wake on the observation's event, read observation `t`, take the beacons of
//! `t - 1` that reached it (see [`swarm_protocol::radio`]) in robot-id order, step, publish beacon `t`, then command `t`, then wake the
//! world.

use std::time::Duration;

use super::cells::CellGrid;
use super::control::{read_frame, write_frame, Handoff};
use super::names::{self, event, HELLO_TICK, RESUBSCRIBED_TICK};
use swarm_agent::Agent;
use swarm_protocol::message::obs_flags;
use swarm_protocol::radio::{heard, Deliveries};
use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, RobotId};

use super::figures::{AgentReport, ProcessFigures};
use super::peer::PeerLink;
use super::services::{err, make_node, run_config, AgentPorts};
use super::world_proc::watch_stdin;
use super::IpcError;

/// How long an agent sleeps in one wait before it checks whether the orchestrator is gone.
const SLICE: Duration = Duration::from_millis(100);

/// Runs the agent process of `robot`: hand-off from stdin, report to stdout.
pub fn main(robot: RobotId) -> Result<(), IpcError> {
    let mut stdin = std::io::stdin();
    let h: Handoff = read_frame(&mut stdin).map_err(|e| err("reading the hand-off", e))?;
    let orphaned = watch_stdin(stdin);
    let scenario = h.scenario().map_err(IpcError)?;
    let n = scenario.trial.robots as usize;
    let cfg = run_config(&h.run_id)?;
    let node = make_node(&cfg, &names::agent_node(robot))?;
    let timeout = Duration::from_secs(30) + Duration::from_millis(100 * n as u64);
    let cells = CellGrid::of(&scenario);
    let ports = AgentPorts::open(&node, &cfg, robot, n, cells, timeout)?;
    let start = h.initial_positions.get(robot as usize).copied();
    let mut beacons =
        super::services::retry(timeout, || PeerLink::<Beacon>::open(&node, robot, n, cells, start))?;
    let mut windows = if scenario.detector.kind == DetectorKind::Aapd {
        Some(super::services::retry(timeout, || {
            PeerLink::<BehaviouralWindow>::open(&node, robot, n, cells, start)
        })?)
    } else {
        None
    };
    let mut agent = Agent::new(robot, &scenario, h.seed);

    let mut commands_sent = 0u64;
    let mut command_notifies = 0u64;
    let mut send = |c: Command| -> Result<(), IpcError> {
        let s = ports.cmd_pub.loan_uninit().map_err(|e| err("loan command", e))?;
        s.write_payload(c).send().map_err(|e| err("send command", e))?;
        commands_sent += 1;
        Ok(())
    };
    let startup_cpu_s = super::figures::cpu_seconds();
    send(Command::idle(HELLO_TICK, robot))?;
    ports.cmd_notify.notify().map_err(|e| err("notify world", e))?;
    command_notifies += 1;

    let mut wakeups = 0u64;
    let mut stop = false;
    let mut delivered = Deliveries::default();
    let (mut beacons_heard, mut windows_heard) = (Vec::new(), Vec::new());
    // this robot's radio when the messages it reads now were sent (the previous tick)
    let mut radio_prev = swarm_protocol::Radio::default();
    while !stop && !orphaned.stop() {
        ports
            .obs_listen
            .timed_wait(
                |a| {
                    if a.id.as_value() == event::STOP {
                        stop = true;
                    }
                },
                SLICE,
            )
            .map_err(|e| err("waiting for an observation", e))?;
        wakeups += 1;
        while let Some(s) = ports.obs_sub.receive().map_err(|e| err("receiving an observation", e))? {
            let obs = *s;
            drop(s);
            let t = obs.tick;
            beacons.drain(t)?;
            if let Some(w) = windows.as_mut() {
                w.drain(t)?;
            }
            if cells.is_some() && obs.has(obs_flags::RESET) {
                // possibly somewhere else now (a replacement placed in the base): hear the
                // new neighbourhood before anyone sends this tick (the world waits for it)
                let pose = Some([obs.pose[0], obs.pose[1]]);
                beacons.follow(pose, t)?;
                if let Some(w) = windows.as_mut() {
                    w.follow(pose, t)?;
                }
                send(Command::idle(RESUBSCRIBED_TICK, robot))?;
                ports.cmd_notify.notify().map_err(|e| err("notify world", e))?;
                command_notifies += 1;
                // another re-subscribing agent must not send before this one hears it
                let mut go = false;
                while !go && !stop && !orphaned.stop() {
                    ports
                        .obs_listen
                        .timed_wait(
                            |a| match a.id.as_value() {
                                event::GO => go = true,
                                event::STOP => stop = true,
                                _ => {}
                            },
                            SLICE,
                        )
                        .map_err(|e| err("waiting to go on", e))?;
                    wakeups += 1;
                }
            }
            let (bs, ws): (&[Beacon], &[BehaviouralWindow]) = match (t, windows.as_mut()) {
                (0, _) => (&[], &[]),
                (_, None) => (beacons.of_tick(t - 1), &[]),
                (_, Some(w)) => (beacons.of_tick(t - 1), w.of_tick(t - 1)),
            };
            let bs = heard(&radio_prev, bs, &mut beacons_heard);
            let ws = heard(&radio_prev, ws, &mut windows_heard);
            delivered.count(robot, bs, ws);
            radio_prev = obs.radio;
            let out = agent.step(&obs, bs, ws);
            // local exchange: send from this tick's cell, hear the next tick's neighbours
            let pose = Some([obs.pose[0], obs.pose[1]]);
            beacons.follow(pose, t)?;
            if let Some(w) = windows.as_mut() {
                w.follow(pose, t)?;
            }
            if out.publishes_window {
                if let (Some(link), Some(w)) = (windows.as_mut(), agent.window()) {
                    link.publish(*w)?;
                }
            }
            if h.inject_bad_at_tick != 0 && t == h.inject_bad_at_tick {
                inject_bad_messages(&mut beacons, &mut send, out.beacon, out.command, n)?;
            }
            beacons.publish(out.beacon)?;
            send(out.command)?;
            // one wake-up per command: the world may take this command by polling and
            // publish the next observation before this notification, so one wake of
            // this agent can answer two ticks
            ports.cmd_notify.notify().map_err(|e| err("notify world", e))?;
            command_notifies += 1;
        }
    }
    let report = AgentReport {
        robot,
        commands_sent,
        command_notifies,
        beacons_sent: beacons.sent,
        beacons_received: beacons.received,
        beacons_rejected: beacons.rejected,
        windows_sent: windows.as_ref().map_or(0, |w| w.sent),
        windows_received: windows.as_ref().map_or(0, |w| w.received),
        windows_rejected: windows.as_ref().map(|w| w.rejected).unwrap_or_default(),
        delivered,
        cell_opens: beacons.cell_figures().0 + windows.as_ref().map_or(0, |w| w.cell_figures().0),
        process: ProcessFigures {
            startup_cpu_s,
            ..ProcessFigures::of_self(&names::agent_node(robot), wakeups)
        },
    };
    drop(beacons);
    drop(windows);
    drop(ports);
    drop(node);
    if orphaned.orphaned() {
        return Ok(()); // nobody to report to
    }
    write_frame(&mut std::io::stdout().lock(), &report).map_err(|e| err("writing the report", e))
}

/// The test hook: one beacon and one command each with a wrong tick, an unknown robot
/// and a non-finite value, sent before the real ones (on one publisher, in order, so they
/// all reach the world within the same tick).
fn inject_bad_messages(
    beacons: &mut PeerLink<Beacon>,
    send: &mut impl FnMut(Command) -> Result<(), IpcError>,
    beacon: Beacon,
    command: Command,
    n: usize,
) -> Result<(), IpcError> {
    let mut b = [beacon; 3];
    b[0].tick += 5;
    b[1].robot = n as RobotId + 7;
    b[2].link_count = 1;
    b[2].links[0].distance = f64::NAN;
    let mut c = [command; 3];
    c[0].tick += 5;
    c[1].robot = n as RobotId + 7;
    c[2].v = f64::NAN;
    for (b, c) in b.into_iter().zip(c) {
        beacons.publish_unheld(b)?;
        send(c)?;
    }
    Ok(())
}
