//! The options of an ipc run.

/// Options of an ipc run.
#[derive(Clone, Debug, PartialEq)]
pub struct IpcOptions {
    /// Wall-clock milliseconds after which a silent agent is treated as dead.
    pub agent_timeout_ms: u64,
    /// Run at most this many times real time (0: as fast as possible).
    pub max_speed: f64,
    /// Test hook: at this tick every agent also sends malformed messages (0: never).
    pub inject_bad_at_tick: u64,
    /// The executable to start the world and agents from (`swarm`, or a researcher's own
    /// binary serving them with [`super::entry::serve`]); `None`: this process's own
    /// executable (right for the CLI; a test binary names the `swarm` binary here).
    pub exe: Option<std::path::PathBuf>,
    /// Show the trial's progress on stderr (ticks, with an ETA; see [`crate::progress`]),
    /// written by the world process, which runs the ticks.
    pub progress: bool,
    /// The run's split over shared-memory domains joined by gateways (`None`, or one
    /// domain: no gateway, no Zenoh session).
    pub domains: Option<super::domain::Domains>,
    /// Split runs: the Zenoh endpoint the world's gateway listens on (`None`: a free
    /// loopback port, all domains on this machine).
    pub listen: Option<String>,
    /// Split runs: the domains whose gateway is started by hand on another host
    /// (`swarm gateway --connect`), with their agents.
    pub remote_domains: Vec<u32>,
}

impl Default for IpcOptions {
    fn default() -> Self {
        Self {
            agent_timeout_ms: 2000,
            max_speed: 0.0,
            inject_bad_at_tick: 0,
            exe: None,
            progress: false,
            domains: None,
            listen: None,
            remote_domains: Vec::new(),
        }
    }
}
