//! How a beacon lies on a peer board: a head of one cache line, read every tick, with
//! the beacon's fields and a filter of the robots it senses, and its links apart, read
//! only by the robots the filter may name.
//!
//! A receiver reads of another robot's beacon only its fields and its link to itself
//! ([`Beacon::addressed_to`]), and a robot senses a few others of N. Reading the links
//! of every board was the largest cost of reading N boards (measured at N = 200, global
//! exchange: `BoardReader::read` 36 % of the agents' CPU, most of it on the first load
//! of links another process had just written, docs/IPC.md). With the filter a reader
//! fetches one line of most boards. The head also says whether a window of its tick is
//! on the board, so a reader looks at the window slot only then.
//!
//! ```
//! use swarm_orchestrator::ipc::board_beacon::BeaconHead;
//! use swarm_protocol::{Beacon, SensedLink};
//! let mut b = Beacon::empty(7, 3);
//! b.links[0] = SensedLink { id: 9, _pad: 0, distance: 0.5 };
//! b.link_count = 1;
//! let head = BeaconHead::of(&b, true);
//! assert!(head.window == 1 && head.may_sense(9) && !head.may_sense(4));
//! assert_eq!(head.join(b.links()), b);
//! assert_eq!(head.addressed_to(9, Some(b.links[0])), b.addressed_to(9));
//! assert_eq!(size_of::<BeaconHead>() + 8, 64, "with its sequence number, one cache line");
//! ```

use iceoryx2::prelude::ZeroCopySend;
use swarm_protocol::message::SensedLink;
use swarm_protocol::{Beacon, RobotId, MAX_BEACON_LINKS};

/// Words of [`BeaconHead::sensed`]: what fills the head's cache line.
pub const SENSED_WORDS: usize = 3;

/// Bits of [`BeaconHead::sensed`]: a robot's bit is its id modulo this.
const SENSED_BITS: u32 = 64 * SENSED_WORDS as u32;

/// A beacon's links, as a board holds them (only the first `link_count` are written).
pub type Links = [SensedLink; MAX_BEACON_LINKS];

/// A beacon's fields and the filter of whom it senses, as a board holds them.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("swarm.BeaconHead.v2")]
pub struct BeaconHead {
    /// [`Beacon::tick`].
    pub tick: u64,
    /// [`Beacon::robot`].
    pub robot: u32,
    /// [`Beacon::networked`].
    pub networked: u32,
    /// [`Beacon::link_count`], which a malformed beacon has past the capacity.
    pub link_count: u32,
    /// [`Beacon::free_to_move`].
    pub free_to_move: u32,
    /// 1 if the sender's window of the same tick is on the board, else 0.
    pub window: u32,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
    /// Bit `id % 192` set for every robot `id` of the links: a robot whose bit is clear is
    /// not among them; one whose bit is set may be (another robot may share its bit).
    pub sensed: [u64; SENSED_WORDS],
}

impl BeaconHead {
    /// A head of no beacon: tick `tick` (a value never sent marks an empty slot).
    pub fn empty(tick: u64, robot: u32) -> Self {
        Self::of(&Beacon::empty(tick, robot), false)
    }

    /// The head of `b`, telling whether its window of the same tick is on the board.
    pub fn of(b: &Beacon, window: bool) -> Self {
        let mut sensed = [0; SENSED_WORDS];
        // not `links()`: a malformed count may exceed the capacity
        for l in b.links.iter().take(b.link_count as usize) {
            let bit = l.id % SENSED_BITS;
            sensed[(bit / 64) as usize] |= 1 << (bit % 64);
        }
        Self {
            tick: b.tick,
            robot: b.robot,
            networked: b.networked,
            link_count: b.link_count,
            free_to_move: b.free_to_move,
            window: window as u32,
            _pad: 0,
            sensed,
        }
    }

