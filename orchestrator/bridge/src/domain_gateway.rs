//! The gateway of a domain other than the world's: it stands in for the world there.
//! It creates what the world would (its agents' channels, its doorbell, and every
//! robot's peer board), passes on the observations the world's gateway sends,
//! writes the other domains' beacons and windows on mirror boards, and sends its agents'
//! commands up, each after the board its agent wrote before it.
//!
//! Two threads, each with its own iceoryx2 node:
//! - down (this thread): applies the world gateway's payloads in order: mirror boards of
//!   `t - 1`, then the observations of `t` that make the agents read them, stop requests.
//! - up: wakes on the domain's doorbell (every agent rings it), reads each
//!   agent's board of the tick it was sent, and sends board and command in one payload.
//!
//! If the world's gateway is lost, the agents are asked to stop (they report as usual)
//! and the gateway ends: the world has recorded them as lost.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};

use swarm_orchestrator::ipc::board::{create_boards, BoardTap, BoardWriter};
use swarm_orchestrator::ipc::channel_segment::Channel;
use swarm_orchestrator::ipc::doorbell::WorldBell;
use swarm_orchestrator::ipc::names::HELLO_TICK;
use swarm_orchestrator::ipc::services::{create_channels, make_node, open_channel, prefix_of};
use swarm_orchestrator::ipc::supervision::StopFlags;
use swarm_protocol::{Radio, RobotId};

use crate::error::GatewayError;
use crate::gateway::{Carried, Ends, Gateway, SLICE};
use crate::link::{Liveness, Receiver, Sender, Watch};
use crate::wire::{token_key, Frame, Packet, Tally};

/// No observation forwarded yet.
const NONE: u64 = u64::MAX;

/// Runs domain `g.domain`'s gateway until the orchestrator asks it to stop or the
/// world's gateway is lost; returns what it sent, received, and whether it was lost.
pub fn run(g: &Gateway, ends: Ends, stop: &StopFlags) -> Result<Carried, GatewayError> {
    let Ends { senders, receiver, watch } = ends;
    let sender =
        senders.into_iter().next().flatten().ok_or_else(|| GatewayError::Usage("no link up".into()))?;
    let robots = g.split.domains.robots_in(g.domain);
    // the tick of the observation last forwarded to each robot of the domain (by index)
    let shared = Arc::new(Shared {
        ticks: robots.iter().map(|_| AtomicU64::new(NONE)).collect(),
        robots,
        exports: Exports::default(),
        quit: AtomicBool::new(false),
    });
    let (ready_tx, ready_rx) = mpsc::channel();
    let up = {
        let (g, shared) = (g.clone(), shared.clone());
        std::thread::spawn(move || up_thread(&g, &shared, sender, ready_tx))
    };
    let down = down_thread(g, &shared, receiver, &watch, ready_rx, stop);
    shared.quit.store(true, Ordering::SeqCst);
    let up_sent = up.join().map_err(|_| GatewayError::Usage("the up thread panicked".into()))??;
    let (received, lost) = down?;
    Ok(Carried { sent: up_sent, received, lost, round_trip: None })
}

/// What both threads share.
struct Shared {
    /// The robots of the domain.
    robots: Vec<RobotId>,
    /// By robot of the domain, the tick of the observation last forwarded to it.
    ticks: Vec<AtomicU64>,
    exports: Exports,
    /// The up thread ends.
    quit: AtomicBool,
}

/// The robots whose boards of a tick cross (the world gateway's [`Frame::Exports`]),
/// from the down thread to the up thread.
#[derive(Default)]
struct Exports(Mutex<Option<(u64, Radio)>>);

impl Exports {
    fn set(&self, tick: u64, robots: Radio) {
        *self.0.lock().unwrap_or_else(|p| p.into_inner()) = Some((tick, robots));
    }

    fn has(&self, tick: u64, robot: RobotId) -> bool {
        let g = self.0.lock().unwrap_or_else(|p| p.into_inner());
        g.as_ref().is_some_and(|(t, r)| *t == tick && r.hears(robot))
    }
}

