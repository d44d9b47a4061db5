//! The agent state machine: observation and beacons in, command and beacon out.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use swarm_protocol::message::{obs_flags, SensedLink};
use swarm_protocol::scenario::{Algorithm, BaseNode};
use swarm_protocol::seed::stream_seed;
use swarm_protocol::{Beacon, Command, Observation, RobotId, Scenario, MAX_BEACON_LINKS};

use crate::foraging::{Decision, Forager, ForagingParams};
use crate::networking::network_status;

/// What an agent sends after one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentOutput {
    /// To the world.
    pub command: Command,
    /// To every other agent.
    pub beacon: Beacon,
}

/// One robot's controller (and, later, its fault detector).
#[derive(Clone, Debug)]
pub struct Agent {
    id: RobotId,
    algorithm: Algorithm,
    base_height: f64,
    base_node: BaseNode,
    link_range: f64,
    forager: Forager,
    rng: ChaCha8Rng,
}

impl Agent {
    /// The agent of robot `id` in a trial of `scenario` seeded `seed`.
    pub fn new(id: RobotId, scenario: &Scenario, seed: u64) -> Self {
        Self {
            id,
            algorithm: scenario.trial.algorithm,
            base_height: scenario.arena.base_height * scenario.arena.scale,
            base_node: scenario.foraging.lpf_base_node,
            link_range: scenario.foraging.lpf_link_range,
            forager: Forager::new(ForagingParams::from_scenario(scenario)),
            rng: ChaCha8Rng::seed_from_u64(stream_seed(seed, "agent", id as u64)),
        }
    }

    /// The robot this agent drives.
    pub fn id(&self) -> RobotId {
        self.id
    }

    /// One tick: `obs` is this robot's observation of tick `t`; `beacons` are the beacons
    /// the agents sent at `t - 1` (this agent's own, if present, is ignored).
    pub fn step(&mut self, obs: &Observation, beacons: &[Beacon]) -> AgentOutput {
        let in_base = obs.has(obs_flags::IN_BASE);
        let (networked, can_act) = match self.algorithm {
            Algorithm::Gpf => (true, true),
            Algorithm::Lpf => {
                let status = network_status(self.id, in_base, beacons);
                // The base counts as a networked node (a localised robot knows its pose
                // and so its distance to the base).
                let base = match (in_base, self.base_node) {
                    (true, _) => 0.0,
                    (false, BaseNode::Inside) => f64::INFINITY,
                    (false, BaseNode::Strip) => (obs.pose[1] - self.base_height).max(0.0),
                };
                let closest = status.closest_robot_node.min(base);
                (status.networked, status.networked && closest <= self.link_range)
            }
        };
        let Decision { v, omega, action, mode } = self.forager.decide(obs, can_act, &mut self.rng);
        let command = Command {
            tick: obs.tick,
            robot: self.id,
            action: action as u32,
            v,
            omega,
            mode: mode as u32,
            networked: networked as u32,
        };
        let mut beacon = Beacon::empty(obs.tick, self.id);
        beacon.networked = networked as u32;
        for (slot, r) in beacon.links.iter_mut().zip(obs.robots().iter().take(MAX_BEACON_LINKS)) {
            *slot = SensedLink { id: r.id, _pad: 0, distance: r.distance };
        }
        beacon.link_count = obs.robot_count.min(MAX_BEACON_LINKS as u32);
        AgentOutput { command, beacon }
    }
}
