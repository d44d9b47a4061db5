//! The agent state machine: observation, beacons and windows in; command, beacon and
//! (every update period) window out.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use swarm_protocol::message::{obs_flags, SensedLink};
use swarm_protocol::scenario::{Algorithm, Base, BaseNode, DetectorKind};
use swarm_protocol::seed::stream_seed;
use swarm_protocol::{
    Beacon, BehaviouralWindow, Command, ControllerMode, Observation, RobotId, Scenario, MAX_BEACON_LINKS,
};

use crate::detector::aapd::{motor_repertoire_active, Aapd};
use crate::detector::learned::LearnedY;
use crate::foraging::{Decision, Forager, ForagingParams};
use crate::networking::network_status;

/// What an agent sends after one tick, beside its beacon ([`Agent::beacon`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentOutput {
    /// To the world.
    pub command: Command,
    /// True if [`Agent::window`] must be sent to every other agent this tick.
    pub publishes_window: bool,
}

/// One robot's controller and fault detector.
#[derive(Clone, Debug)]
pub struct Agent {
    id: RobotId,
    algorithm: Algorithm,
    base: Base,
    base_node: BaseNode,
    link_range: f64,
    min_free: u32,
    params: ForagingParams,
    forager: Forager,
    /// Boxed: ten kilobytes that an agent without a detector would carry inline, and
    /// that would spread the swarm's agents over three pages each.
    detector: Option<Box<Aapd>>,
    rng: ChaCha8Rng,
    /// Rewritten in place every tick: a fresh one would zero 1 kB only to be copied out.
    beacon: Beacon,
}

impl Agent {
    /// The agent of robot `id` in a trial of `scenario` seeded `seed`.
    ///
    /// # Panics
    /// If the AAPD detector is on and `detector.learned_y` cannot be loaded (callers
    /// check it first with [`LearnedY::resolve`]).
    pub fn new(id: RobotId, scenario: &Scenario, seed: u64) -> Self {
        let detector = (scenario.detector.kind == DetectorKind::Aapd).then(|| {
            let learned = LearnedY::resolve(&scenario.detector.learned_y).expect("learned repertoires load");
            Box::new(Aapd::new(id, scenario, learned))
        });
        let params = ForagingParams::from_scenario(scenario);
        Self {
            id,
            algorithm: scenario.trial.algorithm,
            base: Base::of(&scenario.arena),
            base_node: scenario.foraging.lpf_base_node,
            link_range: scenario.foraging.lpf_link_range,
            min_free: scenario.detector.lpf_min_free_robots,
            params,
            forager: Forager::new(params),
            detector,
            rng: ChaCha8Rng::seed_from_u64(stream_seed(seed, "agent", id as u64)),
            beacon: Beacon::empty(0, id),
        }
    }

    /// The robot this agent drives.
    pub fn id(&self) -> RobotId {
        self.id
    }

    /// The behavioural window this agent last published (`W_0`), if it runs AAPD.
    pub fn window(&self) -> Option<&BehaviouralWindow> {
        self.detector.as_deref().map(Aapd::window)
    }

    /// The beacon of the last tick stepped, to be sent to every other agent (before the
    /// first step, an empty one of tick 0).
    pub fn beacon(&self) -> &Beacon {
        &self.beacon
    }

    /// The AAPD detector, if on.
    pub fn detector(&self) -> Option<&Aapd> {
        self.detector.as_deref()
    }

    /// One tick: `obs` is this robot's observation of tick `t`; `beacons` and `windows`
    /// are what the agents sent at `t - 1` (this agent's own, if present, is ignored).
    pub fn step(
        &mut self,
        obs: &Observation,
        beacons: &[Beacon],
        windows: &[&BehaviouralWindow],
    ) -> AgentOutput {
        if obs.has(obs_flags::RESET) {
            // A repaired robot or a replacement: nothing it knew applies any more.
            self.forager = Forager::new(self.params);
            if let Some(d) = self.detector.as_mut() {
                d.reset();
            }
        }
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
                    (false, BaseNode::Strip) => self.base.distance(obs.pose[0], obs.pose[1]),
                };
                let closest = status.closest_robot_node.min(base);
                (status.networked, status.networked && closest <= self.link_range)
            }
        };
        let Decision { v, omega, action, mode } = self.forager.decide(obs, can_act, &mut self.rng);
        let free_to_move = mode != ControllerMode::Wait && mode != ControllerMode::Stopped;
        write_beacon(&mut self.beacon, obs, networked, free_to_move);
        let (detection, publishes_window) = match self.detector.as_mut() {
            Some(d) => {
                let active =
                    motor_repertoire_active(self.algorithm, free_to_move, beacons, self.id, self.min_free);
                let out = d.step(obs, beacons, windows, active);
                (out.detection, out.publish_window)
            }
            None => (0, false),
        };
        let command = Command {
            tick: obs.tick,
            robot: self.id,
            action: action as u32,
            v,
            omega,
            mode: mode as u32,
            networked: networked as u32,
            detection,
            _pad: 0,
        };
        AgentOutput { command, publishes_window }
    }
}

