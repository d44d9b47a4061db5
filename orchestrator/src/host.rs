//! One robot's side of the tick protocol, the same in both transports: hear what the
//! radio of the previous tick reached, count the deliveries, step the controller.

use swarm_protocol::radio::{heard, Deliveries};
use swarm_protocol::{Beacon, BehaviouralWindow, Observation, Radio, RobotId};

use crate::controller::{Controller, Reply};

/// Hosts one robot's [`Controller`]: keeps its radio of `t - 1` (the messages it reads
/// at `t` were sent then, so that radio decides which reached it), the hearing buffers,
/// and the count of what the medium delivered to it.
#[derive(Clone, Debug)]
pub struct RobotHost<C> {
    robot: RobotId,
    controller: C,
    radio_prev: Radio,
    beacons_heard: Vec<Beacon>,
    delivered: Deliveries,
}

impl<C: Controller> RobotHost<C> {
    /// The host of robot `robot`'s `controller`, before tick 0 (it has heard nobody).
    pub fn new(robot: RobotId, controller: C) -> Self {
        Self {
            robot,
            controller,
            radio_prev: Radio::default(),
            beacons_heard: Vec::new(),
            delivered: Deliveries::default(),
        }
    }

    /// One tick: of `beacons` and `windows`, everything sent at `t - 1` in robot-id order
    /// (empty at tick 0), hands the controller what its radio of `t - 1` reached, with
    /// its observation `obs` of `t`, and returns its reply for `t`.
    pub fn tick(
        &mut self,
        obs: &Observation,
        beacons: &[Beacon],
        windows: &[&BehaviouralWindow],
    ) -> Reply<'_> {
        let bs = heard(&self.radio_prev, beacons, &mut self.beacons_heard);
        // references: a copy of those heard allocates only when some were not
        let mut windows_heard = Vec::new();
        let ws = heard(&self.radio_prev, windows, &mut windows_heard);
        self.delivered.count(self.robot, bs, ws);
        self.radio_prev = obs.radio;
        self.controller.step(obs, bs, ws)
    }
}

impl<C> RobotHost<C> {
    /// The robot it hosts.
    pub fn robot(&self) -> RobotId {
        self.robot
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, to change.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The controller, without its host.
    pub fn into_controller(self) -> C {
        self.controller
    }

    /// What the medium has delivered to this robot so far (its own messages excluded).
    pub fn delivered(&self) -> Deliveries {
        self.delivered
    }
}
