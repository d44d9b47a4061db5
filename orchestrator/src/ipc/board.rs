//! Agent-to-agents messages on peer boards: every robot writes its beacon (and its
//! behavioural window `W_j`) on a board of its own, an iceoryx2 blackboard whose one
//! writer is its agent; every other agent reads the boards of the robots its radio heard.
//!
//! Why boards and not publish-subscribe queues: a queue per pair of robots costs a
//! shared-memory connection per pair (N^2 files, segments and start-up work), every
//! `receive` scans the connections of a service from the first, and every publisher
//! reclaims its samples from each subscriber (measured at N = 200, global exchange: two
//! thirds of an agent's CPU, docs/IPC.md). A board is one segment per robot; reading it is
//! one copy, with no queue and nothing to give back. The world never reads or relays it:
//! the suppression term stays decentralised.
//!
//! Lockstep makes two slots per kind enough, by tick parity: a message of `t` is written
//! before its sender's command of `t`, read at `t + 1`, and nobody writes `t + 2` before
//! every agent has sent its command of `t + 1`, so after reading.

use iceoryx2::port::reader::EntryHandle;
use iceoryx2::port::writer::EntryHandleMut;
use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};
use swarm_protocol::{Beacon, BehaviouralWindow, Radio, RobotId, SensedLink, MAX_BEACON_LINKS};

use super::board_beacon::{BeaconHead, RestLinks, HEAD_LINKS};
use super::error::IpcError;
use super::names;
use super::peer_kind::PeerMessage;
use super::services::{service_name, Svc};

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

/// Keys of a board, each of even and odd ticks: the beacon's head, the rest of its links
/// ([`super::board_beacon`]), the window.
const HEAD_KEYS: [u64; 2] = [0, 1];
const REST_KEYS: [u64; 2] = [2, 3];
const WINDOW_KEYS: [u64; 2] = [4, 5];
/// A board whose robot was not heard for this many ticks (10 s at 6 Hz) is closed, and
/// opened again (100 us) when it is: robots a radio met once are not read again soon.
const UNHEARD_TICKS: u64 = 60;

/// The tick of a slot never written.
const NEVER: u64 = u64::MAX;

/// A board as its creator (the world) holds it, so it outlives its users.
pub type Board = iceoryx2::service::port_factory::blackboard::PortFactory<Svc, u64>;

/// Creates the board of `robot` in a run of `n` robots: every agent may read it.
fn create_board(node: &Node<Svc>, robot: RobotId, n: usize, windows: bool) -> Result<Board, IpcError> {
    let err = |e| IpcError::shared_memory("a peer board", e);
    let mut b = node
        .service_builder(&service_name(&names::peer_board(robot))?)
        .blackboard_creator::<u64>()
        .max_readers(n + 1)
        .max_nodes(n + 2);
    for p in 0..2 {
        b = b.add::<BeaconHead>(HEAD_KEYS[p], BeaconHead::empty(NEVER, robot));
        b = b.add::<RestLinks>(REST_KEYS[p], [SensedLink::default(); MAX_BEACON_LINKS - HEAD_LINKS]);
        if windows {
            b = b.add::<BehaviouralWindow>(WINDOW_KEYS[p], BehaviouralWindow::empty(NEVER, robot));
        }
    }
    b.create().map_err(err)
}

/// Creates the boards of a run of `n` robots, the last robot's last: an agent that
/// finds it ([`super::services::last_service`]) finds every service of the run.
pub fn create_boards(node: &Node<Svc>, n: usize, windows: bool) -> Result<Vec<Board>, IpcError> {
    (0..n as RobotId).map(|i| create_board(node, i, n, windows)).collect()
}

fn open_board(node: &Node<Svc>, robot: RobotId) -> Result<Board, IpcError> {
    node.service_builder(&service_name(&names::peer_board(robot))?)
        .blackboard_opener::<u64>()
        .open()
        .map_err(|e| IpcError::shared_memory("a peer board", e))
}

type Slots<T> = [EntryHandleMut<Svc, u64, T>; 2];

