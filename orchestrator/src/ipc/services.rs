//! The iceoryx2 side of a run: its isolated configuration and nodes (by which the world
//! and the orchestrator see who is alive), the gateways' wake-up service, the channels
//! and doorbells each process holds, and the cleanup of what a run leaves in shared
//! memory.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use super::names::{self, event, run_prefix};
use iceoryx2::node::NodeView;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use swarm_protocol::RobotId;

use super::channel_segment::Channel;
use super::doorbell::WorldBell;
use super::error::IpcError;
use super::private;

/// The iceoryx2 service flavour of every port: inter-process, shared memory.
pub type Svc = ipc::Service;

fn err(what: &str, e: impl std::fmt::Debug) -> IpcError {
    IpcError::shared_memory(what, e)
}

/// The directory iceoryx2 keeps its files in by default (`/tmp/iceoryx2`). Runs do not
/// use it (see [`run_root`]), but [`clean_up_run`] removes it if it is empty.
pub fn iceoryx_dir() -> PathBuf {
    std::env::temp_dir().join("iceoryx2")
}

/// The run's own root directory (node and service files, event sockets), in this user's
/// private directory ([`private::user_dir`], on /dev/shm: iceoryx2 creates and fsyncs a
/// few files per port, which on a disk file system made starting 100 agents take
/// seconds), so other users can neither list nor open them.
pub fn run_root(run_id: &str) -> PathBuf {
    private::user_dir().join(format!("{}root", run_prefix(run_id)))
}

/// The configuration of one run: `Config::default()` (no config file of the machine
/// enters), the run's prefix and root path. Checks (and creates if missing) this user's
/// private directory the root lives in.
pub fn run_config(run_id: &str) -> Result<Config, IpcError> {
    private::ensure_user_dir()?;
    config_of(run_id)
}

fn config_of(run_id: &str) -> Result<Config, IpcError> {
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(run_prefix(run_id).as_bytes()).map_err(|e| err("prefix", e))?;
    let root = format!("{}/", run_root(run_id).display());
    cfg.global.set_root_path(&Path::new(root.as_bytes()).map_err(|e| err("root path", e))?);
    // Dead-node cleanup is the world's and the orchestrator's job, on a stall and at the
    // end. Left on, every node creation, destruction and service open would sweep: with
    // 100 agents each opening a dozen services of 100 nodes, start-up and shutdown took
    // seconds of reading node details.
    cfg.global.node.cleanup_dead_nodes_on_creation = false;
    cfg.global.node.cleanup_dead_nodes_on_destruction = false;
    cfg.global.service.cleanup_dead_nodes_on_open = false;
    Ok(cfg)
}

/// A node of the run. Signal handling is ours: iceoryx2 installs no handler.
/// The node's directories are made owner-only after (iceoryx2 makes them 0750 and
/// re-applies that mode after `mkdir`, so no umask helps; the 0700 directories above keep
/// them private meanwhile). The run's management segment must exist before, owner-only
/// ([`private::owner_only_mgmt_segment`], which the launcher calls), or iceoryx2 creates
/// it 0666.
pub fn make_node(cfg: &Config, name: &str) -> Result<Node<Svc>, IpcError> {
    let node = NodeBuilder::new()
        .name(&NodeName::new(name).map_err(|e| err("node name", e))?)
        .config(cfg)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| err("node", e))?;
    let [root, nodes, services] = run_dirs(cfg);
    for dir in [nodes.join(node.id().value().to_string()), nodes, services, root] {
        private::tighten(&dir);
    }
    Ok(node)
}

/// The root directory of `cfg` and its node and service directories.
pub fn run_dirs(cfg: &Config) -> [PathBuf; 3] {
    let root = PathBuf::from(cfg.global.root_path().to_string());
    let nodes = root.join(cfg.global.node.directory.to_string());
    let services = root.join(cfg.global.service.directory.to_string());
    [root, nodes, services]
}

/// The iceoryx2 service name of `s`.
pub fn service_name(s: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(s).map_err(|e| err("service name", e))
}

/// The run's prefix (`sw_<run id>_`), under which its channels and boards lie in
/// /dev/shm beside iceoryx2's own files.
pub fn prefix_of(node: &Node<Svc>) -> String {
    node.config().global.prefix.to_string()
}