/// Rewrites `beacon` (sent by `obs.robot`) for tick `obs.tick` with the robots `obs`
/// senses: the same bytes as a fresh [`Beacon::empty`] so filled, as only the links past
/// the new count that the last tick used are cleared (the rest are zero already).
fn write_beacon(beacon: &mut Beacon, obs: &Observation, networked: bool, free_to_move: bool) {
    let sensed = obs.robots();
    let sensed = &sensed[..sensed.len().min(MAX_BEACON_LINKS)];
    for (slot, r) in beacon.links.iter_mut().zip(sensed) {
        *slot = SensedLink { id: r.id, _pad: 0, distance: r.distance };
    }
    let used = beacon.link_count as usize;
    if used > sensed.len() {
        beacon.links[sensed.len()..used].fill(SensedLink::default());
    }
    beacon.tick = obs.tick;
    beacon.networked = networked as u32;
    beacon.link_count = sensed.len() as u32;
    beacon.free_to_move = free_to_move as u32;
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::message::RobotReading;

    /// The beacon as a fresh one filled from `obs`.
    fn fresh(obs: &Observation, networked: bool, free_to_move: bool) -> Beacon {
        let mut b = Beacon::empty(obs.tick, obs.robot);
        b.networked = networked as u32;
        b.free_to_move = free_to_move as u32;
        for (slot, r) in b.links.iter_mut().zip(obs.robots()) {
            *slot = SensedLink { id: r.id, _pad: 0, distance: r.distance };
        }
        b.link_count = obs.robot_count;
        b
    }

    fn bits(b: &Beacon) -> Vec<(u32, u32, u64)> {
        b.links.iter().map(|l| (l.id, l._pad, l.distance.to_bits())).collect()
    }

    #[test]
    fn a_beacon_rewritten_in_place_is_a_fresh_one() {
        let mut beacon = Beacon::empty(0, 3);
        for (tick, sensed) in [5, 2, 0, 64, 7, 7, 1].into_iter().enumerate() {
            let mut obs = Observation::empty(tick as u64, 3);
            obs.robot_count = sensed;
            for (k, r) in obs.robots.iter_mut().take(sensed as usize).enumerate() {
                let distance = 0.1 * (k + tick) as f64 + 0.05;
                *r = RobotReading { id: (k + 10 * tick) as u32, distance, ..RobotReading::default() };
            }
            let (networked, free) = (tick % 2 == 0, tick % 3 == 0);
            write_beacon(&mut beacon, &obs, networked, free);
            let want = fresh(&obs, networked, free);
            assert_eq!(beacon, want, "tick {tick}");
            assert_eq!(bits(&beacon), bits(&want), "tick {tick}: the links past the count are zero");
        }
    }

    /// The ipc transport hands an agent each beacon addressed to it
    /// ([`Beacon::addressed_to`]), the in-process one whole: both must drive it alike.
    #[test]
    fn an_agent_reads_of_a_beacon_only_what_is_addressed_to_it() {
        let me = 2;
        for algorithm in [Algorithm::Gpf, Algorithm::Lpf] {
            let mut scenario = Scenario::default();
            scenario.trial.algorithm = algorithm;
            scenario.detector.kind = DetectorKind::Aapd;
            let (mut whole, mut addressed) = (Agent::new(me, &scenario, 9), Agent::new(me, &scenario, 9));
            let mut state = 3u64;
            let mut next = move |m: u64| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 33) % m
            };
            let (mut sensed_me, mut windows) = (0, 0);
            for tick in 0..700 {
                let mut obs = Observation::empty(tick, me);
                obs.robot_count = next(4) as u32;
                for (k, r) in obs.robots.iter_mut().take(obs.robot_count as usize).enumerate() {
                    *r = RobotReading { id: 3 + k as u32, distance: 0.5 + next(300) as f64 / 100.0, ..*r };
                }
                let beacons: Vec<Beacon> = (0..8)
                    .map(|j| {
                        let mut b = Beacon::empty(tick.saturating_sub(1), j);
                        b.networked = next(2) as u32;
                        b.free_to_move = next(2) as u32;
                        b.link_count = next(6) as u32;
                        for l in &mut b.links[..b.link_count as usize] {
                            *l = SensedLink {
                                id: next(5) as u32,
                                _pad: 0,
                                distance: next(400) as f64 / 100.0,
                            };
                        }
                        sensed_me += b.senses(me).is_some() as u32;
                        b
                    })
                    .collect();
                let to_me: Vec<Beacon> = beacons.iter().map(|b| b.addressed_to(me)).collect();
                let (a, b) = (whole.step(&obs, &beacons, &[]), addressed.step(&obs, &to_me, &[]));
                assert_eq!(a, b, "{algorithm:?}, tick {tick}");
                assert_eq!(whole.beacon(), addressed.beacon());
                assert_eq!(whole.window(), addressed.window());
                windows += a.publishes_window as u32;
            }
            assert!(sensed_me > 500 && windows > 0, "{sensed_me} links to me, {windows} windows");
        }
    }

    #[test]
    fn the_agent_sends_the_beacon_of_its_tick() {
        let mut agent = Agent::new(3, &Scenario::default(), 42);
        for tick in 0..3 {
            agent.step(&Observation::empty(tick, 3), &[], &[]);
            assert_eq!(*agent.beacon(), fresh(&Observation::empty(tick, 3), true, true));
        }
    }
}