/// An agent's own board, which it alone writes.
pub struct BoardWriter {
    heads: Slots<BeaconHead>,
    rests: Slots<RestLinks>,
    windows: Option<Slots<BehaviouralWindow>>,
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
        let board = open_board(node, robot)?;
        let w = board.writer_builder().create().map_err(|e| IpcError::shared_memory("a board writer", e))?;
        let e = |e| IpcError::shared_memory("a board entry", e);
        let heads = [w.entry(&HEAD_KEYS[0]).map_err(e)?, w.entry(&HEAD_KEYS[1]).map_err(e)?];
        let rests = [w.entry(&REST_KEYS[0]).map_err(e)?, w.entry(&REST_KEYS[1]).map_err(e)?];
        let windows = match windows {
            true => Some([w.entry(&WINDOW_KEYS[0]).map_err(e)?, w.entry(&WINDOW_KEYS[1]).map_err(e)?]),
            false => None,
        };
        Ok(Self { heads, rests, windows, last_window: None, beacons_sent: 0, windows_sent: 0 })
    }

    /// Writes the window of its tick `tick`; before the beacon of that tick, whose head
    /// tells readers it is there.
    pub fn window(&mut self, tick: u64, w: BehaviouralWindow) {
        if let Some(ws) = self.windows.as_mut() {
            ws[(tick % 2) as usize].update_with_copy(w);
            self.last_window = Some(tick);
            self.windows_sent += 1;
        }
    }

    /// Writes the beacon of its tick `tick`: the rest of its links first, then its head.
    pub fn beacon(&mut self, tick: u64, b: &Beacon) {
        let p = (tick % 2) as usize;
        let (head, rest) = BeaconHead::split(b, self.last_window == Some(tick));
        if let Some(r) = rest {
            self.rests[p].update_with_copy(r);
        }
        self.heads[p].update_with_copy(head);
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
        Ok(Self(Opened::of(node, robot, windows)?))
    }

    /// What the board holds for `tick`, as every reader of that tick finds it: the
    /// beacon and, if its head says so, the window; `None` if nothing of `tick` or later
    /// was written (its robot stopped). Unchecked: the readers judge it, as they would.
    pub fn read(&self, tick: u64) -> Option<(Beacon, Option<BehaviouralWindow>)> {
        let p = (tick % 2) as usize;
        let head = *self.0.heads[p].get();
        if head.tick == NEVER || head.tick < tick {
            return None;
        }
        let rest = head.has_rest().then(|| *self.0.rests[p].get());
        let window = match &self.0.windows {
            Some(ws) if head.window == 1 => Some(*ws[p].get()),
            _ => None,
        };
        Some((head.join(rest.as_ref()), window))
    }
}

/// What an agent holds of another robot's board.
struct Opened {
    heads: [EntryHandle<Svc, u64, BeaconHead>; 2],
    rests: [EntryHandle<Svc, u64, RestLinks>; 2],
    windows: Option<[EntryHandle<Svc, u64, BehaviouralWindow>; 2]>,
}

impl Opened {
    fn of(node: &Node<Svc>, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        let board = open_board(node, robot)?;
        let r = board.reader_builder().create().map_err(|e| IpcError::shared_memory("a board reader", e))?;
        let e = |e| IpcError::shared_memory("a board entry", e);
        let heads = [r.entry(&HEAD_KEYS[0]).map_err(e)?, r.entry(&HEAD_KEYS[1]).map_err(e)?];
        let rests = [r.entry(&REST_KEYS[0]).map_err(e)?, r.entry(&REST_KEYS[1]).map_err(e)?];
        let windows = match windows {
            true => Some([r.entry(&WINDOW_KEYS[0]).map_err(e)?, r.entry(&WINDOW_KEYS[1]).map_err(e)?]),
            false => None,
        };
        Ok(Self { heads, rests, windows })
    }
}

/// How a message read from robot `owner`'s board for tick `tick` is taken.
fn verdict<M: PeerMessage>(m: &M, owner: RobotId, tick: u64, rejected: &mut PeerRejections) -> bool {
    if m.tick() == NEVER || m.tick() < tick {
        return false; // never written, or its robot stopped sending: nothing arrived
    }
    let r = if m.tick() > tick {
        &mut rejected.wrong_tick
    } else if m.sender() != owner {
        &mut rejected.unknown_robot
    } else if !m.is_well_formed() {
        &mut rejected.non_finite
    } else {
        return true;
    };
    *r += 1;
    false
}

/// An agent's reading end of the other robots' boards, opened as its radio first hears
/// each robot (all of them at start-up under `global` exchange).
pub struct BoardReader<'n> {
    node: &'n Node<Svc>,
    me: RobotId,
    with_windows: bool,
    /// The boards open, each with the last tick its robot was heard.
    boards: Vec<Option<(Opened, u64)>>,
    /// Close the boards of robots unheard for [`UNHEARD_TICKS`] (`local` exchange).
    closes: bool,
    /// Its own messages of the last two ticks, by parity: a robot hears itself.
    own_beacons: [Option<Beacon>; 2],
    own_windows: [Option<BehaviouralWindow>; 2],
    /// The beacons read, the first few of them this tick's (overwritten in place).
    beacons: Vec<Beacon>,
    windows: Vec<BehaviouralWindow>,
    /// Refusals so far, beacons and windows.
    pub rejected: [PeerRejections; 2],
    /// Messages read and accepted, beacons and windows.
    pub received: [u64; 2],
    /// Boards opened so far.
    pub opens: u64,
    /// Boards opened at start-up, before the first tick.
    pub opens_at_start_up: u64,
    /// The robots whose boards one read visits, in robot-id order.
    heard: Vec<RobotId>,
}

