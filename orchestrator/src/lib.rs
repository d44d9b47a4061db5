//! The runtime: one trial from (scenario, seed), in one thread or one process per robot.
//!
//! - [`controller`]: what a robot's controller is to the runtime ([`Controller`]), and
//!   the paper's controller with its AAPD fault detector as one;
//! - [`host`]: one robot's side of the tick protocol, the same in both transports;
//! - [`trial`]: one trial over a chosen [`Transport`];
//! - [`inproc`]: the in-process transport, a [`Simulation`] stepped a tick at a time;
//! - [`ipc`]: the multi-process transport, one world process and one process per robot
//!   over iceoryx2, with its launcher and supervision;
//! - [`transport`]: the choice between the two;
//! - [`results`]: the deterministic results of a trial;
//! - [`report`]: a run's report: the results and, apart, the ipc-only communication;
//! - [`provenance`]: the version and git commit written beside the results;
//! - [`files`]: writing outputs whole, never through a link or onto a device, checked first.
//!
//! The studies over many trials (`swarm-studies`), the recording and drawing of a trial
//! (`swarm-viz`) and the `swarm` command line (`swarm-cli`) build on this crate.
//!
//! # A controller of one's own
//!
//! Any [`Controller`] runs in the paper's arena and tick protocol. One that always drives
//! straight ahead, run in-process to the end:
//!
//! ```
//! use swarm_orchestrator::{Controller, Reply, Simulation};
//! use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, Scenario};
//!
//! /// Keeps the beacon it sends: a reply lends it.
//! struct Straight {
//!     beacon: Beacon,
//! }
//!
//! impl Controller for Straight {
//!     fn step(&mut self, obs: &Observation, _: &[Beacon], _: &[&BehaviouralWindow]) -> Reply<'_> {
//!         let command = Command { v: 0.1, ..Command::idle(obs.tick, obs.robot) };
//!         self.beacon = Beacon::empty(obs.tick, obs.robot);
//!         Reply { command, beacon: &self.beacon, window: None }
//!     }
//! }
//!
//! let mut s = Scenario::default();
//! s.trial.duration_s = 10.0;
//! let straight = |robot, _: &Scenario, _| Straight { beacon: Beacon::empty(0, robot) };
//! let mut sim = Simulation::with_controllers(&s, 7, straight).unwrap();
//! sim.step();
//! assert_eq!(sim.tick(), 1);
//! let results = sim.finish();
//! assert_eq!(results.ticks, 60);
//! assert_eq!(results.total_resources, 0, "driving straight forages nothing");
//! assert_eq!(results.rejected_messages.non_finite + results.rejected_messages.missing, 0);
//! ```
//!
//! Over ipc, the same controller runs when a binary of one's own serves the world and
//! agent processes ([`ipc::entry::serve`]) and [`ipc::IpcOptions::exe`] names it.
#![warn(missing_docs)]

pub mod controller;
pub mod files;
pub mod host;
pub mod inproc;
pub mod ipc;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod results;
pub mod transport;
pub mod trial;

pub use controller::{Controller, Reply};
pub use host::RobotHost;
pub use inproc::Simulation;
pub use report::RunReport;
pub use results::TrialResults;
pub use transport::Transport;
pub use trial::{run_trial, RunOptions, TrialError};
