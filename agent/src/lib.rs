//! One robot's mind: what an agent process runs, one tick at a time.
//!
//! [`Agent`] is a pure state machine: [`Agent::step`] takes the robot's [`Observation`]
//! of tick `t` and the [`Beacon`]s the other agents sent at `t - 1`, and returns its
//! [`Command`] for `t`; its own beacon for `t` it keeps ([`Agent::beacon`]). Its only
//! randomness is its own generator, seeded from (run seed, robot id).
//!
//! - [`networking`]: LPF localisation from beacons, one hop per tick;
//! - [`navigation`]: heading control, obstacle avoidance, the random walk, unsticking;
//! - [`foraging`]: Algorithms 1 (GPF) and 2 (LPF) on top of them;
//! - [`detector`]: the AAPD fault detector (Algorithm 3);
//! - [`agent`]: the state machine that ties them together.
//!
//! ```
//! use swarm_agent::Agent;
//! use swarm_protocol::{Observation, Scenario};
//! let scenario = Scenario::default();
//! let mut agent = Agent::new(3, &scenario, 42);
//! let out = agent.step(&Observation::empty(0, 3), &[], &[]);
//! assert_eq!((out.command.tick, out.command.robot, agent.beacon().robot), (0, 3, 3));
//! ```
#![warn(missing_docs)]

pub mod agent;
pub mod detector;
pub mod foraging;
pub mod navigation;
pub mod networking;

pub use agent::{Agent, AgentOutput};

#[doc(no_inline)]
pub use swarm_protocol::{Beacon, Command, Observation};
