//! Communication-load figures of an ipc run: what each process sent, how often it woke,
//! how long ticks took in wall time, and what each process cost (from /proc).
//!
//! None of it is deterministic, so it lives in the optional `communication` section of
//! the results, which inproc runs leave out.

use serde::{Deserialize, Serialize};

use swarm_protocol::radio::Deliveries;

use super::board::PeerRejections;
use super::names;
use super::services::SharedMemory;

/// Messages and bytes sent on one service.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ServiceLoad {
    /// The service name.
    pub service: String,
    /// How it travels: [`names::CHANNEL_PATTERN`], [`names::BOARD_PATTERN`] or
    /// [`names::DOORBELL_PATTERN`].
    pub pattern: String,
    /// Messages written, or doorbell rings.
    pub messages: u64,
    /// Payload bytes written (0 for doorbells).
    pub bytes: u64,
}

/// What one process cost.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProcessFigures {
    /// `orchestrator`, `world` or `agent-<robot>`.
    pub role: String,
    /// Its pid.
    pub pid: u32,
    /// CPU seconds (`/proc/self/task/*/schedstat`, see [`cpu_seconds`]).
    pub cpu_s: f64,
    /// Of them, CPU seconds before its first tick (opening its services).
    #[serde(default)]
    pub startup_cpu_s: f64,
    /// Peak resident set size, kB (`VmHWM` of `/proc/self/status`).
    pub peak_rss_kb: u64,
    /// Times it woke from a wait.
    pub wakeups: u64,
}

impl ProcessFigures {
    /// The figures of the calling process now.
    pub fn of_self(role: &str, wakeups: u64) -> Self {
        Self {
            role: role.to_string(),
            pid: std::process::id(),
            cpu_s: cpu_seconds(),
            startup_cpu_s: 0.0,
            peak_rss_kb: peak_rss_kb(),
            wakeups,
        }
    }
}

/// CPU seconds of this process: nanoseconds on a CPU from `/proc/self/schedstat` (summed
/// over its threads), else user plus system time from `/proc/self/stat` (10 ms steps);
/// 0 if neither is readable.
pub fn cpu_seconds() -> f64 {
    let per_thread = std::fs::read_dir("/proc/self/task").ok().map(|rd| {
        rd.flatten()
            .filter_map(|t| std::fs::read_to_string(t.path().join("schedstat")).ok())
            .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
            .sum::<u64>()
    });
    match per_thread {
        Some(ns) if ns > 0 => ns as f64 / 1e9,
        _ => cpu_seconds_from_stat(),
    }
}

fn cpu_seconds_from_stat() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let Some(rest) = stat.rfind(')').map(|i| &stat[i + 2..]) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    (ticks(11) + ticks(12)) as f64 / hz
}

/// Peak resident set size of this process in kB, from `/proc/self/status`; 0 if unreadable.
pub fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.split_whitespace().next()?.parse().ok())
        })
        .unwrap_or(0)
}

/// The machine's load averages over 1, 5 and 15 minutes (`/proc/loadavg`), if known: the
/// speed of a run depends on them, so measurements quote them.
pub fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut v = text.split_whitespace().map(|x| x.parse::<f64>().ok());
    Some([v.next()??, v.next()??, v.next()??])
}

/// Wall-clock tick latency, microseconds: from writing the observations of a tick to
/// having stepped the world with its commands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    /// Median.
    pub p50_us: f64,
    /// 99th percentile.
    pub p99_us: f64,
    /// Largest.
    pub max_us: f64,
    /// Mean.
    pub mean_us: f64,
}

impl Latency {
    /// The statistics of `samples_ns` (sorted in place).
    pub fn of(samples_ns: &mut [u64]) -> Self {
        if samples_ns.is_empty() {
            return Self::default();
        }
        samples_ns.sort_unstable();
        let n = samples_ns.len();
        let q = |f: f64| samples_ns[((n - 1) as f64 * f).round() as usize] as f64 / 1e3;
        Self {
            p50_us: q(0.5),
            p99_us: q(0.99),
            max_us: samples_ns[n - 1] as f64 / 1e3,
            mean_us: samples_ns.iter().map(|&v| v as f64).sum::<f64>() / n as f64 / 1e3,
        }
    }
}

/// An agent the world gave up on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Death {
    /// Its robot.
    pub robot: u32,
    /// The tick from which it got no command any more.
    pub tick: u64,
    /// `exited` (its node died: killed or crashed) or `timeout` (alive but silent for
    /// longer than the agent timeout, e.g. stopped).
    pub cause: String,
}

/// Wake-ups, summed per role.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wakeups {
    /// Of the world process.
    pub world: u64,
    /// Of every agent process that reported.
    pub agents: u64,
    /// Of all of them, per tick.
    pub per_tick: f64,
}

