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
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use swarm_orchestrator::ipc::board::{BoardTap, BoardWriter};
use swarm_orchestrator::ipc::channel_segment::Channel;
use swarm_orchestrator::ipc::domain::domain_node;
use swarm_orchestrator::ipc::doorbell::WorldBell;
use swarm_orchestrator::ipc::figures::Latency;
use swarm_orchestrator::ipc::services::{
    gateway_tick_listener, make_node, open_channel, open_world_bell, retry, Svc,
};
use swarm_orchestrator::ipc::supervision::{start_up_deadlines, wait_once, StopFlags};
use swarm_orchestrator::ipc::IpcError;
use swarm_protocol::{Observation, Radio, RobotId};

use crate::error::GatewayError;
use crate::gateway::{Carried, Ends, Gateway, SLICE};
use crate::link::{Liveness, Receiver, Sender, Watch};
use crate::route::Routes;
use crate::wire::{domain_of_token, Frame, Packet, Tally};

/// Runs the world's gateway until the orchestrator asks it to stop; returns what it
/// sent, received, and whether some domain was lost.
pub fn run(g: &Gateway, ends: Ends, stop: &StopFlags) -> Result<Carried, GatewayError> {
    let Ends { senders, receiver, watch } = ends;
    let senders = Arc::new(senders);
    let routes = Arc::new(Shared::new(g.split.domains.count));
    let (ready_tx, ready_rx) = mpsc::channel();
    let quit = Arc::new(AtomicBool::new(false));
    let up = {
        let (g, senders, routes, quit) = (g.clone(), senders.clone(), routes.clone(), quit.clone());
        std::thread::spawn(move || up_thread(&g, &senders, &routes, receiver, watch, ready_rx, &quit))
    };
    let down = down_thread(g, &senders, &routes, ready_tx, stop);
    quit.store(true, Ordering::SeqCst);
    let (up_sent, up_received, lost) =
        up.join().map_err(|_| GatewayError::Usage("the up thread panicked".into()))??;
    let mut sent = down?;
    sent.merge(&up_sent);
    let mut trips = std::mem::take(&mut *routes.samples.lock().unwrap_or_else(|p| p.into_inner()));
    let round_trip = (!trips.is_empty()).then(|| Latency::of(&mut trips));
    Ok(Carried { sent, received: up_received, lost, round_trip })
}

/// A robot's channel as the down thread reads it: the tick of the observation it reads
/// next.
struct Watched {
    robot: RobotId,
    channel: Channel,
    next: u64,
}

impl Watched {
    fn open(node: &Node<Svc>, robot: RobotId) -> Result<Self, IpcError> {
        Ok(Self { robot, channel: open_channel(node, robot)?, next: 0 })
    }

    /// The observations written since the last call, in tick order.
    fn drain(&mut self) -> impl Iterator<Item = Observation> + '_ {
        std::iter::from_fn(|| self.channel.next_observation(&mut self.next))
    }
}

/// What the down thread holds: the channels of every robot (the other domains' to
/// forward, and their stop requests; this domain's for their radios), the taps on this
/// domain's boards, and the world's wake-up.
struct Down {
    remote: Vec<Watched>,
    local: Vec<(Watched, BoardTap)>,
    tick: Listener<Svc>,
}

fn open_down(g: &Gateway, node: &Node<Svc>) -> Result<Down, IpcError> {
    let (_, timeout) = start_up_deadlines(g.n);
    let of = |r: &RobotId| g.split.domains.of(*r);
    retry(timeout, || {
        let remote = (0..g.n as RobotId)
            .filter(|r| of(r) != 0)
            .map(|r| Watched::open(node, r))
            .collect::<Result<Vec<_>, IpcError>>()?;
        let local = (0..g.n as RobotId)
            .filter(|r| of(r) == 0)
            .map(|r| Ok((Watched::open(node, r)?, BoardTap::open(node, r, g.windows)?)))
            .collect::<Result<Vec<_>, IpcError>>()?;
        Ok(Down { remote, local, tick: gateway_tick_listener(node)? })
    })
}

/// The down thread's state between wakes.
struct Forward {
    /// Per domain, the observations of this wake.
    obs: Vec<Vec<Observation>>,
    /// Stop requests of this wake.
    stops: Vec<RobotId>,
    stopped: Vec<bool>,
    routes: Routes,
    /// The routes of the tick before (whose boards go out now).
    before: Routes,
}

