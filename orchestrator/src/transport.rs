//! How the world and the controllers talk: in one thread, or one process per robot.

use serde::{Deserialize, Serialize};
use swarm_protocol::scenario::MAX_ROBOTS;

/// How the world and the agents talk.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    /// Everything in one thread (the fast path for campaigns).
    #[default]
    Inproc,
    /// One world process and one process per robot over iceoryx2.
    Ipc,
}

/// The largest swarm the multi-process transport runs: one process per robot.
pub const MAX_IPC_ROBOTS: u32 = 1000;

impl Transport {
    /// The largest swarm it runs (`trial.robots`): in process, the scenario's limit
    /// [`MAX_ROBOTS`]; over ipc, [`MAX_IPC_ROBOTS`].
    pub const fn max_robots(self) -> u32 {
        match self {
            Transport::Inproc => MAX_ROBOTS,
            Transport::Ipc => MAX_IPC_ROBOTS,
        }
    }

    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Transport::Inproc => "inproc",
            Transport::Ipc => "ipc",
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
