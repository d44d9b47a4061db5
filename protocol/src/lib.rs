//! Everything that crosses a boundary between the world, the agents and the orchestrator.
//!
//! - [`scenario`]: the complete description of a trial (arena, robots, degradation,
//!   foraging parameters and every interpretation of the paper), read from TOML and
//!   validated field by field.
//! - [`message`]: the fixed-size, `#[repr(C)]`, pointer-free messages of the tick
//!   protocol: [`Observation`] (world to agent), [`Command`] (agent to world) and
//!   [`Beacon`] and [`BehaviouralWindow`] (agent to agents).
//! - [`validity`]: the one rule of which commands a world may apply.
//! - [`radio`]: who hears whom (the `global` and `local` window-exchange policies).
//! - [`seed`]: the derivation of every random stream from the run's seed.
//! - [`angle`]: angle arithmetic that gives the same bits on every platform.
//! - [`error`]: configuration errors that name the field and the accepted values.
//! - [`files`]: reading an input file with a bound (regular files only, up to a size limit).
//!
//! The protocol crate holds data only: no physics, no control logic, no transport (its one
//! piece of I/O is [`files`], the bounded reader every input file goes through).
//! Features: `zero-copy` derives iceoryx2's `ZeroCopySend` on every message (the
//! multi-process runtime enables it), `clap` derives clap's `ValueEnum` on the scenario's
//! enums (the command line enables it).
#![warn(missing_docs)]

pub mod angle;
pub mod error;
pub mod files;
pub mod message;
pub mod radio;
pub mod scenario;
pub mod seed;
pub mod validity;

pub use error::ConfigError;
pub use message::{
    Action, Beacon, BehaviouralWindow, Command, ControllerMode, NestReading, Observation, ObstacleReading,
    Radio, RobotId, RobotReading, SensedLink, MAX_BEACON_LINKS, MAX_OBSTACLES, MAX_SENSED_ROBOTS, NEST_COUNT,
    RADIO_WORDS, WINDOW_CAPACITY,
};
pub use radio::Broadcast;
pub use scenario::{Algorithm, ArenaKind, Exchange, FaultModel, Scenario};
