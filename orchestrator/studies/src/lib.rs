//! Studies over many trials, built on the runtime (`swarm-orchestrator`):
//!
//! - [`campaign`]: the paper's experiments, every table and figure beside the paper's
//!   numbers (`swarm reproduce`, `swarm merge`);
//! - [`scale`]: how a trial's cost and communication grow with the swarm (`swarm scale`);
//! - [`learn`]: learning the faulty repertoires `Y_M`, `Y_S` (`swarm learn-y`).
#![warn(missing_docs)]

pub mod campaign;
pub mod files;
pub mod learn;
pub mod scale;
