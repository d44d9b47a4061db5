//! Agent-to-agents messages on peer boards: every robot writes its beacon (and its
//! behavioural window `W_j`) on a board of its own, a shared-memory segment whose one
//! writer is its agent ([`super::board_segment`]); every other agent reads the boards of
//! the robots its radio heard.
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

use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};
use swarm_protocol::{Beacon, BehaviouralWindow, Radio, RobotId};

use super::board_beacon::{BeaconHead, HEAD_LINKS};
use super::board_segment::Segment;
pub use super::board_segment::NEVER;
use super::error::IpcError;
use super::peer_kind::PeerMessage;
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

/// A board whose robot was not heard for this many ticks (10 s at 6 Hz) is closed, and
/// opened again (16 us, `cargo bench --bench board`) when it is: robots a radio met once
/// are not read again soon.
const UNHEARD_TICKS: u64 = 60;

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
        let board = Segment::open(&prefix_of(node), robot, windows, true)?;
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

    /// Writes the beacon of its tick `tick`: the rest of its links first, then its head.
    pub fn beacon(&mut self, tick: u64, b: &Beacon) {
        let p = (tick % 2) as usize;
        let (head, rest) = BeaconHead::split(b, self.last_window == Some(tick));
        if let Some(r) = rest {
            self.board.store_rest(p, &r);
        }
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
        Ok(Self(Opened::of(&prefix_of(node), robot, windows)?))
    }

    /// What the board holds for `tick`, as every reader of that tick finds it: the
    /// beacon and, if its head says so, the window; `None` if nothing of `tick` or later
    /// was written (its robot stopped) or a slot was being written. Unchecked: the
    /// readers judge it, as they would.
    pub fn read(&self, tick: u64) -> Option<(Beacon, Option<BehaviouralWindow>)> {
        let mut beacon = Beacon::empty(NEVER, 0);
        let window = match self.0.take(tick, &mut beacon).ok()?? {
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
struct Torn;

/// What an agent holds of another robot's board.
struct Opened {
    board: Segment,
    windows: bool,
}

impl Opened {
    fn of(prefix: &str, robot: RobotId, windows: bool) -> Result<Self, IpcError> {
        Ok(Self { board: Segment::open(prefix, robot, windows, false)?, windows })
    }

    /// Reads what the board holds for `tick` into `beacon` (the rest of its links only
    /// when its head is of `tick` and has more): `Some(true)` if its head is of `tick` and
    /// says a window is there too ([`Self::window`] reads it). `None` if nothing of `tick`
    /// or later was written (never, or its robot stopped writing).
    fn take(&self, tick: u64, beacon: &mut Beacon) -> Result<Option<bool>, Torn> {
        let p = (tick % 2) as usize;
        let head = self.board.heads()[p].load().ok_or(Torn)?;
        if head.tick == NEVER || head.tick < tick {
            return Ok(None);
        }
        let current = head.tick == tick;
        let (before, now) = head.join_head_into(beacon);
        // only the links the beacon has, straight from the board into it
        if current
            && head.has_rest()
            && !self.board.rests()[p].load_prefix_into(&mut beacon.links[HEAD_LINKS..now])
        {
            return Err(Torn);
        }
        BeaconHead::clear_past(beacon, before, now);
        Ok(Some(self.windows && current && head.window == 1))
    }

    /// Reads the window of `tick` into `window`, in place: a window is 9.6 kB, and a
    /// reader of N boards must not move it about.
    fn window(&self, tick: u64, window: &mut BehaviouralWindow) -> Result<(), Torn> {
        match self.board.windows()[(tick % 2) as usize].load_into(window) {
            true => Ok(()),
            false => Err(Torn),
        }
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
pub struct BoardReader {
    /// The run's prefix, under which the boards lie.
    prefix: String,
    me: RobotId,
    with_windows: bool,
    /// The boards open, each with the last tick its robot was heard.
    boards: Vec<Option<(Opened, u64)>>,
    /// Close the boards of robots unheard for [`UNHEARD_TICKS`] (`local` exchange).
    closes: bool,
    /// Its own messages of the last two ticks, by parity: a robot hears itself.
    own_beacons: [Option<Beacon>; 2],
    own_windows: [Option<BehaviouralWindow>; 2],
    /// The beacons and windows read, the first few of them this tick's (read in place,
    /// overwritten tick after tick: a window is 9.6 kB).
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

impl BoardReader {
    /// The reader of agent `me` of `n`; opens every other board now if `everyone`
    /// (`global` exchange), else as the radio first hears each robot.
    pub fn open(
        node: &Node<Svc>,
        me: RobotId,
        n: usize,
        windows: bool,
        everyone: bool,
    ) -> Result<Self, IpcError> {
        let mut r = Self {
            prefix: prefix_of(node),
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

    /// Opens robot `j`'s board if it is not open, and marks it heard at `tick`.
    fn board(&mut self, j: RobotId, tick: u64) -> Result<(), IpcError> {
        let slot = &mut self.boards[j as usize];
        match slot {
            Some((_, heard)) => *heard = tick,
            None => {
                *slot = Some((Opened::of(&self.prefix, j, self.with_windows)?, tick));
                self.opens += 1;
            }
        }
        Ok(())
    }

    /// Under `local` exchange, closes the boards of the robots not heard for
    /// [`UNHEARD_TICKS`]: each open board costs its agent a mapping and its page tables,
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
        let (mut count, mut windows) = (0, 0);
        let p = (tick % 2) as usize;
        // under local exchange only the robots heard, not every slot of the swarm
        self.heard.clear();
        match radio.everyone {
            0 => self.heard.extend(radio.members().filter(|&j| (j as usize) < self.boards.len())),
            _ => self.heard.extend(0..self.boards.len() as RobotId),
        }
        for at in 0..self.heard.len() {
            let j = self.heard[at];
            // the windows are read in place, into the first slot not yet taken
            if self.windows.len() == windows {
                self.windows.push(BehaviouralWindow::empty(NEVER, self.me));
            }
            if j == self.me {
                if let Some(b) = self.own_beacons[p].filter(|b| b.tick == tick) {
                    self.beacons[count] = b;
                    count += 1;
                }
                if let Some(w) = self.own_windows[p].filter(|w| w.tick == tick) {
                    self.windows[windows] = w;
                    windows += 1;
                }
                continue;
            }
            self.board(j, tick)?;
            let board = &self.boards[j as usize].as_ref().expect("opened just above").0;
            // joined in place: the slot is only kept (counted) if the beacon is taken
            let taken = board.take(tick, &mut self.beacons[count]).and_then(|w| match w {
                Some(true) => board.window(tick, &mut self.windows[windows]).map(|()| Some(true)),
                w => Ok(w),
            });
            let has_window = match taken {
                Ok(Some(w)) => w,
                Ok(None) => continue, // its robot stopped writing: nothing arrived
                Err(Torn) => {
                    self.rejected[0].wrong_tick += 1;
                    continue;
                }
            };
            if verdict(&self.beacons[count], j, tick, &mut self.rejected[0]) {
                self.received[0] += 1;
                count += 1;
            }
            if has_window && verdict(&self.windows[windows], j, tick, &mut self.rejected[1]) {
                self.received[1] += 1;
                windows += 1;
            }
        }
        self.close_unheard(tick);
        Ok((&self.beacons[..count], &self.windows[..windows]))
    }
}
