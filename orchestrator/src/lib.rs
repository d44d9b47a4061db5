//! Runs trials and reports on them: the library behind the `swarm` CLI.
//!
//! - [`trial`]: one trial from (scenario, seed), over a [`trial::Transport`];
//! - [`inproc`]: the in-process transport, the world and every agent in one thread;
//! - [`ipc`]: the multi-process transport, one process per robot over iceoryx2;
//! - [`results`]: the results of a trial, as written to JSON;
//! - [`learn`]: learning the faulty repertoires `Y_M`, `Y_S` (`swarm learn-y`);
//! - [`campaign`]: reproducing the paper's experiments (`swarm reproduce`, `swarm merge`);
//! - [`record`]: recording a trial to MCAP and reading it back;
//! - [`viz`]: drawing a recorded frame (PNG, SVG) and the HTML replay;
//! - [`cli`]: argument parsing and the commands.
#![warn(missing_docs)]

pub mod campaign;
pub mod cli;
pub mod inproc;
pub mod ipc;
pub mod learn;
pub mod record;
pub mod results;
pub mod scale;
pub mod trial;
pub mod viz;

pub use results::TrialResults;
pub use trial::{run_trial, run_trial_observed, Transport, TrialError};
