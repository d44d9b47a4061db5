//! The whole-system tests, one module per area, in one binary (iceoryx2 and plotters
//! link once). They launch the real `swarm` binary, real world and agent processes over
//! real iceoryx2; the world-only tests live in `world/tests`.

mod support;

mod arena_files;
mod bad_inputs;
mod behaviour;
mod cli;
mod determinism;
mod domain_counts;
mod domains;
mod ipc_equivalence;
mod ipc_scale;
mod ipc_signals;
mod ipc_supervision;
mod ipc_trust;
mod large_swarm;
mod merge_check;
mod noise;
mod physics;
mod remote_domain;
mod reproduce;
mod resolution;
mod safe_output;
mod scale;
mod structure;
mod tidy;
mod viz;
mod viz_scene;
