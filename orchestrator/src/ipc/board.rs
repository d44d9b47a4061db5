//! Agent-to-agents messages on peer boards: every robot writes its beacon (and its
//! behavioural window `W_j`) on a board of its own, a shared-memory segment whose one
//! writer is its agent ([`super::board_segment`]); every other agent reads the boards of
//! the robots its radio heard ([`super::board_reader`]).
//!
//! Why boards and not publish-subscribe queues: a queue per pair of robots costs a
//! shared-memory connection per pair (N^2 files, segments and start-up work), every
//! `receive` scans the connections of a service from the first, and every publisher
//! reclaims its samples from each subscriber (measured at N = 200, global exchange: two
//! thirds of an agent's CPU, docs/IPC.md). A board is one segment per robot; reading it
//! copies a beacon's head (and the link to the reader, if the head's filter may name it)
//! and lends the window in place, with no queue and nothing to give back. The world never
//! reads or relays it: the suppression term stays decentralised.
//!
//! Lockstep makes two slots per kind enough, by tick parity: a message of `t` is written
//! before its sender's command of `t`, read at `t + 1`, and nobody writes `t + 2` before
//! every agent has sent its command of `t + 1`, so after reading.

use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};
use swarm_protocol::{Beacon, BehaviouralWindow, RobotId, SensedLink, MAX_BEACON_LINKS};

use super::board_beacon::BeaconHead;
use super::board_segment::Segment;
pub use super::board_segment::NEVER;
use super::error::IpcError;
use super::services::{prefix_of, Svc};

/// Peer messages an agent refused (never used), by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PeerRejections {
    /// Neither of the tick read nor older: a message claiming a later tick.
    pub wrong_tick: u64,
    /// Claiming a robot other than the board's.
    pub unknown_robot: u64,
    /// With a non-finite value or a count past its capacity.
    pub non_finite: u64,
    /// A second message of one sender for one tick (a board holds one: always 0, kept
    /// so the figures of earlier results still read).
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

/// A board as its creator (the world) holds it, so it outlives its users.
pub type Board = Segment;

/// Creates the boards of a run of `n` robots, the last robot's last: an agent that
/// finds it ready ([`all_created`]) finds every service of the run, which the world
/// creates first.
pub fn create_boards(node: &Node<Svc>, n: usize, windows: bool) -> Result<Vec<Board>, IpcError> {
    let prefix = prefix_of(node);
    (0..n as RobotId).map(|i| Segment::create(&prefix, i, windows)).collect()
}

/// True once the world (or a domain's gateway) has created every board of a run of `n`
/// robots of `cfg`, and so every service before them.
pub fn all_created(cfg: &Config, n: usize) -> bool {
    Segment::is_ready(&cfg.global.prefix.to_string(), n.max(1) as RobotId - 1)
}

/// An agent's own board, which it alone writes.
pub struct BoardWriter {
    board: Segment,
    windows: bool,
    /// The tick of the last window written.
    last_window: Option<u64>,
    /// Beacons written.
    pub beacons_sent: u64,
    /// Windows written.
    pub windows_sent: u64,
}

impl BoardWriter {
    /// Takes the writer of `robot`'s board (with window slots if `windows`).
    pub fn open(node: &Node<Svc>, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        Self::at(&prefix_of(node), robot, windows)
    }

    /// [`Self::open`] in the run of `prefix`.
    pub(super) fn at(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        let board = Segment::open(prefix, robot, windows, true)?;
        Ok(Self { board, windows, last_window: None, beacons_sent: 0, windows_sent: 0 })
    }

    /// Writes the window of its tick `tick`; before the beacon of that tick, whose head
    /// tells readers it is there.
    pub fn window(&mut self, tick: u64, w: BehaviouralWindow) {
        if self.windows {
            self.board.store_window((tick % 2) as usize, &w);
            self.last_window = Some(tick);
            self.windows_sent += 1;
        }
    }

    /// Writes the beacon of its tick `tick`: its links first, then its head.
    pub fn beacon(&mut self, tick: u64, b: &Beacon) {
        let p = (tick % 2) as usize;
        let head = BeaconHead::of(b, self.last_window == Some(tick));
        self.board.store_links(p, &b.links[..head.links_to_read()]);
        self.board.store_head(p, &head);
        self.beacons_sent += 1;
    }
}

impl BoardWriter {
    /// Writes a message carried from another domain as its robot wrote it there: the
    /// window of `tick` first, then the beacon (a gateway's mirror of a remote board).
    pub fn copy(&mut self, tick: u64, beacon: Beacon, window: Option<BehaviouralWindow>) {
        if let Some(w) = window {
            self.window(tick, w);
        }
        self.beacon(tick, &beacon);
    }
}

