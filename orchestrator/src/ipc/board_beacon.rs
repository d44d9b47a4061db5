//! How a beacon lies on a peer board: a head with the first [`HEAD_LINKS`] links, read
//! every tick, and the rest of its links, read only when it has more.
//!
//! A [`Beacon`] has room for [`MAX_BEACON_LINKS`] links (1,048 bytes), but a robot senses
//! a few others at the paper's density: copying whole beacons was the largest cost of
//! reading N boards (measured at N = 200, global exchange: `memmove` 15 % of the agents'
//! CPU). The head also says whether a window of its tick is on the board, so a reader
//! looks at the window slot only then.
//!
//! ```
//! use swarm_orchestrator::ipc::board_beacon::{BeaconHead, HEAD_LINKS};
//! use swarm_protocol::{message::SensedLink, Beacon};
//! let mut b = Beacon::empty(7, 3);
//! b.link_count = 2;
//! b.links[1] = SensedLink { id: 9, _pad: 0, distance: 0.5 };
//! let (head, rest) = BeaconHead::split(&b, true);
//! assert!(rest.is_none() && head.window == 1 && HEAD_LINKS < b.links.len());
//! assert_eq!(head.join(None), b);
//! let mut long = Beacon::empty(8, 3);
//! long.link_count = 12;
//! long.links[11].distance = 2.0;
//! let (h, r) = BeaconHead::split(&long, false);
//! let mut reused = long;
//! head.join_into(None, &mut reused);
//! assert_eq!(reused, b, "the links of the beacon there before are gone");
//! h.join_into(r.as_ref(), &mut reused);
//! assert_eq!(reused, long);
//! ```

use iceoryx2::prelude::ZeroCopySend;
use swarm_protocol::message::SensedLink;
use swarm_protocol::{Beacon, MAX_BEACON_LINKS};

/// Links carried in the head.
pub const HEAD_LINKS: usize = 8;

/// The links past the head's.
pub type RestLinks = [SensedLink; MAX_BEACON_LINKS - HEAD_LINKS];

/// A beacon's fields and its first links, as a board holds them.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("swarm.BeaconHead.v1")]
pub struct BeaconHead {
    /// [`Beacon::tick`].
    pub tick: u64,
    /// [`Beacon::robot`].
    pub robot: u32,
    /// [`Beacon::networked`].
    pub networked: u32,
    /// [`Beacon::link_count`], which may exceed [`HEAD_LINKS`].
    pub link_count: u32,
    /// [`Beacon::free_to_move`].
    pub free_to_move: u32,
    /// 1 if the sender's window of the same tick is on the board, else 0.
    pub window: u32,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
    /// The first links.
    pub links: [SensedLink; HEAD_LINKS],
}

impl BeaconHead {
    /// A head of no beacon: tick `tick` (a value never sent marks an empty slot).
    pub fn empty(tick: u64, robot: u32) -> Self {
        Self::split(&Beacon::empty(tick, robot), false).0
    }

    /// The head of `b`, and its other links if it has more than the head holds.
    pub fn split(b: &Beacon, window: bool) -> (Self, Option<RestLinks>) {
        let mut links = [SensedLink::default(); HEAD_LINKS];
        links.copy_from_slice(&b.links[..HEAD_LINKS]);
        let head = Self {
            tick: b.tick,
            robot: b.robot,
            networked: b.networked,
            link_count: b.link_count,
            free_to_move: b.free_to_move,
            window: window as u32,
            _pad: 0,
            links,
        };
        let rest = (b.link_count as usize > HEAD_LINKS).then(|| {
            let mut r = [SensedLink::default(); MAX_BEACON_LINKS - HEAD_LINKS];
            r.copy_from_slice(&b.links[HEAD_LINKS..]);
            r
        });
        (head, rest)
    }

    /// True if its beacon has links past the head's.
    pub fn has_rest(&self) -> bool {
        self.link_count as usize > HEAD_LINKS
    }

    /// The beacon again, with `rest` when it has more links than the head (a count past
    /// the capacity is kept, so the receiver refuses it as malformed).
    pub fn join(&self, rest: Option<&RestLinks>) -> Beacon {
        let mut b = Beacon::empty(self.tick, self.robot);
        self.join_into(rest, &mut b);
        b
    }

    /// [`Self::join`] into `b`, a beacon joined before (or empty): what the head carries,
    /// and the links past it only when either has any, so a reader of N boards copies a
    /// few hundred bytes per beacon instead of a kilobyte.
    pub fn join_into(&self, rest: Option<&RestLinks>, b: &mut Beacon) {
        let (before, now) = self.join_head_into(b);
        if let Some(r) = rest {
            b.links[HEAD_LINKS..now.max(HEAD_LINKS)].copy_from_slice(&r[..now.saturating_sub(HEAD_LINKS)]);
        }
        Self::clear_past(b, before, now);
    }

    /// The head's part of [`Self::join_into`]: its fields and links into `b`. Returns
    /// how many links `b` held before and holds now (capped at the capacity); the
    /// caller copies the links past the head's into `b.links[HEAD_LINKS..now]`, then
    /// calls [`Self::clear_past`].
    pub fn join_head_into(&self, b: &mut Beacon) -> (usize, usize) {
        let before = (b.link_count as usize).min(MAX_BEACON_LINKS);
        b.tick = self.tick;
        b.robot = self.robot;
        b.networked = self.networked;
        b.link_count = self.link_count;
        b.free_to_move = self.free_to_move;
        b.links[..HEAD_LINKS].copy_from_slice(&self.links);
        (before, (self.link_count as usize).min(MAX_BEACON_LINKS))
    }

    /// Clears the links of `b` past `now` that it held before (`before`): the bytes of a
    /// fresh beacon so filled, whose unused links are zero.
    pub fn clear_past(b: &mut Beacon, before: usize, now: usize) {
        if before > now.max(HEAD_LINKS) {
            b.links[now.max(HEAD_LINKS)..before].fill(SensedLink::default());
        }
    }
}