/// The `communication` section of an ipc run's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Communication {
    /// Always `ipc`.
    pub transport: crate::Transport,
    /// The run's id (its iceoryx2 prefix is `sw_<id>_`).
    pub run_id: String,
    /// The run was stopped early (Ctrl-C): the results are partial.
    pub interrupted: bool,
    /// Ticks simulated.
    pub ticks: u64,
    /// Wall seconds of the tick loop.
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Tick latency.
    pub tick_latency: Latency,
    /// Wake-ups.
    pub wakeups: Wakeups,
    /// Per service, what was sent.
    pub services: Vec<ServiceLoad>,
    /// Per process, its cost (agents that died cannot report).
    pub processes: Vec<ProcessFigures>,
    /// Agents the world gave up on.
    pub deaths: Vec<Death>,
    /// Peer messages (beacons) the agents refused, summed over agents.
    pub rejected_peer_messages: PeerRejections,
    /// Commands from agents declared dead, dropped unapplied.
    pub commands_from_dead_agents: u64,
    /// Beacons and windows of others handed to the agents that reported, summed.
    pub delivered: Deliveries,
    /// The run's shared memory at the end of the tick loop (all ports still open).
    pub shared_memory: SharedMemory,
    /// Stop notifications of the world at the end (not in `services`).
    pub stop_notifications: u64,
    /// Peer boards the agents opened to read, start-up included, summed: `N (N - 1)`
    /// under `global` exchange, each robot's neighbours met so far under `local`.
    pub board_opens: u64,
    /// Of those, the boards opened at start-up, before the first tick: every other
    /// board under `global` exchange, those of the robots each radio reaches at tick 0
    /// under `local`.
    #[serde(default)]
    pub board_opens_at_start_up: u64,
    /// In a run split over domains, what each domain's gateway carried (left out of
    /// runs in one domain).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gateways: Vec<GatewayReport>,
}

impl Communication {
    /// A short human summary.
    pub fn summary(&self) -> String {
        let agents: Vec<&ProcessFigures> =
            self.processes.iter().filter(|p| p.role.starts_with("agent")).collect();
        let world = self.processes.iter().find(|p| p.role == "world");
        let mean = |f: &dyn Fn(&ProcessFigures) -> f64| {
            if agents.is_empty() {
                0.0
            } else {
                agents.iter().map(|p| f(p)).sum::<f64>() / agents.len() as f64
            }
        };
        let (msgs, bytes) = self
            .services
            .iter()
            .filter(|s| s.pattern == names::CHANNEL_PATTERN)
            .fold((0, 0), |a, s| (a.0 + s.messages, a.1 + s.bytes));
        let mut out = format!(
            "ipc: {} ticks in {:.3} s wall ({:.0}x real time); tick latency p50 {:.1} us, p99 {:.1} us, max {:.1} us; \
             {:.2} wake-ups per tick\n\
             ipc: {} observations and commands, {:.1} MB on the channels; world {:.2} CPU s, {} MB peak RSS; per agent {:.3} CPU s, {:.1} MB peak RSS\n\
             ipc: shared memory {:.1} MB reserved, {:.1} MB touched, in {} files\n",
            self.ticks,
            self.wall_s,
            self.real_time_factor,
            self.tick_latency.p50_us,
            self.tick_latency.p99_us,
            self.tick_latency.max_us,
            self.wakeups.per_tick,
            msgs,
            bytes as f64 / 1e6,
            world.map_or(0.0, |w| w.cpu_s),
            world.map_or(0, |w| w.peak_rss_kb / 1024),
            mean(&|p| p.cpu_s),
            mean(&|p| p.peak_rss_kb as f64) / 1024.0,
            self.shared_memory.allocated_bytes as f64 / 1e6,
            self.shared_memory.resident_bytes as f64 / 1e6,
            self.shared_memory.files,
        );
        for g in &self.gateways {
            let (m, b) = g.sent.iter().fold((0, 0), |a, l| (a.0 + l.messages, a.1 + l.bytes));
            let per_tick = |x: u64| x as f64 / self.ticks.max(1) as f64;
            out.push_str(&format!(
                "ipc: gateway of domain {} ({} robots) sent {:.1} messages, {:.1} kB per tick{}{}\n",
                g.domain,
                g.robots,
                per_tick(m),
                per_tick(b) / 1e3,
                g.round_trip.map_or(String::new(), |r| format!(
                    "; round trip to the other domains p50 {:.1} us, p99 {:.1} us",
                    r.p50_us, r.p99_us
                )),
                if g.lost { "; lost its peer" } else { "" },
            ));
        }
        for d in &self.deaths {
            out.push_str(&format!("ipc: agent of robot {} {} at tick {}\n", d.robot, d.cause, d.tick));
        }
        let r = &self.rejected_peer_messages;
        if r.total() > 0 {
            out.push_str(&format!(
                "ipc: refused beacons: {} wrong tick, {} unknown robot, {} non-finite, {} duplicate\n",
                r.wrong_tick, r.unknown_robot, r.non_finite, r.duplicate
            ));
        }
        if self.interrupted {
            out.push_str(&format!("ipc: interrupted after {} ticks: the results are partial\n", self.ticks));
        }
        out
    }
}

