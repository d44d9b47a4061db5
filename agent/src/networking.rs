//! LPF localisation through the swarm's ad-hoc network, from beacons alone.
//!
//! A robot inside the base is networked, and the base counts as a networked node. Any
//! other robot R is networked if some networked robot P senses R (within P's own range,
//! with line of sight), which R learns from P's beacon of the previous tick: the network
//! grows by one hop per tick, exactly as a real broadcast would.

use swarm_protocol::{Beacon, RobotId};

/// What a robot knows of its place in the network this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetworkStatus {
    /// Localised through the network (or inside the base).
    pub networked: bool,
    /// Distance to the closest networked node that localises it (another robot, from that
    /// robot's beacon), m; `f64::INFINITY` if none.
    pub closest_robot_node: f64,
}

/// Computes robot `me`'s status from its in-base flag and the others' beacons of `t - 1`.
///
/// ```
/// use swarm_agent::networking::network_status;
/// use swarm_protocol::{Beacon, SensedLink};
/// let mut p = Beacon::empty(0, 1);
/// p.networked = 1;
/// p.links[0] = SensedLink { id: 2, _pad: 0, distance: 2.5 };
/// p.link_count = 1;
/// let s = network_status(2, false, &[p]);
/// assert!(s.networked && s.closest_robot_node == 2.5);
/// assert!(!network_status(3, false, &[p]).networked);
/// ```
pub fn network_status(me: RobotId, in_base: bool, beacons: &[Beacon]) -> NetworkStatus {
    let closest = beacons
        .iter()
        .filter(|b| b.robot != me && b.networked != 0)
        .filter_map(|b| b.senses(me))
        .fold(f64::INFINITY, f64::min);
    NetworkStatus { networked: in_base || closest.is_finite(), closest_robot_node: closest }
}
