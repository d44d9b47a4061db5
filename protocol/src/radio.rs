//! Who hears whom: the window-exchange policy (`communication.exchange`) as the medium
//! between the agents.
//!
//! The world knows where every robot is, so it marks in each [`Observation`] the robots
//! whose beacons and behavioural windows `W_j` of the previous tick reach this one
//! ([`Observation::radio`]): all of them under `global` (the paper), those within `R_c`
//! under `local`. Both transports hand an agent only what it hears, through [`heard`], so
//! the in-process and the multi-process runs stay equal bit for bit.

use crate::{Beacon, BehaviouralWindow, Observation, RobotId};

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

/// The messages of `all` whose senders the robot of `obs` hears, in their order: `all`
/// itself if it hears every one, else a copy of those in `scratch`.
///
/// ```
/// use swarm_protocol::{radio::heard, Beacon, Observation};
/// let all = [Beacon::empty(0, 0), Beacon::empty(0, 1), Beacon::empty(0, 2)];
/// let mut obs = Observation::empty(1, 0);
/// obs.set_heard(0);
/// obs.set_heard(2);
/// let mut scratch = Vec::new();
/// let ids: Vec<u32> = heard(&obs, &all, &mut scratch).iter().map(|b| b.robot).collect();
/// assert_eq!(ids, [0, 2]);
/// ```
pub fn heard<'a, M: Broadcast>(obs: &Observation, all: &'a [M], scratch: &'a mut Vec<M>) -> &'a [M] {
    if all.iter().all(|m| obs.hears(m.sender())) {
        return all;
    }
    scratch.clear();
    scratch.extend(all.iter().filter(|m| obs.hears(m.sender())).copied());
    scratch
}

/// Number of the messages of `all` from other robots that the robot of `obs` hears: what
/// the medium delivers to it (its own is not a delivery).
pub fn delivered<M: Broadcast>(obs: &Observation, all: &[M]) -> u64 {
    all.iter().filter(|m| m.sender() != obs.robot && obs.hears(m.sender())).count() as u64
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
    /// Counts what the robot of `obs` is handed of `beacons` and `windows`.
    pub fn count(&mut self, obs: &Observation, beacons: &[Beacon], windows: &[BehaviouralWindow]) {
        self.beacons += delivered(obs, beacons);
        self.windows += delivered(obs, windows);
    }

    /// Adds `o` to `self`.
    pub fn add(&mut self, o: &Self) {
        self.beacons += o.beacons;
        self.windows += o.windows;
    }
}