/// A gateway's reading end of one board of its domain, whose messages it carries to the
/// other domains.
pub struct BoardTap(Opened);

impl BoardTap {
    /// Opens `robot`'s board to read (with its window slots if `windows`).
    pub fn open(node: &Node<Svc>, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        Self::at(&prefix_of(node), robot, windows)
    }

    /// [`Self::open`] in the run of `prefix`.
    pub(super) fn at(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        Ok(Self(Opened::of(prefix, robot, windows)?))
    }

    /// What the board holds for `tick`, as every reader of that tick finds it: the
    /// beacon and, if its head says so, the window; `None` if nothing of `tick` or later
    /// was written (its robot stopped) or a slot was being written. Unchecked: the
    /// readers judge it, as they would.
    pub fn read(&self, tick: u64) -> Option<(Beacon, Option<BehaviouralWindow>)> {
        let (beacon, window) = self.0.take_whole(tick).ok()??;
        let window = match window {
            true => {
                let mut w = BehaviouralWindow::empty(NEVER, 0);
                self.0.window(tick, &mut w).ok()?;
                Some(w)
            }
            false => None,
        };
        Some((beacon, window))
    }
}

/// A slot of a board was being written while it was read: under lockstep only a writer
/// writing a later tick does that.
pub(super) struct Torn;

/// What an agent holds of another robot's board.
pub(super) struct Opened {
    board: Segment,
    windows: bool,
}

impl Opened {
    /// Maps robot `robot`'s board of the run of `prefix` to read.
    pub(super) fn of(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        Ok(Self { board: Segment::open(prefix, robot, windows, false)?, windows })
    }

    /// The head the board holds for `tick`, if one of `tick` or later was written (not
    /// never, and its robot did not stop writing).
    fn head(&self, tick: u64) -> Result<Option<BeaconHead>, Torn> {
        let head = self.board.heads()[(tick % 2) as usize].load().ok_or(Torn)?;
        Ok((head.tick != NEVER && head.tick >= tick).then_some(head))
    }

    /// True if the board's window of `tick` is to be read with its beacon `head`.
    fn has_window(&self, tick: u64, head: &BeaconHead) -> bool {
        self.windows && head.tick == tick && head.window == 1
    }

    /// Reads what the board holds for `tick` into `beacon`, as robot `me` reads it
    /// ([`Beacon::addressed_to`]; the links only if its head may name `me`):
    /// `Some(true)` if its head is of `tick` and says a window is there too
    /// ([`Self::window`] reads it). `None` if nothing of `tick` or later was written.
    pub(super) fn take_addressed(
        &self,
        tick: u64,
        me: RobotId,
        beacon: &mut Beacon,
    ) -> Result<Option<bool>, Torn> {
        let Some(head) = self.head(tick)? else { return Ok(None) };
        let link = match head.tick == tick && head.may_sense(me) {
            true => self.board.links()[(tick % 2) as usize]
                .load_first(head.links_to_read(), |l| l.id == me)
                .ok_or(Torn)?,
            false => None,
        };
        head.address_into(me, link, beacon);
        Ok(Some(self.has_window(tick, &head)))
    }

    /// [`Self::take_addressed`] of the whole beacon, every link: what a gateway carries.
    fn take_whole(&self, tick: u64) -> Result<Option<(Beacon, bool)>, Torn> {
        let Some(head) = self.head(tick)? else { return Ok(None) };
        let mut links = [SensedLink::default(); MAX_BEACON_LINKS];
        let links = &mut links[..head.links_to_read()];
        if head.tick == tick && !self.board.links()[(tick % 2) as usize].load_prefix_into(links) {
            return Err(Torn);
        }
        Ok(Some((head.join(links), self.has_window(tick, &head))))
    }

    /// Reads the window of `tick` into `window`, in place: what a gateway carries.
    fn window(&self, tick: u64, window: &mut BehaviouralWindow) -> Result<(), Torn> {
        match self.board.windows()[(tick % 2) as usize].load_into(window) {
            true => Ok(()),
            false => Err(Torn),
        }
    }

    /// The window of `tick` lent in place, with the sequence number to check it by after
    /// its use ([`super::shm::Slot::lend`]): a window is 9.6 kB, and a reader of N boards that copied
    /// each would hold N of them (9.6 GB over the agents at N = 1000).
    pub(super) fn lend_window(&self, tick: u64) -> Result<(&BehaviouralWindow, u64), Torn> {
        self.board.windows()[(tick % 2) as usize].lend().ok_or(Torn)
    }

    /// True if the window of `tick` lent under `seq` was not written over since.
    pub(super) fn window_unchanged(&self, tick: u64, seq: u64) -> bool {
        self.board.windows()[(tick % 2) as usize].unchanged(seq)
    }
}