impl<'n> BoardReader<'n> {
    /// The reader of agent `me` of `n`; opens every other board now if `everyone`
    /// (`global` exchange), else as the radio first hears each robot.
    pub fn open(
        node: &'n Node<Svc>,
        me: RobotId,
        n: usize,
        windows: bool,
        everyone: bool,
    ) -> Result<Self, IpcError> {
        let mut r = Self {
            node,
            me,
            with_windows: windows,
            boards: (0..n).map(|_| None).collect(),
            closes: !everyone,
            own_beacons: [None; 2],
            own_windows: [None; 2],
            beacons: vec![Beacon::empty(NEVER, me); n],
            windows: Vec::with_capacity(n),
            rejected: [PeerRejections::default(); 2],
            received: [0; 2],
            opens: 0,
            opens_at_start_up: 0,
            heard: Vec::with_capacity(n),
        };
        if everyone {
            r.open_first_heard(0..n as RobotId)?;
        }
        Ok(r)
    }

    /// Opens now, at start-up, the boards of `robots` (those its radio reaches at tick 0:
    /// every robot under `global` exchange, [`super::first_heard`] under `local`), other
    /// than its own and those of robots past the swarm.
    pub fn open_first_heard(&mut self, robots: impl IntoIterator<Item = RobotId>) -> Result<(), IpcError> {
        let (me, n) = (self.me, self.boards.len());
        for j in robots.into_iter().filter(|&j| j != me && (j as usize) < n) {
            self.board(j, 0)?;
        }
        self.opens_at_start_up = self.opens;
        Ok(())
    }

    fn board(&mut self, j: RobotId, tick: u64) -> Result<&Opened, IpcError> {
        let slot = &mut self.boards[j as usize];
        match slot {
            Some((_, heard)) => *heard = tick,
            None => {
                *slot = Some((Opened::of(self.node, j, self.with_windows)?, tick));
                self.opens += 1;
            }
        }
        Ok(&slot.as_ref().expect("just opened").0)
    }

    /// Under `local` exchange, closes the boards of the robots not heard for
    /// [`UNHEARD_TICKS`]: each open board costs the run two files and a few mappings,
    /// and at N = 1000 a robot meets hundreds of others in a long run.
    /// Each agent closes on a tick of its own (its robot id modulo [`UNHEARD_TICKS`]): all
    /// of them at once made one tick in sixty take 4 times the others at N = 1000.
    fn close_unheard(&mut self, tick: u64) {
        if self.closes && (tick + u64::from(self.me)).is_multiple_of(UNHEARD_TICKS) {
            for b in
                self.boards.iter_mut().filter(|b| b.as_ref().is_some_and(|(_, h)| h + UNHEARD_TICKS < tick))
            {
                *b = None;
            }
        }
    }

    /// Keeps its own beacon and window of `tick`, which it hears as the others do.
    pub fn hold_own(&mut self, tick: u64, beacon: &Beacon, window: Option<BehaviouralWindow>) {
        let p = (tick % 2) as usize;
        self.own_beacons[p] = Some(*beacon);
        self.own_windows[p] = window;
    }

    /// The beacons and windows of `tick` from the robots `radio` heard (its radio of
    /// `tick`), in robot-id order, each checked as it is read.
    pub fn read(&mut self, tick: u64, radio: &Radio) -> Result<(&[Beacon], &[BehaviouralWindow]), IpcError> {
        self.windows.clear();
        let mut count = 0;
        let p = (tick % 2) as usize;
        // under local exchange only the robots heard, not every slot of the swarm
        self.heard.clear();
        match radio.everyone {
            0 => self.heard.extend(radio.members().filter(|&j| (j as usize) < self.boards.len())),
            _ => self.heard.extend(0..self.boards.len() as RobotId),
        }
        for at in 0..self.heard.len() {
            let j = self.heard[at];
            if j == self.me {
                if let Some(b) = self.own_beacons[p].filter(|b| b.tick == tick) {
                    self.beacons[count] = b;
                    count += 1;
                }
                self.windows.extend(self.own_windows[p].filter(|w| w.tick == tick));
                continue;
            }
            let board = self.board(j, tick)?;
            let head = *board.heads[p].get();
            if head.tick == NEVER || head.tick < tick {
                continue; // its robot stopped writing: nothing arrived
            }
            let current = head.tick == tick;
            let rest = (current && head.has_rest()).then(|| *board.rests[p].get());
            let w = match &board.windows {
                Some(ws) if current && head.window == 1 => Some(*ws[p].get()),
                _ => None,
            };
            // joined in place: the slot is only kept (counted) if the beacon is taken
            head.join_into(rest.as_ref(), &mut self.beacons[count]);
            if verdict(&self.beacons[count], j, tick, &mut self.rejected[0]) {
                self.received[0] += 1;
                count += 1;
            }
            if let Some(w) = w.filter(|w| verdict(w, j, tick, &mut self.rejected[1])) {
                self.received[1] += 1;
                self.windows.push(w);
            }
        }
        self.close_unheard(tick);
        Ok((&self.beacons[..count], &self.windows))
    }
}
