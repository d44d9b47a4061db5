//! The kinds of agent-to-agents message: what the peer boards carry and how a
//! receiver tells a well-formed message from a malformed one.

use iceoryx2::prelude::*;
use swarm_protocol::{Beacon, BehaviouralWindow, Broadcast, WINDOW_CAPACITY};

use super::names;

/// A fixed-size message every agent sends to every other agent.
pub trait PeerMessage: Broadcast + std::fmt::Debug + ZeroCopySend + 'static {
    /// The kind's name in the figures (see [`names::peer_board_load`]).
    const KIND: &'static str;
    /// The tick it was sent in.
    fn tick(&self) -> u64;
    /// True if every value in it is finite and every count within its capacity.
    fn is_well_formed(&self) -> bool;
    /// A value to fill empty slots with (never handed out).
    fn placeholder() -> Self;
}

impl PeerMessage for Beacon {
    const KIND: &'static str = names::BEACON_KIND;
    fn tick(&self) -> u64 {
        self.tick
    }
    fn is_well_formed(&self) -> bool {
        (self.link_count as usize) <= self.links.len() && self.links().iter().all(|l| l.distance.is_finite())
    }
    fn placeholder() -> Self {
        Beacon::empty(0, 0)
    }
}

impl PeerMessage for BehaviouralWindow {
    const KIND: &'static str = names::WINDOW_KIND;
    fn tick(&self) -> u64 {
        self.tick
    }
    fn is_well_formed(&self) -> bool {
        (self.len as usize) <= WINDOW_CAPACITY
            && self.motor().iter().chain(self.sensor()).all(|v| v.is_finite())
    }
    fn placeholder() -> Self {
        BehaviouralWindow::empty(0, 0)
    }
}
