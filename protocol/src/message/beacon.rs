//! The beacon: what an agent tells every other agent each tick, who it is and whom it
//! senses, and what of it a receiver reads.

#[cfg(feature = "zero-copy")]
use iceoryx2::prelude::ZeroCopySend;

use super::{RobotId, MAX_BEACON_LINKS};

/// One robot sensed by the beacon's sender.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.SensedLink.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct SensedLink {
    /// The sensed robot.
    pub id: RobotId,
    /// Reserved, keeps the layout free of implicit padding.
    pub _pad: u32,
    /// Centre-to-centre distance, metres.
    pub distance: f64,
}

/// Agent to all agents, once per tick: who I am, whether I am networked, whom I sense.
///
/// LPF networking and the sensor feature `gamma` of the fault detector are computed from
/// these alone, never from the world's ground truth. Of another robot's beacon a
/// receiver reads its fields and its link to the receiver, nothing else
/// ([`Beacon::addressed_to`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "zero-copy", derive(ZeroCopySend), type_name("swarm.Beacon.v1"))]
#[cfg_attr(feature = "wire", derive(bincode::Encode, bincode::Decode))]
pub struct Beacon {
    /// The tick it was sent in.
    pub tick: u64,
    /// The sender.
    pub robot: RobotId,
    /// 1 if the sender is networked (LPF; always 1 under GPF), else 0.
    pub networked: u32,
    /// Number of valid entries in `links`.
    pub link_count: u32,
    /// 1 if the sender is free to move (not waiting, not immobile), else 0: the LPF rule
    /// of the fault detector counts these.
    pub free_to_move: u32,
    /// The robots the sender senses, nearest first.
    pub links: [SensedLink; MAX_BEACON_LINKS],
}

impl Beacon {
    /// A beacon with no links.
    pub fn empty(tick: u64, robot: RobotId) -> Self {
        Self {
            tick,
            robot,
            networked: 0,
            link_count: 0,
            free_to_move: 0,
            links: [SensedLink::default(); MAX_BEACON_LINKS],
        }
    }

    /// The valid links.
    pub fn links(&self) -> &[SensedLink] {
        &self.links[..self.link_count as usize]
    }

    /// The distance at which the sender senses `robot`, if it does.
    pub fn senses(&self, robot: RobotId) -> Option<f64> {
        self.links().iter().find(|l| l.id == robot).map(|l| l.distance)
    }

    /// What of this beacon robot `me` reads: every field, and of the links only the first
    /// to `me` (what [`Beacon::senses`] finds), as a fresh beacon so filled. A receiver
    /// finds in it all it finds in the whole beacon, and a reader of N beacons in shared
    /// memory fetches a cache line of each instead of a kilobyte. A count past the
    /// capacity is kept, so that the receiver still refuses the beacon as malformed.
    ///
    /// ```
    /// use swarm_protocol::{Beacon, SensedLink};
    /// let mut b = Beacon::empty(3, 1);
    /// b.links[0] = SensedLink { id: 4, _pad: 0, distance: 1.5 };
    /// b.links[1] = SensedLink { id: 2, _pad: 0, distance: 2.5 };
    /// b.link_count = 2;
    /// let to_2 = b.addressed_to(2);
    /// assert_eq!((to_2.link_count, to_2.senses(2), to_2.senses(4)), (1, Some(2.5), None));
    /// assert_eq!(b.addressed_to(9), Beacon::empty(3, 1));
    /// ```
    pub fn addressed_to(&self, me: RobotId) -> Beacon {
        let mut b = Beacon { links: [SensedLink::default(); MAX_BEACON_LINKS], link_count: 0, ..*self };
        if self.link_count as usize > MAX_BEACON_LINKS {
            b.link_count = self.link_count;
        } else if let Some(l) = self.links().iter().find(|l| l.id == me) {
            b.links[0] = *l;
            b.link_count = 1;
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beacon_senses_finds_links() {
        let mut b = Beacon::empty(3, 1);
        b.links[0] = SensedLink { id: 4, _pad: 0, distance: 1.5 };
        b.link_count = 1;
        assert_eq!(b.senses(4), Some(1.5));
        assert_eq!(b.senses(5), None);
    }
}
