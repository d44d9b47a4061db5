//! The robots each agent's radio reaches at tick 0 under `local` exchange: the agent
//! opens their boards at start-up, as it opens every board under `global` exchange.
//!
//! Why: every robot starts in the nest, so at tick 0 a radio reaches many robots (35 on
//! average at N = 1000 with a 5 m range), and an agent opens a board the first time its
//! radio hears the robot. Opened then, all of them in the first tick that reads (tick 1),
//! they made that one tick last 2.5-3.6 s at N = 1000 (docs/IPC.md). The list is a hint: what an
//! agent reads still follows the radio of its observations, and a board it was not told
//! of is opened when first heard.

use swarm_protocol::{Exchange, RobotId, Scenario};
use swarm_world::World;

/// For each robot (by id), the other robots its radio reaches at tick 0 of the trial
/// `(scenario, seed)` under `local` exchange; empty under `global` exchange.
///
/// A scenario the world refuses gives no hint: the world process fails on it and says
/// why.
///
/// ```
/// use swarm_protocol::{Exchange, Scenario};
/// use swarm_orchestrator::ipc::first_heard::first_heard;
///
/// let mut s = Scenario::default();
/// s.trial.robots = 10;
/// assert!(first_heard(&s, 1).is_empty()); // global: every board is opened anyway
/// s.communication.exchange = Exchange::Local;
/// let heard = first_heard(&s, 1);
/// assert_eq!(heard.len(), 10);
/// assert!(heard.iter().enumerate().all(|(i, h)| !h.contains(&(i as u32))));
/// ```
pub fn first_heard(scenario: &Scenario, seed: u64) -> Vec<Vec<RobotId>> {
    if scenario.communication.exchange != Exchange::Local {
        return Vec::new();
    }
    let Ok(world) = World::new(scenario, seed) else { return Vec::new() };
    let mut heard = vec![Vec::new(); scenario.trial.robots as usize];
    for o in world.observations() {
        if let Some(h) = heard.get_mut(o.robot as usize) {
            h.extend(o.radio.members().filter(|&j| j != o.robot));
        }
    }
    heard
}
