//! The world's gateway (domain 0): carries the observations and stop requests of the
//! robots of other domains, and the beacons and windows of this domain's robots, to the
//! domains' gateways; takes their commands to the world and their beacons and windows
//! onto mirror boards here (and on to the other domains).
//!
//! Two threads, each with its own iceoryx2 node (ports stay in the thread that made
//! them):
//! - down (this thread): wakes on the world's [`GATEWAY_TICK`], once the observations of
//!   a tick are out. Before a domain's first observation of tick `t` it sends the boards
//!   of `t - 1` of this domain's robots: every command of `t - 1` is in, so every one of
//!   them is written, and on the ordered link they land before the observation that
//!   makes their readers read them.
//! - up: takes each domain's payloads, mirrors boards, relays them to the other domains,
//!   then publishes the commands and wakes the world. A board relayed on is put before
//!   the command that let the world publish the next tick, so before that tick's
//!   observations too.
//!
//! For every other domain it holds a node ([`domain_node`]) while that domain's gateway
//! is connected; the world reads that domain's robots as alive through it.
//!
//! [`GATEWAY_TICK`]: swarm_orchestrator::ipc::names::GATEWAY_TICK

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};

use iceoryx2::prelude::*;
use swarm_orchestrator::ipc::board::{BoardTap, BoardWriter};
use swarm_orchestrator::ipc::domain::domain_node;
use swarm_orchestrator::ipc::names::event;
use swarm_orchestrator::ipc::services::{
    gateway_tick_listener, make_node, open_commands, open_observations, retry, Svc,
};
use swarm_orchestrator::ipc::supervision::{start_up_deadlines, wait_once, StopFlags};
use swarm_orchestrator::ipc::IpcError;
use swarm_protocol::RobotId;

use crate::error::GatewayError;
use crate::link::{Liveness, Receiver, Sender, Watch};
use crate::run::{Ends, Gateway, SLICE};
use crate::wire::{domain_of_token, Frame, Packet, Tally};

/// Runs the world's gateway until the orchestrator asks it to stop; returns what it
/// sent, received, and whether some domain was lost.
pub fn run(g: &Gateway, ends: Ends, stop: &StopFlags) -> Result<(Tally, Tally, bool), GatewayError> {
    let Ends { senders, receiver, watch } = ends;
    let senders = Arc::new(senders);
    let (ready_tx, ready_rx) = mpsc::channel();
    let quit = Arc::new(AtomicBool::new(false));
    let up = {
        let (g, senders, quit) = (g.clone(), senders.clone(), quit.clone());
        std::thread::spawn(move || up_thread(&g, &senders, receiver, watch, ready_rx, &quit))
    };
    let down = down_thread(g, &senders, ready_tx, stop);
    quit.store(true, Ordering::SeqCst);
    let (up_sent, up_received, lost) =
        up.join().map_err(|_| GatewayError::Usage("the up thread panicked".into()))??;
    let mut sent = down?;
    sent.merge(&up_sent);
    Ok((sent, up_received, lost))
}

/// What the down thread holds: the observation ports of the other domains' robots, the
/// taps on this domain's boards, and the world's wake-up.
struct Down {
    remote: Vec<RobotId>,
    obs: Vec<(
        iceoryx2::port::subscriber::Subscriber<Svc, swarm_protocol::Observation, ()>,
        iceoryx2::port::listener::Listener<Svc>,
    )>,
    local: Vec<(RobotId, BoardTap)>,
    tick: iceoryx2::port::listener::Listener<Svc>,
}

fn open_down(g: &Gateway, node: &Node<Svc>) -> Result<Down, IpcError> {
    let remote: Vec<RobotId> = (0..g.n as RobotId).filter(|&r| g.split.domains.of(r) != 0).collect();
    let (_, timeout) = start_up_deadlines(g.n);
    retry(timeout, || {
        let obs = remote.iter().map(|&r| open_observations(node, r)).collect::<Result<Vec<_>, _>>()?;
        let local = (0..g.n as RobotId)
            .filter(|&r| g.split.domains.of(r) == 0)
            .map(|r| Ok((r, BoardTap::open(node, r, g.windows)?)))
            .collect::<Result<Vec<_>, IpcError>>()?;
        let tick = gateway_tick_listener(node)?;
        Ok(Down { remote: remote.clone(), obs, local, tick })
    })
}

fn down_thread(
    g: &Gateway,
    senders: &[Option<Sender>],
    ready: mpsc::Sender<()>,
    stop: &StopFlags,
) -> Result<Tally, GatewayError> {
    let node = make_node(&g.cfg()?, "gateway-down")?;
    let mut d = open_down(g, &node)?;
    let _ = ready.send(());
    let k = g.split.domains.count as usize;
    let mut packets: Vec<Packet> = (0..k).map(|_| Packet::default()).collect();
    let mut last_tick = vec![None::<u64>; k];
    let mut stopped = vec![false; g.n];
    let mut sent = Tally::default();
    while !stop.stop() {
        wait_once(&d.tick, |_| {}, SLICE).map_err(|e| IpcError::messaging("waiting for the world", e))?;
        for (at, &r) in d.remote.iter().enumerate() {
            let dom = g.split.domains.of(r) as usize;
            let mut stop_asked = false;
            d.obs[at]
                .1
                .try_wait(|e| stop_asked |= e.id.as_value() == event::STOP)
                .map_err(|e| IpcError::messaging("draining observation events", e))?;
            while let Some(s) =
                d.obs[at].0.receive().map_err(|e| IpcError::messaging("receiving an observation", e))?
            {
                let obs = *s;
                drop(s);
                if last_tick[dom].is_none_or(|t| obs.tick > t) {
                    last_tick[dom] = Some(obs.tick);
                    if let Some(prev) = obs.tick.checked_sub(1) {
                        boards_of(&mut d.local, prev, &mut packets[dom])?;
                    }
                }
                packets[dom].push(&Frame::Observation(obs))?;
            }
            if stop_asked && !stopped[r as usize] {
                stopped[r as usize] = true;
                packets[dom].push(&Frame::Stop { robot: r })?;
            }
        }
        flush(&mut packets, senders, &mut sent)?;
    }
    Ok(sent)
}

