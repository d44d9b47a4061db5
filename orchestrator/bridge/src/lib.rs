//! One swarm over several iceoryx2 domains (one host each in production): a gateway
//! process per domain bridges exactly what crosses domains over Zenoh, so the lockstep
//! and the results are those of one domain (see `docs/DISTRIBUTED.md`).
#![warn(missing_docs)]

pub mod error;
pub mod link;
