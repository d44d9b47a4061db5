//! The runtime: one trial from (scenario, seed), in one thread or one process per robot.
//!
//! - [`trial`]: one trial over a chosen [`Transport`];
//! - [`inproc`]: the in-process transport, the world and every agent in one thread;
//! - [`ipc`]: the multi-process transport, one world process and one process per robot
//!   over iceoryx2, with its launcher and supervision;
//! - [`results`]: the deterministic results of a trial;
//! - [`report`]: a run's report: the results and, apart, the ipc-only communication;
//! - [`files`]: writing outputs so that a reader never sees half a file.
//!
//! The studies over many trials (`swarm-studies`), the recording and drawing of a trial
//! (`swarm-viz`) and the `swarm` command line (`swarm-cli`) build on this crate.
#![warn(missing_docs)]

pub mod files;
pub mod inproc;
pub mod ipc;
pub mod report;
pub mod results;
pub mod trial;

pub use report::RunReport;
pub use results::TrialResults;
pub use trial::{run_trial, run_trial_observed, RunOptions, Transport, TrialError};
