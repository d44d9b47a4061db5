//! The multi-process (`ipc`) transport: one world process and one process per robot,
//! talking over shared memory in lockstep (see `docs/IPC.md`): iceoryx2 nodes, and
//! segments of the run's own for the data and the wake-ups.
//!
//! One concept per module:
//! - [`options`]: what a user chooses of an ipc run;
//! - [`error`]: why an ipc run failed;
//! - [`names`]: what the processes agree on by name (segments, nodes, ticks);
//! - [`domain`]: a run split over several shared-memory domains, bridged by gateways;
//! - [`control`]: the hand-off and report frames on the children's stdin and stdout;
//! - [`supervision`]: how a child learns that it must stop;
//! - [`services`]: a run's isolated iceoryx2 configuration and nodes, the channels and
//!   doorbells each process holds, and the cleanup of what a run leaves;
//! - [`shm`]: a shared-memory segment of one layout, and its slots guarded by sequence
//!   numbers;
//! - [`channel_segment`]: a robot's channel to the world (observations down, commands up);
//! - [`doorbell`]: the futex wake-ups, the agents' and the world's;
//! - [`peer_kind`]: the kinds of agent-to-agents message (beacons, behavioural windows);
//! - [`board`]: the peer boards they travel on, each robot writing its own;
//! - [`board_reader`]: an agent's reading end of the others' boards;
//! - [`board_segment`]: a board's shared memory;
//! - [`board_beacon`]: how a beacon lies on a board, its head read every tick;
//! - [`first_heard`]: whose boards an agent opens at start-up under `local` exchange;
//! - [`world_proc`]: the world process, its tick loop and its supervision of agents;
//! - [`agent_proc`]: an agent process, hosting one robot's controller;
//! - [`entry`]: the entry points of both, for `swarm` or a researcher's own binary;
//! - [`private`]: owner-only files: this user's private directory, the run's
//!   management segment made 0600 before iceoryx2 would make it 0666;
//! - [`preflight`]: what a run of N needs of the machine, checked before anything starts;
//! - [`children`]: the orchestrator's child processes and what their end means;
//! - [`launcher`]: the orchestrator's side: spawn, hand off, supervise, collect, clean up;
//! - [`assemble`]: the `communication` section from the processes' reports;
//! - [`figures`]: the communication-load figures of the results;
//! - [`bench`](mod@bench): `swarm bench-ipc`.

pub mod agent_proc;
pub mod assemble;
pub mod bench;
pub mod board;
pub mod board_beacon;
pub mod board_reader;
pub mod board_segment;
pub mod channel_segment;
pub mod children;
pub mod control;
pub mod domain;
pub mod doorbell;
pub mod entry;
pub mod error;
pub mod figures;
pub mod first_heard;
pub mod launcher;
pub mod names;
pub mod options;
pub mod peer_kind;
pub mod preflight;
pub mod private;
pub mod services;
pub mod shm;
pub mod supervision;
pub mod world_proc;

pub use entry::{agent_main, agent_main_with, serve, world_main};
pub use error::IpcError;
pub use figures::Communication;
pub use options::IpcOptions;