/// What the world process holds of the run's shared memory.
pub struct WorldPorts {
    /// Every robot's channel: its observations, commands and doorbell.
    pub channels: Vec<Channel>,
    /// What the world sleeps on; every agent rings it after its command.
    pub bell: WorldBell,
    /// The gateway's wake-up, in a split run.
    pub gateway_tick: Option<Notifier<Svc>>,
}

impl WorldPorts {
    /// Creates the channels and the world's doorbell of a run of `n` robots (the peer
    /// boards come after: [`super::board::create_boards`]).
    pub fn create(node: &Node<Svc>, n: usize) -> Result<Self, IpcError> {
        let channels = create_channels(node, 0..n as RobotId)?;
        Ok(Self { channels, bell: WorldBell::create(&prefix_of(node))?, gateway_tick: None })
    }
}

/// Creates the channels of `robots` (the world, or a domain's gateway for its own).
pub fn create_channels(
    node: &Node<Svc>,
    robots: impl IntoIterator<Item = RobotId>,
) -> Result<Vec<Channel>, IpcError> {
    let prefix = prefix_of(node);
    robots.into_iter().map(|r| Channel::create(&prefix, r)).collect()
}

/// Maps robot `robot`'s channel, once created (an agent, or a gateway).
pub fn open_channel(node: &Node<Svc>, robot: RobotId) -> Result<Channel, IpcError> {
    Channel::open(&prefix_of(node), robot)
}

/// Maps the world's doorbell of the run, once created (an agent, or the world's gateway).
pub fn open_world_bell(node: &Node<Svc>) -> Result<WorldBell, IpcError> {
    WorldBell::open(&prefix_of(node))
}

/// Creates the world's notifier of [`names::GATEWAY_TICK`] (split runs only).
pub fn gateway_tick_notifier(node: &Node<Svc>) -> Result<Notifier<Svc>, IpcError> {
    let ev = node
        .service_builder(&service_name(names::GATEWAY_TICK)?)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .max_nodes(2)
        .event_id_max_value(event::MAX)
        .create()
        .map_err(|e| err("gateway tick event", e))?;
    ev.notifier_builder()
        .default_event_id(EventId::new(event::DATA))
        .create()
        .map_err(|e| err("gateway tick notifier", e))
}

/// Opens the listener of [`names::GATEWAY_TICK`] (the world's gateway).
pub fn gateway_tick_listener(node: &Node<Svc>) -> Result<Listener<Svc>, IpcError> {
    let ev = node
        .service_builder(&service_name(names::GATEWAY_TICK)?)
        .event()
        .open()
        .map_err(|e| err("open gateway tick event", e))?;
    ev.listener_builder().create().map_err(|e| err("gateway tick listener", e))
}

/// What agent `robot` holds of the run's shared memory (beside the boards). Agents only
/// open what the world created.
pub struct AgentPorts {
    /// Its channel: its observations, commands and doorbell.
    pub channel: Channel,
    /// The world's doorbell, rung after each command.
    pub world_bell: WorldBell,
}

impl AgentPorts {
    /// Opens the agent's ports, once the world has created every one (the caller
    /// waits for that: [`super::board::all_created`]).
    pub fn open(node: &Node<Svc>, robot: RobotId) -> Result<Self, IpcError> {
        Ok(Self { channel: open_channel(node, robot)?, world_bell: open_world_bell(node)? })
    }
}