fn down_thread(
    g: &Gateway,
    senders: &[Option<Sender>],
    routes: &Shared,
    ready: mpsc::Sender<()>,
    stop: &StopFlags,
) -> Result<Tally, GatewayError> {
    let node = make_node(&g.cfg()?, "gateway-down")?;
    let mut d = open_down(g, &node)?;
    let _ = ready.send(());
    let k = g.split.domains.count as usize;
    let mut packets: Vec<Packet> = (0..k).map(|_| Packet::default()).collect();
    let mut f = Forward {
        obs: vec![Vec::new(); k],
        stops: Vec::new(),
        stopped: vec![false; g.n],
        routes: Routes::new(&g.split.domains),
        before: Routes::new(&g.split.domains),
    };
    let mut sent = Tally::default();
    let last_tick = g.ticks.saturating_sub(1);
    while !stop.stop() {
        let mut woken = false;
        wait_once(&d.tick, |_| woken = true, SLICE)
            .map_err(|e| IpcError::messaging("waiting for the world", e))?;
        // only once the world says a round is out: the routes need every radio of it
        if !woken {
            continue;
        }
        let Some(t) = collect(g, &mut d, &mut f)? else {
            stops_out(g, &mut f, &mut packets)?;
            for (dom, ended) in routes.ended.iter().enumerate().skip(1) {
                let all = (0..g.n).all(|r| g.split.domains.of(r as RobotId) as usize != dom || f.stopped[r]);
                ended.store(all, Ordering::SeqCst);
            }
            flush(&mut packets, senders, &mut sent)?;
            continue;
        };
        for dom in (1..k).filter(|&dom| !f.obs[dom].is_empty()) {
            routes.sent(dom, t);
        }
        forward(&d, &mut f, t, t == last_tick, &mut packets)?;
        routes.set(t, &f.routes);
        std::mem::swap(&mut f.routes, &mut f.before);
        stops_out(g, &mut f, &mut packets)?;
        flush(&mut packets, senders, &mut sent)?;
    }
    Ok(sent)
}

/// Onto each other domain's packet, for tick `t`: the boards of `t - 1` of this
/// domain's robots it heard, its observations, and which of its boards cross (none at
/// the `last` tick: they are never read).
fn forward(
    d: &Down,
    f: &mut Forward,
    t: u64,
    last: bool,
    packets: &mut [Packet],
) -> Result<(), GatewayError> {
    for (dom, (obs, p)) in f.obs.iter_mut().zip(packets.iter_mut()).enumerate().skip(1) {
        if obs.is_empty() {
            continue;
        }
        if let Some(prev) = t.checked_sub(1) {
            boards_of(&d.local, prev, &f.before, dom as u32, p)?;
        }
        for o in obs.drain(..) {
            p.push(&Frame::Observation(o))?;
        }
        let robots = if last { Radio::default() } else { f.routes.exports(dom as u32) };
        p.push(&Frame::Exports { tick: t, robots })?;
    }
    Ok(())
}

/// Takes every observation and stop request of this wake: the routes of its tick and
/// the observations to forward, by domain. Returns the tick, if any observation came.
fn collect(g: &Gateway, d: &mut Down, f: &mut Forward) -> Result<Option<u64>, GatewayError> {
    let mut tick = None;
    f.routes.clear();
    for (w, _) in &mut d.local {
        let r = w.robot;
        for o in w.drain() {
            f.routes.heard_by(r, &o.radio);
            tick = tick.max(Some(o.tick));
        }
    }
    for w in &mut d.remote {
        let r = w.robot;
        // once per robot: `stops_out` sends it once
        if w.channel.stop_asked() && !f.stopped[r as usize] {
            f.stops.push(r);
        }
        for o in w.drain() {
            f.routes.heard_by(r, &o.radio);
            tick = tick.max(Some(o.tick));
            f.obs[g.split.domains.of(r) as usize].push(o);
        }
    }
    Ok(tick)
}

/// The stop requests of this wake, once per robot, onto its domain's packet.
fn stops_out(g: &Gateway, f: &mut Forward, packets: &mut [Packet]) -> Result<(), GatewayError> {
    for r in f.stops.drain(..) {
        if !std::mem::replace(&mut f.stopped[r as usize], true) {
            packets[g.split.domains.of(r) as usize].push(&Frame::Stop { robot: r })?;
        }
    }
    Ok(())
}

/// The boards of `tick` of this domain's robots that domain `dom` heard, onto `packet`.
fn boards_of(
    local: &[(Watched, BoardTap)],
    tick: u64,
    routes: &Routes,
    dom: u32,
    packet: &mut Packet,
) -> Result<(), GatewayError> {
    for (w, tap) in local.iter().filter(|(w, _)| routes.needs(dom, w.robot)) {
        if let Some((beacon, window)) = tap.read(tick) {
            packet.push(&Frame::Board { robot: w.robot, tick, beacon, window: window.map(Box::new) })?;
        }
    }
    Ok(())
}

/// One domain's round trip: from sending it the observations of `tick` to the last of
/// its commands of `tick` so far.
#[derive(Clone, Copy, Default)]
pub(crate) struct Trip {
    tick: u64,
    sent: Option<Instant>,
    back: Option<Instant>,
}

