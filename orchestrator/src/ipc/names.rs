//! What the processes of a run must agree on by name: segments, services, nodes, event
//! ids, the special ticks of the start-up handshake and the run's prefix.
//!
//! The hot path (observations, commands, beacons, windows) travels as the fixed-size
//! [`swarm_protocol::message`] types on the channels and boards.

use swarm_protocol::RobotId;

/// Observations, world to agent `robot`: they travel on the robot's channel
/// ([`channel`]); this is the name of their row, and of their doorbell's, in the
/// `communication` section.
pub fn observation_service(robot: RobotId) -> String {
    format!("swarm/obs/{robot}")
}

/// Commands of agent `robot` to the world, on the robot's channel ([`channel`]): the
/// name of their row in the `communication` section.
pub fn command_service(robot: RobotId) -> String {
    format!("swarm/cmd/{robot}")
}

/// The channel of `robot` in the run of `prefix` ([`run_prefix`]): the name in /dev/shm
/// of the shared-memory segment ([`super::channel_segment`]) that carries its
/// observations from the world and its commands to the world.
pub fn channel(prefix: &str, robot: RobotId) -> String {
    format!("{prefix}channel_{robot}")
}

/// The doorbell of the run of `prefix` the world (or a domain's gateway) sleeps on and
/// every agent rings after its command ([`super::doorbell::WorldBell`]).
pub fn world_bell(prefix: &str) -> String {
    format!("{prefix}world_bell")
}

/// How the `communication` section names the pattern of the wake-ups: a futex in
/// shared memory (not an iceoryx2 event).
pub const DOORBELL_PATTERN: &str = "shared-memory doorbell";

/// How the `communication` section names the pattern of the robots' channels: a
/// segment of shared memory per robot (not an iceoryx2 service).
pub const CHANNEL_PATTERN: &str = "shared-memory channel";

/// The world's wake-up, how the `communication` section names its row: the doorbell
/// every agent rings after its command ([`world_bell`]).
pub const COMMAND_EVENT: &str = "swarm/cmd";

/// The gateway's wake-up in a split run (domain 0 only): the world notifies it once the
/// observations of a tick are all published, and after each round of stop requests, so
/// the world's gateway wakes once per tick, not once per robot.
pub const GATEWAY_TICK: &str = "swarm/gateway/tick";

/// The peer board of `robot` in the run of `prefix` ([`run_prefix`]): the name in
/// /dev/shm of the shared-memory segment ([`super::board_segment`]) its agent alone
/// writes its beacons and behavioural windows on, and every agent its radio reaches
/// reads. No event: a peer message of tick `t` is always on the board before the world
/// publishes the observation of `t + 1`, which is the wake-up.
pub fn peer_board(prefix: &str, robot: RobotId) -> String {
    format!("{prefix}peer_board_{robot}")
}

/// How the `communication` section names what all boards carried of one peer-message
/// kind (every board carries both kinds).
pub fn peer_board_load(kind: &str) -> String {
    format!("swarm/peer/board/*/{kind}")
}

/// How the `communication` section names the pattern of the peer boards: a segment of
/// shared memory per robot, one writer, its readers mapping it (not an iceoryx2 service).
pub const BOARD_PATTERN: &str = "shared-memory board";

/// The peer-message kind of [`swarm_protocol::Beacon`].
pub const BEACON_KIND: &str = "beacon";
/// The peer-message kind of [`swarm_protocol::BehaviouralWindow`] (AAPD runs only).
pub const WINDOW_KIND: &str = "window";

/// Node name of the world process.
pub const WORLD_NODE: &str = "world";

/// Node name of the agent process of `robot`.
pub fn agent_node(robot: RobotId) -> String {
    format!("agent-{robot}")
}

/// The robot of an agent node name, if it is one.
///
/// ```
/// use swarm_orchestrator::ipc::names::{agent_node, robot_of_node};
/// assert_eq!(robot_of_node(&agent_node(17)), Some(17));
/// assert_eq!(robot_of_node("world"), None);
/// ```
pub fn robot_of_node(name: &str) -> Option<RobotId> {
    name.strip_prefix("agent-")?.parse().ok()
}

/// Event ids of the one iceoryx2 event of a run, [`GATEWAY_TICK`].
pub mod event {
    /// A round of observations or stop requests is out.
    pub const DATA: usize = 1;
    /// The largest event id in use (the service's `event_id_max_value`).
    pub const MAX: usize = 1;
}

/// The `tick` of the hello command an agent sends once all its ports exist: the world
/// starts tick 0 only after every hello, so no agent misses a wake-up.
pub const HELLO_TICK: u64 = u64::MAX;

/// The iceoryx2 prefix of a run: every shared-memory segment, socket and file of the run
/// starts with it, so two runs never see each other.
pub fn run_prefix(run_id: &str) -> String {
    format!("sw_{run_id}_")
}

#[cfg(test)]
mod tests {
    use iceoryx2::prelude::ZeroCopySend;

    #[test]
    fn wire_types_have_stable_names() {
        // The names iceoryx2 compares when a service is opened: moving a type must not
        // silently make the world and the agents incompatible.
        unsafe {
            assert_eq!(<swarm_protocol::Observation as ZeroCopySend>::type_name(), "swarm.Observation.v2");
            assert_eq!(<swarm_protocol::Command as ZeroCopySend>::type_name(), "swarm.Command.v1");
            assert_eq!(<swarm_protocol::Beacon as ZeroCopySend>::type_name(), "swarm.Beacon.v1");
        }
    }
}