/// Calls `f` until it succeeds or `timeout` has passed.
pub fn retry<T>(timeout: Duration, mut f: impl FnMut() -> Result<T, IpcError>) -> Result<T, IpcError> {
    let start = Instant::now();
    loop {
        match f() {
            Ok(v) => return Ok(v),
            Err(e) if start.elapsed() >= timeout => return Err(e),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// The nodes of a run by name: (alive, dead). Dead nodes' stale resources are removed.
/// Costly (about 1 ms per 10 nodes): run it on a stall, never per tick.
pub fn sweep_nodes(cfg: &Config) -> Result<(Vec<String>, Vec<String>), IpcError> {
    let (mut alive, mut dead) = (Vec::new(), Vec::new());
    let name_of = |d: Option<&iceoryx2::node::NodeDetails>| d.map(|d| d.name().as_str().to_string());
    Node::<Svc>::list(cfg, |state| {
        match state {
            NodeState::Alive(view) => alive.push(name_of(view.details().as_ref()).unwrap_or_default()),
            NodeState::Dead(view) => {
                dead.push(name_of(view.details().as_ref()).unwrap_or_default());
                let _ = view.try_remove_stale_resources();
            }
            _ => {}
        }
        CallbackProgression::Continue
    })
    .map_err(|e| err("listing nodes", e))?;
    Ok((alive, dead))
}

/// Removes everything a finished run left: stale resources of dead nodes, the per-prefix
/// node-counter segment iceoryx2 never removes, and the run's root directory. Call it
/// only when no process of the run is alive any more; returns what is still left.
pub fn clean_up_run(run_id: &str) -> Vec<PathBuf> {
    clean_up(run_id, CLEANUP_TRIES)
}

/// [`clean_up_run`] for a caller that has reaped every process of the run (the
/// launcher): no node can be alive, whatever its files say, so every file of the run
/// goes without a sweep. A sweep would be slow and incomplete here: after agents killed
/// while creating their ports it waits up to a second for each half-made connection
/// (minutes at N = 300), and it leaves files it does not account for, such as
/// `nodes/*/node.details`.
pub fn clean_up_reaped_run(run_id: &str) -> Vec<PathBuf> {
    clean_up(run_id, 0)
}

fn clean_up(run_id: &str, tries: usize) -> Vec<PathBuf> {
    if let Ok(cfg) = config_of(run_id) {
        // A process killed a moment ago may still hold its node's lock: give the sweep a
        // few tries before deciding that a node is alive.
        let none_alive = tries == 0
            || (0..tries).any(|attempt| {
                if attempt > 0 {
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
                let _ = sweep_nodes(&cfg);
                sweep_nodes(&cfg).is_ok_and(|(alive, _)| alive.is_empty())
            });
        if none_alive {
            // SAFETY: no process of this run is alive (checked just above, or every one
            // has been reaped), so nothing uses the segment.
            let _ = unsafe { iceoryx2::testing::remove_global_mgmt_segment::<Svc>(&cfg) };
            remove_orphaned_files(run_id);
        }
    }
    let root = run_root(run_id);
    for dir in [root.join("services"), root.join("nodes"), root.clone()] {
        let _ = std::fs::remove_dir(dir);
    }
    // The shared parent, only if no other run uses it (fails harmlessly otherwise).
    let _ = std::fs::remove_dir(iceoryx_dir());
    leftovers(run_id)
}

/// How many times [`clean_up_run`] sweeps, 50 ms apart, before it leaves a node for alive.
const CLEANUP_TRIES: usize = 20;

/// Removes the files of a run none of whose nodes is alive: the static configurations of
/// services whose dead owners the sweep did not account for (a world killed while its
/// agents still held the services open). The run's prefix and root are its own, so no
/// other run's file goes with them.
fn remove_orphaned_files(run_id: &str) {
    for path in leftovers(run_id).into_iter().rev() {
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir(&path);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(&path);
            }
            Err(_) => {}
        }
    }
}

/// What the run's files hold in shared memory (and its root directory) right now: the
/// sizes iceoryx2 allocated, and the pages actually touched.
pub fn shared_memory_footprint(run_id: &str) -> SharedMemory {
    use std::os::unix::fs::MetadataExt;
    let mut out = SharedMemory::default();
    for path in leftovers(run_id) {
        let Ok(m) = std::fs::symlink_metadata(&path) else { continue };
        if m.is_file() {
            out.files += 1;
            out.allocated_bytes += m.len();
            out.resident_bytes += m.blocks() * 512;
        }
    }
    out
}

/// The shared-memory footprint of a run (see [`shared_memory_footprint`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SharedMemory {
    /// Files of the run (segments, node and service files).
    pub files: u64,
    /// Their sizes, summed: what iceoryx2 and the peer boards reserved.
    pub allocated_bytes: u64,
    /// Their allocated blocks, summed: the pages actually touched (tmpfs allocates on
    /// first write).
    pub resident_bytes: u64,
}

/// Every file of the run still in /dev/shm or under its root directory.
pub fn leftovers(run_id: &str) -> Vec<PathBuf> {
    let prefix = run_prefix(run_id);
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir("/dev/shm") {
        for e in rd.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                out.push(e.path());
            }
        }
    }
    walk(&run_root(run_id), &mut out);
    walk(&iceoryx_dir().join(&prefix), &mut out);
    out.sort();
    out.dedup();
    out
}

fn walk(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    if !dir.exists() {
        return;
    }
    out.push(dir.to_path_buf());
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            walk(&e.path(), out);
        }
    }
}