/// What the world process reports at its end (bincode, on its stdout).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WorldReport {
    /// The trial's results as JSON (see [`super::control::Handoff`] for why JSON).
    pub results_json: String,
    /// Stopped early on request.
    pub interrupted: bool,
    /// Ticks simulated.
    pub ticks: u64,
    /// Wall seconds of the tick loop.
    pub wall_s: f64,
    /// Tick latency.
    pub latency: Latency,
    /// Observations written, per robot (each rings its agent's doorbell once).
    pub observations_sent: Vec<u64>,
    /// Stop requests written on the channels, summed (repeated
    /// every 20 ms until the agents are gone, so not a fixed number).
    pub stop_notifies: u64,
    /// Commands received (all, valid or not).
    pub commands_received: u64,
    /// Commands from agents declared dead.
    pub commands_from_dead: u64,
    /// Agents given up on.
    pub deaths: Vec<Death>,
    /// The world process's own figures.
    pub process: ProcessFigures,
    /// The run's shared memory at the end of the tick loop.
    pub shared_memory: SharedMemory,
}

/// What an agent process reports at its end (bincode, on its stdout).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentReport {
    /// Its robot.
    pub robot: u32,
    /// Commands queued (with the hello).
    pub commands_sent: u64,
    /// Rings of the world's doorbell.
    pub command_notifies: u64,
    /// Beacons written.
    pub beacons_sent: u64,
    /// Beacons received and accepted.
    pub beacons_received: u64,
    /// Beacons refused.
    pub beacons_rejected: PeerRejections,
    /// Behavioural windows written (AAPD runs).
    pub windows_sent: u64,
    /// Windows received and accepted.
    pub windows_received: u64,
    /// Windows refused.
    pub windows_rejected: PeerRejections,
    /// Beacons and windows of others handed to its agent (after the radio's filter).
    pub delivered: Deliveries,
    /// Peer boards it opened to read, start-up included.
    pub board_opens: u64,
    /// Of those, the boards it opened at start-up, before its first tick.
    pub board_opens_at_start_up: u64,
    /// The agent process's own figures.
    pub process: ProcessFigures,
}

/// Messages and bytes of one kind a gateway put on, or took from, its Zenoh link.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BridgeLoad {
    /// `observation`, `command`, `beacon`, `window`, `stop` or `exports` (which boards a
    /// domain sends out).
    pub kind: String,
    /// Messages.
    pub messages: u64,
    /// Their encoded bytes (Zenoh's own framing not counted).
    pub bytes: u64,
}

/// What a gateway process reports at its end (bincode, on its stdout).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GatewayReport {
    /// Its domain (0: the world's).
    pub domain: u32,
    /// The robots whose agents live in its domain.
    pub robots: u32,
    /// What it sent to the other domains, by kind.
    pub sent: Vec<BridgeLoad>,
    /// What it received from them, by kind.
    pub received: Vec<BridgeLoad>,
    /// The world's gateway only: per tick, from its first observation put on the link
    /// until the last command of the tick came back, over all other domains.
    pub round_trip: Option<Latency>,
    /// It lost its peer during the run (the world's gateway: some domain's).
    pub lost: bool,
    /// The process's own figures.
    pub process: ProcessFigures,
    /// A gateway on another host: the reports of the agents it started there.
    #[serde(default)]
    pub agents: Vec<AgentReport>,
    /// The world's gateway: the reports of the gateways on other hosts.
    #[serde(default)]
    pub remote: Vec<GatewayReport>,
}

/// Moves what the world's gateway carried from other hosts into the run's reports: the
/// agents' reports of their domains, and their gateways' own.
pub fn take_remote(agents: &mut Vec<AgentReport>, gateways: &mut Vec<GatewayReport>) {
    let mut remote = Vec::new();
    for g in gateways.iter_mut() {
        agents.append(&mut g.agents);
        remote.append(&mut g.remote);
    }
    for g in remote.iter_mut() {
        agents.append(&mut g.agents);
    }
    gateways.append(&mut remote);
}