/// The routes of the latest tick, from the down thread to the up thread (which relays
/// the boards of that tick between other domains).
#[derive(Default)]
pub(crate) struct Shared {
    routes: Mutex<Option<(u64, Routes)>>,
    /// By domain: the tick last sent, when, and when its last command came back so far.
    trips: Mutex<Vec<Trip>>,
    /// Every finished round trip, nanoseconds.
    samples: Mutex<Vec<u64>>,
    /// By domain, every robot of it was asked to stop: its gateway may go.
    ended: Vec<AtomicBool>,
}

impl Shared {
    fn new(domains: u32) -> Self {
        Self {
            routes: Mutex::new(None),
            trips: Mutex::new(vec![Trip::default(); domains as usize]),
            samples: Mutex::new(Vec::new()),
            ended: (0..domains).map(|_| AtomicBool::new(false)).collect(),
        }
    }

    /// The observations of `tick` went to domain `d` now: closes its last round trip.
    fn sent(&self, d: usize, tick: u64) {
        let mut trips = self.trips.lock().unwrap_or_else(|p| p.into_inner());
        let t = &mut trips[d];
        if let (Some(at), Some(back)) = (t.sent, t.back) {
            self.samples.lock().unwrap_or_else(|p| p.into_inner()).push((back - at).as_nanos() as u64);
        }
        *t = Trip { tick, sent: Some(Instant::now()), back: None };
    }

    /// A command of `tick` came back from domain `d` now.
    fn back(&self, d: usize, tick: u64) {
        let mut trips = self.trips.lock().unwrap_or_else(|p| p.into_inner());
        if trips[d].tick == tick && trips[d].sent.is_some() {
            trips[d].back = Some(Instant::now());
        }
    }

    fn set(&self, tick: u64, routes: &Routes) {
        *self.routes.lock().unwrap_or_else(|p| p.into_inner()) = Some((tick, routes.clone()));
    }

    /// Domain `e` heard robot `j` at `tick`.
    fn needs(&self, tick: u64, e: u32, j: RobotId) -> bool {
        let g = self.routes.lock().unwrap_or_else(|p| p.into_inner());
        g.as_ref().is_some_and(|(t, r)| *t == tick && r.needs(e, j))
    }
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

/// What the up thread holds: the channels and mirror boards of the other domains'
/// robots, by robot (`None` for this domain's), and the world's wake-up.
struct Up {
    channels: Vec<Option<Channel>>,
    mirrors: Vec<Option<BoardWriter>>,
    wake_world: WorldBell,
}

fn open_up(g: &Gateway, node: &Node<Svc>) -> Result<Up, IpcError> {
    let (_, timeout) = start_up_deadlines(g.n);
    retry(timeout, || {
        let mut channels = Vec::with_capacity(g.n);
        let mut mirrors = Vec::with_capacity(g.n);
        for r in 0..g.n as RobotId {
            let remote = g.split.domains.of(r) != 0;
            channels.push(if remote { Some(open_channel(node, r)?) } else { None });
            mirrors.push(if remote { Some(BoardWriter::open(node, r, g.windows)?) } else { None });
        }
        Ok(Up { channels, mirrors, wake_world: open_world_bell(node)? })
    })
}

fn up_thread(
    g: &Gateway,
    senders: &[Option<Sender>],
    routes: &Shared,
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
                    // gone once all its robots were asked to stop: the run's end, no loss
                    lost |= markers[d as usize].take().is_some()
                        && !routes.ended[d as usize].load(Ordering::SeqCst);
                }
            }
        }
        let Some(payload) = receiver.recv_timeout(SLICE)? else { continue };
        let mut notify = false;
        for f in Packet::decode(&payload, &mut received)? {
            match f {
                Frame::Board { robot, tick, beacon, ref window } => {
                    let from = g.split.domains.of(robot.min(g.n as RobotId - 1));
                    if let Some(Some(m)) = up.mirrors.get_mut(robot as usize) {
                        m.copy(tick, beacon, window.as_deref().copied());
                    }
                    let to = |e: usize| e != 0 && e as u32 != from && routes.needs(tick, e as u32, robot);
                    // relayed as it came, encoded again, not cloned
                    for (_, p) in relays.iter_mut().enumerate().filter(|&(e, _)| to(e)) {
                        p.push(&f)?;
                    }
                }
                Frame::Command { channel, command } => {
                    if (channel as usize) < g.n {
                        routes.back(g.split.domains.of(channel) as usize, command.tick);
                    }
                    if let Some(Some(c)) = up.channels.get(channel as usize) {
                        if !c.send(&command) {
                            return Err(IpcError::messaging(
                                "sending a command",
                                format!("the world has not taken robot {channel}'s last commands"),
                            )
                            .into());
                        }
                        notify = true;
                    }
                }
                Frame::Observation(_) | Frame::Stop { .. } | Frame::Exports { .. } => {}
            }
        }
        flush(&mut relays, senders, &mut sent)?;
        if notify {
            up.wake_world.bell().ring();
        }
    }
    drop(markers.drain(..));
    Ok((sent, received, lost))
}