fn down_thread(
    g: &Gateway,
    sh: &Shared,
    receiver: Receiver,
    watch: &Watch,
    ready: mpsc::Receiver<()>,
    stop: &StopFlags,
) -> Result<(Tally, bool), GatewayError> {
    let (robots, ticks, exports) = (&sh.robots, &sh.ticks, &sh.exports);
    let node = make_node(&g.cfg()?, "gateway-down")?;
    // the channels and the world's doorbell first: an agent that finds the last board
    // opens them next
    let _ = ready.recv();
    let obs = robots.iter().map(|&r| open_channel(&node, r)).collect::<Result<Vec<_>, _>>()?;
    let _boards = create_boards(&node, g.n, g.windows)?;
    let mut index = vec![None; g.n];
    robots.iter().enumerate().for_each(|(at, &r)| index[r as usize] = Some(at));
    let mut mirrors: Vec<Option<BoardWriter>> = (0..g.n as RobotId)
        .map(|r| index[r as usize].is_none().then(|| BoardWriter::open(&node, r, g.windows)).transpose())
        .collect::<Result<_, _>>()?;
    let world = token_key(&g.split.run_id, 0);
    let mut received = Tally::default();
    let mut stopped = vec![false; robots.len()];
    while !stop.stop() {
        if let Some(Liveness::Gone(k)) = watch.try_next() {
            // gone after asking every agent here to stop: the run's end, no loss
            if k == world && stopped.iter().all(|s| *s) {
                return Ok((received, false));
            }
            if k == world {
                obs.iter().for_each(Channel::ask_to_stop);
                return Ok((received, true));
            }
        }
        let Some(payload) = receiver.recv_timeout(SLICE)? else { continue };
        let frames = Packet::decode(&payload, &mut received)?;
        // before the observations they come with: an agent's command may follow at once
        for f in &frames {
            if let Frame::Exports { tick, robots } = f {
                exports.set(*tick, *robots);
            }
        }
        for f in frames {
            match f {
                Frame::Board { robot, tick, beacon, window } => {
                    if let Some(Some(m)) = mirrors.get_mut(robot as usize) {
                        m.copy(tick, beacon, window.map(|w| *w));
                    }
                }
                Frame::Observation(o) => {
                    let Some(&Some(at)) = index.get(o.robot as usize) else { continue };
                    ticks[at].store(o.tick, Ordering::SeqCst);
                    obs[at].publish(&o);
                }
                Frame::Stop { robot } => {
                    if let Some(&Some(at)) = index.get(robot as usize) {
                        stopped[at] = true;
                        obs[at].ask_to_stop();
                    }
                }
                Frame::Command { .. } | Frame::Exports { .. } => {}
            }
        }
    }
    Ok((received, false))
}

fn up_thread(
    g: &Gateway,
    sh: &Shared,
    sender: Sender,
    ready: mpsc::Sender<()>,
) -> Result<Tally, GatewayError> {
    let (robots, ticks, exports) = (&sh.robots, &sh.ticks, &sh.exports);
    let node = make_node(&g.cfg()?, "gateway-up")?;
    // this thread's: it takes the commands, and the channels outlive every agent's use
    let channels = create_channels(&node, robots.iter().copied())?;
    let bell = WorldBell::create(&prefix_of(&node))?;
    let _ = ready.send(());
    let mut taps: Vec<Option<BoardTap>> = robots.iter().map(|_| None).collect();
    let mut board_sent = vec![NONE; robots.len()];
    let mut packet = Packet::default();
    let mut sent = Tally::default();
    while !sh.quit.load(Ordering::SeqCst) {
        let seen = bell.bell().rung();
        for (at, channel) in channels.iter().enumerate() {
            while let Some(command) = channel.take() {
                // its board exists once it has said hello (it opens its writer first)
                if command.tick == HELLO_TICK && taps[at].is_none() {
                    taps[at] = Some(BoardTap::open(&node, robots[at], g.windows)?);
                }
                let tick = ticks[at].load(Ordering::SeqCst);
                if tick != NONE && board_sent[at] != tick && exports.has(tick, robots[at]) {
                    board_sent[at] = tick;
                    if let Some((beacon, window)) = taps[at].as_ref().and_then(|t| t.read(tick)) {
                        packet.push(&Frame::Board {
                            robot: robots[at],
                            tick,
                            beacon,
                            window: window.map(Box::new),
                        })?;
                    }
                }
                packet.push(&Frame::Command { channel: robots[at], command })?;
            }
        }
        if !packet.is_empty() {
            sender.send(packet.bytes())?;
            packet.take(&mut sent);
        }
        bell.bell().wait(seen, SLICE);
    }
    Ok(sent)
}
