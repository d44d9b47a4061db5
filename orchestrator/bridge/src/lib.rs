//! One swarm over several iceoryx2 domains (one host each in production): a gateway
//! process per domain bridges exactly what crosses domains over Zenoh, so the lockstep
//! and the results are those of one domain (see `docs/DISTRIBUTED.md`).
//!
//! - [`link`]: one gateway's Zenoh session (endpoints, lease, liveliness);
//! - [`wire`]: the frames between gateways, their encoding and their tally;
//! - [`route`]: which boards cross which boundary, from the radios;
//! - [`model`]: what the gateways carry, predicted;
//! - [`gateway`]: what both sides of a gateway share;
//! - [`world_gateway`]: the gateway of the world's domain;
//! - [`domain_gateway`]: the gateway of any other domain;
//! - [`run`]: the gateway process (hand-off, report);
//! - [`remote`]: a domain on another host, its gateway started there by hand;
//! - [`offer`]: the world's side of those: hand-offs out, reports back;
//! - [`error`]: why a gateway failed.
#![warn(missing_docs)]

pub mod domain_gateway;
pub mod error;
pub mod gateway;
pub mod link;
pub mod model;
pub mod offer;
pub mod remote;
pub mod route;
pub mod run;
pub mod wire;
pub mod world_gateway;

pub use error::GatewayError;
