//! Who hears whom: the window-exchange policy (`communication.exchange`) as the medium
//! between the agents.
//!
//! The world knows where every robot is, so it marks in each
//! [`Observation`](crate::Observation) of tick `t` whom the robot's radio reaches at `t`
//! ([`Observation::radio`](crate::Observation::radio), a [`Radio`]): every robot under
//! `global` (the paper), those within `R_c` under `local`. A beacon or window
//! sent at `t` reaches the robots within range *when it is sent*, as a broadcast does;
//! the receiver reads it at `t + 1` and filters it with the radio of its own observation
//! of `t` (the relation is symmetric). Both transports hand an agent only what reached
//! it, through [`heard`], so the in-process and the multi-process runs stay equal bit
//! for bit.

use crate::{Beacon, BehaviouralWindow, Radio, RobotId};

/// A message an agent broadcasts to the others.
pub trait Broadcast: Copy {
    /// Its sender.
    fn sender(&self) -> RobotId;
}

impl Broadcast for Beacon {
    fn sender(&self) -> RobotId {
        self.robot
    }
}

impl Broadcast for BehaviouralWindow {
    fn sender(&self) -> RobotId {
        self.robot
    }
}

/// A message lent, not copied: windows are handed to agents as references.
impl<M: Broadcast> Broadcast for &M {
    fn sender(&self) -> RobotId {
        (**self).sender()
    }
}

/// The messages of `sent` (all of one tick) that reached a robot whose radio at that
/// tick was `radio`, in their order: `sent` itself if every one did, else a copy of those
/// in `scratch`.
///
/// ```
/// use swarm_protocol::{radio::heard, Beacon, Radio};
/// let sent = [Beacon::empty(0, 0), Beacon::empty(0, 1), Beacon::empty(0, 2)];
/// let mut radio = Radio::default();
/// radio.insert(0);
/// radio.insert(2);
/// let mut scratch = Vec::new();
/// let ids: Vec<u32> = heard(&radio, &sent, &mut scratch).iter().map(|b| b.robot).collect();
/// assert_eq!(ids, [0, 2]);
/// ```
pub fn heard<'a, M: Broadcast>(radio: &Radio, sent: &'a [M], scratch: &'a mut Vec<M>) -> &'a [M] {
    if radio.everyone != 0 || sent.iter().all(|m| radio.hears(m.sender())) {
        return sent;
    }
    scratch.clear();
    scratch.extend(sent.iter().filter(|m| radio.hears(m.sender())).copied());
    scratch
}

impl Radio {
    /// The robots in the set by its bits, in ascending order.
    ///
    /// ```
    /// use swarm_protocol::Radio;
    /// let mut radio = Radio::default();
    /// for j in [700, 3, 64] {
    ///     radio.insert(j);
    /// }
    /// assert_eq!(radio.members().collect::<Vec<_>>(), [3, 64, 700]);
    /// ```
    pub fn members(&self) -> impl Iterator<Item = RobotId> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let b = rest.trailing_zeros();
                    rest &= rest - 1;
                    (64 * w) as RobotId + b
                })
            })
        })
    }
}

/// Number of the messages of `heard` (what [`heard`] handed `me`, in robot-id order)
/// that came from other robots: what the medium delivered to it (its own is not a
/// delivery).
pub fn delivered<M: Broadcast>(me: RobotId, heard: &[M]) -> u64 {
    // Where everyone was heard, its own sits at its index: no search through the swarm.
    let at_index = heard.get(me as usize).is_some_and(|m| m.sender() == me);
    let own = at_index || heard.binary_search_by_key(&me, |m| m.sender()).is_ok();
    (heard.len() - own as usize) as u64
}

/// Broadcasts the medium delivered to receivers over a run (a receiver's own message is
/// not a delivery): the same in both transports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Deliveries {
    /// Beacons handed to agents.
    pub beacons: u64,
    /// Behavioural windows handed to agents.
    pub windows: u64,
}

impl Deliveries {
    /// Counts what `me` was handed ([`heard`]) of the beacons and windows of one tick.
    pub fn count(&mut self, me: RobotId, beacons: &[Beacon], windows: &[&BehaviouralWindow]) {
        self.beacons += delivered(me, beacons);
        self.windows += delivered(me, windows);
    }

    /// Adds `o` to `self`.
    pub fn add(&mut self, o: &Self) {
        self.beacons += o.beacons;
        self.windows += o.windows;
    }
}
