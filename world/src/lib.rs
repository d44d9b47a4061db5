//! The world: the one owner of physical truth in a trial.
//!
//! [`World`] is a pure state machine: [`World::step`] takes every robot's [`Command`] for
//! tick `t` and returns the [`Observation`]s of tick `t + 1` ([`World::step_then`] hands
//! them on as they are made). It never reads a clock or an unseeded random source, so a
//! (scenario, seed) pair fixes everything it does.
//!
//! One concept per module:
//! - [`arena`]: walls, wall blocks, the base strip and the nests;
//! - [`body`]: one robot body, its physical state and the changes of its life;
//! - `spawn`: where robots appear (the start grid, the afflicted slots, replacements);
//! - [`heading`]: a heading with its sine and cosine, worked out once;
//! - [`drive`]: differential-drive kinematics and the paper's wheel-speed limit;
//! - `drive_plan`: each robot's move of a tick before collisions, planned in pieces;
//! - [`power`]: the paper's power equations;
//! - [`degradation`]: coefficients `d_l`, `d_r`, `d_S` and their random decline;
//! - [`grid`]: a uniform grid of cells, the bodies near a place (sensing, collisions, radio);
//! - [`collision`]: discs against walls and each other, with sliding contact;
//! - [`sensing`]: what a 360 degree range sensor with line of sight reports;
//! - [`nearest`]: which of its readings an observation keeps (the nearest, ties in scan order);
//! - [`noise`]: sensing and odometry noise on the readings an agent sees;
//! - [`radio`]: who hears whom (the window-exchange policy);
//! - [`resolution`]: detections, the ideal detector, `T_P` and `T_R`;
//! - [`invariants`]: what no tick may break (inside the arena, no overlaps);
//! - [`intake`]: which commands of a tick are applied, and the refused ones counted;
//! - [`report`]: the ground truth per body and per slot, for recording and drawing;
//! - [`error`]: why a world could not be built;
//! - [`world`]: the state machine that ties them together.
//!
//! ```
//! use swarm_protocol::{Command, Scenario};
//! use swarm_world::World;
//! let scenario = Scenario::default();
//! let mut world = World::new(&scenario, 42).unwrap();
//! let n = scenario.trial.robots as usize;
//! let commands: Vec<Command> = (0..n as u32)
//!     .map(|id| Command { v: 0.2, ..Command::idle(0, id) })
//!     .collect();
//! let observations = world.step(&commands);
//! assert_eq!(observations.len(), n);
//! assert_eq!(observations[0].tick, 1);
//! ```
#![warn(missing_docs)]

pub mod arena;
mod bearing;
pub mod bitonic;
pub mod body;
pub mod collision;
pub mod degradation;
pub mod drive;
mod drive_plan;
pub mod error;
pub mod grid;
pub mod heading;
pub mod intake;
pub mod invariants;
pub mod nearest;
pub mod noise;
mod observe;
pub mod parallel;
pub mod power;
pub mod radio;
pub mod report;
pub mod resolution;
pub mod sensing;
mod spawn;
pub mod within;
pub mod world;

pub use arena::Arena;
pub use body::BodyState;
pub use degradation::Coefficients;
pub use error::WorldError;
pub use intake::Rejections;
pub use report::{BodyView, SlotReport};
pub use resolution::{DetectionRecord, FaultKind, Resolution};
pub use world::World;

#[doc(no_inline)]
pub use swarm_protocol::{Command, Observation};