/// The boards of `tick` of this domain's robots, onto `packet`.
fn boards_of(local: &mut [(RobotId, BoardTap)], tick: u64, packet: &mut Packet) -> Result<(), GatewayError> {
    for (r, tap) in local.iter() {
        if let Some((beacon, window)) = tap.read(tick) {
            packet.push(&Frame::Board { robot: *r, tick, beacon, window })?;
        }
    }
    Ok(())
}

/// Sends every non-empty packet to its domain.
pub(crate) fn flush(
    packets: &mut [Packet],
    senders: &[Option<Sender>],
    sent: &mut Tally,
) -> Result<(), GatewayError> {
    for (p, s) in packets.iter_mut().zip(senders) {
        if let (false, Some(s)) = (p.is_empty(), s) {
            s.send(p.bytes())?;
            p.take(sent);
        }
    }
    Ok(())
}

/// What the up thread holds: the command ports and mirror boards of the other domains'
/// robots, by robot (`None` for this domain's), and a node per connected domain.
struct Up {
    commands: Vec<
        Option<(
            iceoryx2::port::publisher::Publisher<Svc, swarm_protocol::Command, ()>,
            iceoryx2::port::notifier::Notifier<Svc>,
        )>,
    >,
    mirrors: Vec<Option<BoardWriter>>,
}

fn open_up(g: &Gateway, node: &Node<Svc>) -> Result<Up, IpcError> {
    let (_, timeout) = start_up_deadlines(g.n);
    retry(timeout, || {
        let mut commands = Vec::with_capacity(g.n);
        let mut mirrors = Vec::with_capacity(g.n);
        for r in 0..g.n as RobotId {
            let remote = g.split.domains.of(r) != 0;
            commands.push(if remote { Some(open_commands(node, r)?) } else { None });
            mirrors.push(if remote { Some(BoardWriter::open(node, r, g.windows)?) } else { None });
        }
        Ok(Up { commands, mirrors })
    })
}

fn up_thread(
    g: &Gateway,
    senders: &[Option<Sender>],
    receiver: Receiver,
    watch: Watch,
    ready: mpsc::Receiver<()>,
    quit: &AtomicBool,
) -> Result<(Tally, Tally, bool), GatewayError> {
    let cfg = g.cfg()?;
    let node = make_node(&cfg, "gateway-up")?;
    let mut markers: Vec<Option<Node<Svc>>> = (0..g.split.domains.count)
        .map(|d| (d > 0).then(|| make_node(&cfg, &domain_node(d))).transpose())
        .collect::<Result<_, _>>()?;
    let mut up = open_up(g, &node)?;
    // commands only once the down thread listens for the observations they lead to
    let _ = ready.recv();
    let k = g.split.domains.count as usize;
    let mut relays: Vec<Packet> = (0..k).map(|_| Packet::default()).collect();
    let (mut sent, mut received, mut lost) = (Tally::default(), Tally::default(), false);
    while !quit.load(Ordering::SeqCst) {
        while let Some(l) = watch.try_next() {
            if let Liveness::Gone(key) = l {
                if let Some(d) = domain_of_token(&g.split.run_id, &key).filter(|&d| d > 0 && (d as usize) < k)
                {
                    lost |= markers[d as usize].take().is_some();
                }
            }
        }
        let Some(payload) = receiver.recv_timeout(SLICE)? else { continue };
        let mut notify = None;
        for f in Packet::decode(&payload, &mut received)? {
            match f {
                Frame::Board { robot, tick, beacon, window } => {
                    let from = g.split.domains.of(robot.min(g.n as RobotId - 1));
                    if let Some(Some(m)) = up.mirrors.get_mut(robot as usize) {
                        m.copy(tick, beacon, window);
                    }
                    for (_, p) in relays.iter_mut().enumerate().filter(|&(e, _)| e != 0 && e as u32 != from) {
                        p.push(&Frame::Board { robot, tick, beacon, window })?;
                    }
                }
                Frame::Command { channel, command } => {
                    if let Some(Some((publisher, notifier))) = up.commands.get(channel as usize) {
                        let s = publisher
                            .loan_uninit()
                            .map_err(|e| IpcError::messaging("loaning a command", e))?;
                        s.write_payload(command)
                            .send()
                            .map_err(|e| IpcError::messaging("sending a command", e))?;
                        notify = Some(notifier);
                    }
                }
                Frame::Observation(_) | Frame::Stop { .. } => {}
            }
        }
        flush(&mut relays, senders, &mut sent)?;
        if let Some(n) = notify {
            n.notify().map_err(|e| IpcError::messaging("waking the world", e))?;
        }
    }
    drop(markers.drain(..));
    Ok((sent, received, lost))
}