    /// False if its beacon surely has no link to `robot`.
    pub fn may_sense(&self, robot: RobotId) -> bool {
        let bit = robot % SENSED_BITS;
        self.sensed[(bit / 64) as usize] & (1 << (bit % 64)) != 0
    }

    /// The number of links a reader takes from the board: the count, if within the
    /// capacity (a larger one is refused whole).
    pub fn links_to_read(&self) -> usize {
        match self.link_count as usize {
            n if n <= MAX_BEACON_LINKS => n,
            _ => 0,
        }
    }

    /// The whole beacon again, with `links`, its first [`Self::links_to_read`] links.
    pub fn join(&self, links: &[SensedLink]) -> Beacon {
        let mut b = Beacon::empty(self.tick, self.robot);
        b.networked = self.networked;
        b.free_to_move = self.free_to_move;
        b.link_count = self.link_count;
        b.links[..links.len()].copy_from_slice(links);
        b
    }

    /// Its beacon as robot `me` reads it ([`Beacon::addressed_to`]), given `link`, the
    /// first of its links to `me` if it has one.
    pub fn addressed_to(&self, me: RobotId, link: Option<SensedLink>) -> Beacon {
        let mut b = Beacon::empty(self.tick, self.robot);
        self.address_into(me, link, &mut b);
        b
    }

    /// [`Self::addressed_to`] into `b`, a beacon addressed before (whose links past the
    /// first are all zero), in place: a reader of N boards keeps its beacons.
    pub fn address_into(&self, me: RobotId, link: Option<SensedLink>, b: &mut Beacon) {
        debug_assert!(link.is_none_or(|l| l.id == me));
        b.tick = self.tick;
        b.robot = self.robot;
        b.networked = self.networked;
        b.free_to_move = self.free_to_move;
        b.links[0] = link.unwrap_or_default();
        b.link_count = match self.link_count as usize {
            n if n > MAX_BEACON_LINKS => self.link_count,
            _ => link.is_some() as u32,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random beacons, some with links past the filter's bits and duplicate ids.
    fn beacons() -> impl Iterator<Item = Beacon> {
        let mut state = 7u64;
        let mut next = move |m: u64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % m
        };
        (0..500).map(move |i| {
            let mut b = Beacon::empty(i, next(1000) as u32);
            b.networked = next(2) as u32;
            b.free_to_move = next(2) as u32;
            b.link_count = next(MAX_BEACON_LINKS as u64 + 1) as u32;
            for l in &mut b.links[..b.link_count as usize] {
                *l = SensedLink { id: next(1000) as u32, _pad: 0, distance: next(400) as f64 / 100.0 };
            }
            b
        })
    }

    #[test]
    fn a_head_and_the_link_to_me_are_what_me_reads_of_the_beacon() {
        let mut reused = Beacon::empty(0, 0);
        for b in beacons() {
            let head = BeaconHead::of(&b, false);
            assert_eq!(head.join(&b.links[..head.links_to_read()]), b);
            for me in [0, 5, 191, 192, 999].into_iter().chain(b.links().iter().map(|l| l.id)) {
                let link = b.links().iter().find(|l| l.id == me).copied();
                assert!(link.is_none() || head.may_sense(me), "the filter never misses a link");
                head.address_into(me, link, &mut reused);
                assert_eq!(reused, b.addressed_to(me));
                assert_eq!(head.addressed_to(me, link), b.addressed_to(me));
            }
        }
    }

    #[test]
    fn a_count_past_the_capacity_is_kept_for_the_reader_to_refuse() {
        let mut b = Beacon::empty(1, 2);
        b.link_count = MAX_BEACON_LINKS as u32 + 1;
        let head = BeaconHead::of(&b, false);
        assert_eq!(head.links_to_read(), 0);
        assert_eq!(head.addressed_to(0, None), b.addressed_to(0));
        assert_eq!(head.addressed_to(0, None).link_count, MAX_BEACON_LINKS as u32 + 1);
    }
}
