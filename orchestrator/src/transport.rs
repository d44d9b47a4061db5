//! How the world and the controllers talk: in one thread, or one process per robot.

use serde::{Deserialize, Serialize};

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

impl Transport {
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
