//! Agent-to-agents messages: one publish-subscribe service per message kind, read in
//! robot-id order and validated on arrival.
//!
//! A kind is a [`PeerMessage`]: the beacon now, and the fault detector's behavioural
//! window later. Adding a kind is an `impl PeerMessage`, one more
//! [`super::services::create_peer_service`] in the world and one more [`PeerLink`] in
//! the agent; the tick protocol does not change. Every peer message of tick `t` is in
//! shared memory before the world publishes observation `t + 1`, so the observation's
//! event is the only wake-up an agent needs.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};
use swarm_protocol::ipc as names;
use swarm_protocol::{Beacon, RobotId};

use super::services::{err, service_name, Svc};
use super::IpcError;

/// A fixed-size message every agent sends to every other agent.
pub trait PeerMessage: Copy + std::fmt::Debug + ZeroCopySend + 'static {
    /// The service's kind (see [`names::peer_service`]).
    const KIND: &'static str;
    /// The tick it was sent in.
    fn tick(&self) -> u64;
    /// Its sender.
    fn sender(&self) -> RobotId;
    /// True if every value in it is finite and every count within its capacity.
    fn is_well_formed(&self) -> bool;
}

impl PeerMessage for Beacon {
    const KIND: &'static str = names::BEACON_KIND;
    fn tick(&self) -> u64 {
        self.tick
    }
    fn sender(&self) -> RobotId {
        self.robot
    }
    fn is_well_formed(&self) -> bool {
        (self.link_count as usize) <= self.links.len() && self.links().iter().all(|l| l.distance.is_finite())
    }
}

/// Peer messages an agent refused (never used), by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PeerRejections {
    /// Neither of the previous nor of the current tick.
    pub wrong_tick: u64,
    /// From a robot id outside `0..N`.
    pub unknown_robot: u64,
    /// With a non-finite value or a count past its capacity.
    pub non_finite: u64,
    /// A second message of one sender for one tick.
    pub duplicate: u64,
}

impl PeerRejections {
    /// Adds `o` to `self`.
    pub fn add(&mut self, o: &Self) {
        self.wrong_tick += o.wrong_tick;
        self.unknown_robot += o.unknown_robot;
        self.non_finite += o.non_finite;
        self.duplicate += o.duplicate;
    }

    /// All refusals.
    pub fn total(&self) -> u64 {
        self.wrong_tick + self.unknown_robot + self.non_finite + self.duplicate
    }
}

/// One agent's end of the peer service of kind `M`.
pub struct PeerLink<M: PeerMessage> {
    publisher: Publisher<Svc, M, ()>,
    subscriber: Subscriber<Svc, M, ()>,
    me: RobotId,
    /// Per sender, the messages of the previous and the current tick (at most two:
    /// a faster agent may already have sent tick `t` while this one reads `t - 1`).
    held: Vec<[Option<M>; 2]>,
    /// Refusals so far.
    pub rejected: PeerRejections,
    /// Messages published.
    pub sent: u64,
    /// Messages received and accepted.
    pub received: u64,
}

impl<M: PeerMessage> PeerLink<M> {
    /// Opens the service the world created, for agent `me` of `n`.
    pub fn open(node: &Node<Svc>, me: RobotId, n: usize) -> Result<Self, IpcError> {
        let ps = node
            .service_builder(&service_name(&names::peer_service(M::KIND))?)
            .publish_subscribe::<M>()
            .open()
            .map_err(|e| err(M::KIND, e))?;
        let publisher = ps.publisher_builder().max_loaned_samples(1).create().map_err(|e| err(M::KIND, e))?;
        let subscriber = ps.subscriber_builder().create().map_err(|e| err(M::KIND, e))?;
        Ok(Self {
            publisher,
            subscriber,
            me,
            held: vec![[None, None]; n],
            rejected: PeerRejections::default(),
            sent: 0,
            received: 0,
        })
    }

    /// Sends `m` to every other agent (and keeps it as this agent's own).
    pub fn publish(&mut self, m: M) -> Result<(), IpcError> {
        self.publish_unheld(m)?;
        self.hold(m);
        Ok(())
    }

    /// Sends `m` without keeping it as this agent's own (the malformed-message test hook).
    pub fn publish_unheld(&mut self, m: M) -> Result<(), IpcError> {
        self.publisher
            .loan_uninit()
            .map_err(|e| err(M::KIND, e))?
            .write_payload(m)
            .send()
            .map_err(|e| err(M::KIND, e))?;
        self.sent += 1;
        Ok(())
    }

    fn hold(&mut self, m: M) {
        // slot 1 holds the newer tick, slot 0 the older
        let slots = &mut self.held[m.sender() as usize];
        match slots[1] {
            None => slots[1] = Some(m),
            Some(b) if b.tick() < m.tick() => {
                slots[0] = slots[1];
                slots[1] = Some(m);
            }
            Some(_) => slots[0] = Some(m),
        }
    }

    /// Drains what arrived, while this agent is at tick `now`: messages of `now - 1` and
    /// `now` are kept, anything else is refused and counted.
    pub fn drain(&mut self, now: u64) -> Result<(), IpcError> {
        let n = self.held.len() as RobotId;
        while let Some(s) = self.subscriber.receive().map_err(|e| err(M::KIND, e))? {
            let m: M = *s;
            drop(s);
            let from = m.sender();
            if from == self.me {
                continue; // our own, already held
            }
            if from >= n {
                self.rejected.unknown_robot += 1;
            } else if m.tick() > now || m.tick() + 1 < now {
                self.rejected.wrong_tick += 1;
            } else if !m.is_well_formed() {
                self.rejected.non_finite += 1;
            } else if self.held[from as usize].iter().flatten().any(|h| h.tick() == m.tick()) {
                self.rejected.duplicate += 1;
            } else {
                self.received += 1;
                self.hold(m);
            }
        }
        Ok(())
    }

    /// The messages of tick `tick`, one per sender that sent one, in robot-id order.
    pub fn of_tick(&self, tick: u64, out: &mut Vec<M>) {
        out.clear();
        out.extend(self.held.iter().flat_map(|s| s.iter().flatten().find(|m| m.tick() == tick)).copied());
    }
}
