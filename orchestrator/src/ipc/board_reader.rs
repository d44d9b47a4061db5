//! An agent's reading end of the other robots' peer boards ([`super::board`]): which
//! boards it keeps open, what it takes of each (the beacon addressed to it, the window
//! lent in place), how it judges what it reads, and the check that no lent window was
//! written over before the agent's command.

use std::ptr::NonNull;

use iceoryx2::prelude::*;
use swarm_protocol::{Beacon, BehaviouralWindow, Radio, RobotId};

use super::board::{Opened, PeerRejections, Torn, NEVER};
use super::error::IpcError;
use super::peer_kind::PeerMessage;
use super::services::{prefix_of, Svc};

/// A board whose robot was not heard for this many ticks (10 s at 6 Hz) is closed, and
/// opened again (16 us, `cargo bench --bench board`) when it is: robots a radio met once
/// are not read again soon.
const UNHEARD_TICKS: u64 = 60;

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
    /// The beacons read, the first few of them this tick's (read in place, overwritten
    /// tick after tick).
    beacons: Vec<Beacon>,
    /// The windows of the last read, lent in place: on the boards (and its own), which
    /// the reader keeps open while they are lent.
    windows: Vec<NonNull<BehaviouralWindow>>,
    /// Of them, those on the boards: the robot and the sequence number each was lent under.
    lent: Vec<(RobotId, u64)>,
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
        Self::at(&prefix_of(node), me, n, windows, everyone)
    }

    /// [`Self::open`] in the run of `prefix`.
    fn at(prefix: &str, me: RobotId, n: usize, windows: bool, everyone: bool) -> Result<Self, IpcError> {
        let mut r = Self {
            prefix: prefix.to_string(),
            me,
            with_windows: windows,
            boards: (0..n).map(|_| None).collect(),
            closes: !everyone,
            own_beacons: [None; 2],
            own_windows: [None; 2],
            beacons: vec![Beacon::empty(NEVER, me); n],
            windows: Vec::with_capacity(n),
            lent: Vec::with_capacity(n),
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
        self.own_beacons[p] = Some(beacon.addressed_to(self.me));
        self.own_windows[p] = window;
    }

    /// The beacons and windows of `tick` from the robots `radio` heard (its radio of
    /// `tick`), in robot-id order, each checked as it is read; the beacons as this robot
    /// reads them ([`Beacon::addressed_to`]), which is all its controller reads of them,
    /// and the windows lent in place. Before anything of the next tick is sent,
    /// [`Self::confirm_windows`] checks that no window was written over while lent.
    pub fn read(&mut self, tick: u64, radio: &Radio) -> Result<(&[Beacon], &[&BehaviouralWindow]), IpcError> {
        let mut count = 0;
        let p = (tick % 2) as usize;
        self.windows.clear();
        self.lent.clear();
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
                if let Some(w) = self.own_windows[p].as_ref().filter(|w| w.tick == tick) {
                    self.windows.push(NonNull::from(w));
                }
                continue;
            }
            self.board(j, tick)?;
            let board = &self.boards[j as usize].as_ref().expect("opened just above").0;
            // joined in place: the slot is only kept (counted) if the beacon is taken
            let taken = board.take_addressed(tick, self.me, &mut self.beacons[count]).and_then(|w| match w {
                Some(true) => board.lend_window(tick).map(|w| Some(Some(w))),
                Some(false) => Ok(Some(None)),
                None => Ok(None),
            });
            let window = match taken {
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
            if let Some((w, seq)) = window.filter(|(w, _)| verdict(*w, j, tick, &mut self.rejected[1])) {
                self.received[1] += 1;
                self.windows.push(NonNull::from(w));
                self.lent.push((j, seq));
            }
        }
        self.close_unheard(tick);
        // SAFETY: `NonNull<T>` is laid out as `&T`; each points to a window on a board
        // this reader keeps open while `self` is borrowed (a board is closed only unheard
        // for ticks, and these were heard now), or to its own, which `self` holds.
        let windows = unsafe { std::slice::from_raw_parts(self.windows.as_ptr().cast(), self.windows.len()) };
        Ok((&self.beacons[..count], windows))
    }

    /// Checks that no window of `tick` lent by the last [`Self::read`] was written over
    /// while lent: under lockstep its writer writes that slot again only after this agent
    /// has sent its command of the next tick. A writer that did not wait may have torn
    /// what the controller read, and the run fails naming it.
    pub fn confirm_windows(&self, tick: u64) -> Result<(), IpcError> {
        match self.lent.iter().find(|&&(j, seq)| {
            !self.boards[j as usize].as_ref().is_some_and(|(b, _)| b.window_unchanged(tick, seq))
        }) {
            None => Ok(()),
            Some((j, _)) => Err(IpcError::messaging(
                "reading the behavioural windows",
                format!(
                    "robot {j}'s window of tick {tick} was written over while robot {} read it: \
                     robot {j}'s agent did not keep the lockstep",
                    self.me
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ipc::board::{Board, BoardTap, BoardWriter};
    use crate::ipc::board_segment::Segment;
    use swarm_protocol::{SensedLink, MAX_BEACON_LINKS};

    /// Beacons of `n` robots for `tick`, with links to random robots (duplicates, and
    /// robots past the filter's bits, among them).
    fn beacons(n: u32, tick: u64, seed: &mut u64) -> Vec<Beacon> {
        let mut next = |m: u64| {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (*seed >> 33) % m
        };
        (0..n)
            .map(|j| {
                let mut b = Beacon::empty(tick, j);
                b.networked = next(2) as u32;
                b.free_to_move = next(2) as u32;
                b.link_count = next(MAX_BEACON_LINKS as u64 + 1) as u32;
                for l in &mut b.links[..b.link_count as usize] {
                    *l = SensedLink {
                        id: next(2 * n as u64) as u32,
                        _pad: 0,
                        distance: next(400) as f64 / 100.0,
                    };
                }
                b
            })
            .collect()
    }

    #[test]
    fn a_reader_finds_each_beacon_addressed_to_it_and_a_gateway_finds_it_whole() {
        let (prefix, n) = (format!("sw_unit{}readers_", std::process::id()), 300u32);
        let _boards: Vec<Board> = (0..n).map(|r| Segment::create(&prefix, r, true).unwrap()).collect();
        let mut writers: Vec<BoardWriter> =
            (0..n).map(|r| BoardWriter::at(&prefix, r, true).unwrap()).collect();
        let me = 200;
        let mut reader = BoardReader::at(&prefix, me, n as usize, true, true).unwrap();
        let tap = BoardTap::at(&prefix, 7, true).unwrap();
        let (mut seed, everyone) = (5, Radio { everyone: 1, ..Radio::default() });
        for tick in 0..6 {
            let sent = beacons(n, tick, &mut seed);
            // every third robot publishes its window on odd ticks
            let window = |j: u32| {
                let mut w = BehaviouralWindow::empty(tick, j);
                w.len = 2;
                w.sensor[1] = f64::from(j) / 1000.0;
                (tick % 2 == 1 && j.is_multiple_of(3)).then_some(w)
            };
            for (j, (w, b)) in writers.iter_mut().zip(&sent).enumerate() {
                if let Some(window) = window(j as u32) {
                    w.window(tick, window);
                }
                w.beacon(tick, b);
            }
            reader.hold_own(tick, &sent[me as usize], window(me));
            let (read, windows) = reader.read(tick, &everyone).unwrap();
            let want: Vec<Beacon> = sent.iter().map(|b| b.addressed_to(me)).collect();
            assert_eq!(read, &want[..], "tick {tick}");
            assert!(read.iter().filter(|b| b.link_count == 1).count() > 5, "tick {tick}: some sense me");
            let want: Vec<BehaviouralWindow> = (0..n).filter_map(window).collect();
            assert_eq!(windows.iter().map(|w| **w).collect::<Vec<_>>(), want, "tick {tick}");
            assert_eq!(tap.read(tick), Some((sent[7], None)), "tick {tick}");
            reader.confirm_windows(tick).unwrap();
        }
        assert_eq!(reader.rejected, [PeerRejections::default(); 2]);
        assert_eq!((reader.received[0], reader.received[1]), (6 * u64::from(n - 1), 3 * 100));
        // a writer that writes a lent window over before the reader is done is caught
        let tick = 7;
        writers[3].window(tick, BehaviouralWindow::empty(tick, 3));
        writers[3].beacon(tick, &Beacon::empty(tick, 3));
        assert_eq!(reader.read(tick, &everyone).unwrap().1.len(), 1);
        writers[3].window(tick + 2, BehaviouralWindow::empty(tick + 2, 3));
        let e = reader.confirm_windows(tick).unwrap_err().to_string();
        assert!(e.contains("robot 3's window of tick 7 was written over"), "{e}");
    }
}
