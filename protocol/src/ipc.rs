//! What the processes of the multi-process (`ipc`) transport must agree on: service and
//! node names, event ids, run prefixes, and the bincode codec of the control plane.
//!
//! The hot path (observations, commands, beacons) travels as the fixed-size
//! [`crate::message`] types over iceoryx2; only the start-up hand-off and the end-of-run
//! reports travel on the control plane (the child's stdin and stdout), as length-prefixed
//! bincode frames.

use std::io::{Read, Write};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{RobotId, Scenario};

/// Observations, world to agent `robot`: one publish-subscribe and one event service per
/// robot (the two messaging patterns are separate services under one name).
pub fn observation_service(robot: RobotId) -> String {
    format!("swarm/obs/{robot}")
}

/// Commands of agent `robot` to the world: one publish-subscribe service per robot (one
/// connection per port: a subscriber's `receive` scans every connection it has, so one
/// shared service of N publishers would cost O(N^2) per tick).
pub fn command_service(robot: RobotId) -> String {
    format!("swarm/cmd/{robot}")
}

/// The world's wake-up: one event service every agent notifies after its command.
pub const COMMAND_EVENT: &str = "swarm/cmd";

/// Agent-to-agents messages of one kind (`beacon` now; the fault detector's behavioural
/// window later) from the senders of `group` (see [`peer_groups`]): every agent of the
/// group publishes on it, every agent subscribes to every group. No event service: a
/// peer message of tick `t` is always in shared memory before the world publishes the
/// observation of `t + 1`, which is the wake-up.
pub fn peer_service(kind: &str, group: usize) -> String {
    format!("swarm/peer/{kind}/{group}")
}

/// How `n` senders are split into peer services: `(groups, senders per group)`, about
/// `sqrt(n)` each; robot `r` publishes on group `r / senders_per_group`.
///
/// A subscriber's `receive` scans every connection it has from the first, so draining one
/// message from each of `k` publishers costs `k^2 / 2` checks: one service for all N
/// senders cost O(N^2) per agent and tick, one per sender cost N^2 service opens at start
/// (tens of seconds for N = 100). Groups of `sqrt(N)` cost `N sqrt(N) / 2` checks and
/// `sqrt(N)` opens per agent.
///
/// ```
/// use swarm_protocol::ipc::peer_groups;
/// assert_eq!(peer_groups(100), (10, 10));
/// assert_eq!(peer_groups(5), (2, 3));
/// assert_eq!(peer_groups(1), (1, 1));
/// ```
pub fn peer_groups(n: usize) -> (usize, usize) {
    let per = ((n as f64).sqrt().ceil() as usize).max(1);
    (n.div_ceil(per).max(1), per)
}

/// Agent-to-agents messages of one kind sent from arena cell `cell`, under `local`
/// exchange (see [`CellGrid`]): every agent in the cell publishes on it, every agent
/// within reach of the cell subscribes.
pub fn peer_cell_service(kind: &str, cell: usize) -> String {
    format!("swarm/peer/{kind}/cell/{cell}")
}

/// How far past `R_c` an agent subscribes, m: it subscribes at tick `t - 1` for what is
/// sent at `t`, robots move at most `v_max / tick_hz` (3.7 cm) per tick, and a sender
/// keeps publishing on a cell it has just left for up to [`CELL_HYSTERESIS_M`]; a metre
/// covers both with room for contact pushes.
pub const CELL_MARGIN_M: f64 = 1.0;

/// A sender keeps publishing on its cell until it is this far outside it, m: a robot
/// waiting on a cell border would otherwise switch services every tick.
pub const CELL_HYSTERESIS_M: f64 = 0.5;

/// The arena cut into square cells for routing `local` exchange: a robot publishes on
/// the service of the cell it is in and subscribes to the cells within
/// `R_c + CELL_MARGIN_M` of it, so it drains only what its neighbourhood sent.
///
/// ```
/// use swarm_protocol::ipc::CellGrid;
/// use swarm_protocol::{Exchange, Scenario};
/// let mut s = Scenario::default();
/// assert!(CellGrid::of(&s).is_none()); // global exchange broadcasts
/// s.communication.exchange = Exchange::Local;
/// s.communication.range_m = 2.0;
/// let g = CellGrid::of(&s).unwrap();
/// assert_eq!((g.cols, g.rows), (4, 4)); // 3 m cells over 10 m
/// assert_eq!(g.cell_of(9.9, 0.1), 3);
/// assert_eq!(g.cells_near(0.5, 0.5, 1.0), vec![0]);
/// assert_eq!(g.cells_near(2.9, 0.5, 1.0).len(), 2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellGrid {
    /// Cells across (x).
    pub cols: usize,
    /// Cells up (y).
    pub rows: usize,
    /// Side of a cell, m.
    pub size: f64,
    /// How far from a robot the cells it subscribes to may be: `R_c + CELL_MARGIN_M`.
    pub reach: f64,
    /// Height of the base strip, m (robots start, and replacements appear, there).
    pub base_height: f64,
}

impl CellGrid {
    /// At most this many cells a side: cells are never smaller than the arena over 32.
    pub const MAX_SIDE: usize = 32;

    /// The grid of `s`, `None` under global exchange.
    pub fn of(s: &Scenario) -> Option<Self> {
        if s.communication.exchange != crate::Exchange::Local {
            return None;
        }
        let (w, h) = (s.arena.width * s.arena.scale, s.arena.height * s.arena.scale);
        let reach = s.communication.range_m + CELL_MARGIN_M;
        let size = reach.max(w.max(h) / Self::MAX_SIDE as f64);
        let side = |len: f64| ((len / size).ceil() as usize).clamp(1, Self::MAX_SIDE);
        Some(Self {
            cols: side(w),
            rows: side(h),
            size,
            reach,
            base_height: s.arena.base_height * s.arena.scale,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cols * self.rows
    }

    /// Always false (a grid has a cell).
    pub fn is_empty(&self) -> bool {
        false
    }

    fn col(&self, x: f64) -> usize {
        ((x / self.size).floor().max(0.0) as usize).min(self.cols - 1)
    }

    fn row(&self, y: f64) -> usize {
        ((y / self.size).floor().max(0.0) as usize).min(self.rows - 1)
    }

    /// The cell of the point `(x, y)` (clamped into the grid).
    pub fn cell_of(&self, x: f64, y: f64) -> usize {
        self.row(y) * self.cols + self.col(x)
    }

    /// Distance from `(x, y)` to the square of `cell`, m (0 inside it).
    pub fn distance_to(&self, cell: usize, x: f64, y: f64) -> f64 {
        let (x0, y0) = ((cell % self.cols) as f64 * self.size, (cell / self.cols) as f64 * self.size);
        let dx = (x0 - x).max(0.0).max(x - (x0 + self.size));
        let dy = (y0 - y).max(0.0).max(y - (y0 + self.size));
        (dx * dx + dy * dy).sqrt()
    }

    /// The cell a sender at `(x, y)` publishes on, having published on `current`: it stays
    /// until it is [`CELL_HYSTERESIS_M`] outside it.
    pub fn sending_cell(&self, current: Option<usize>, x: f64, y: f64) -> usize {
        match current {
            Some(c) if c < self.len() && self.distance_to(c, x, y) <= CELL_HYSTERESIS_M => c,
            _ => self.cell_of(x, y),
        }
    }

    /// The cells whose square lies within `r` of `(x, y)`, in index order.
    pub fn cells_near(&self, x: f64, y: f64, r: f64) -> Vec<usize> {
        let mut out = Vec::new();
        let (c0, c1) = (self.col(x - r), self.col(x + r));
        let (r0, r1) = (self.row(y - r), self.row(y + r));
        for row in r0..=r1 {
            for col in c0..=c1 {
                if self.distance_to(row * self.cols + col, x, y) <= r {
                    out.push(row * self.cols + col);
                }
            }
        }
        out
    }

    /// The cells a robot subscribes to at `pose` (`x`, `y`): those within [`Self::reach`];
    /// for a robot not in the arena (a waiting replacement, or before its first
    /// observation), every cell within reach of the base, where it will appear.
    pub fn subscribed(&self, pose: Option<[f64; 2]>) -> Vec<usize> {
        match pose {
            Some([x, y]) if self.contains(x, y) => self.cells_near(x, y, self.reach),
            _ => {
                let top = self.row(self.base_height + self.reach);
                (0..=top).flat_map(|r| (0..self.cols).map(move |c| r * self.cols + c)).collect()
            }
        }
    }

    /// The cells a robot at `pose` keeps subscriptions to once it has them: those within
    /// `reach + CELL_MARGIN_M` (hysteresis; see [`Self::subscribed`] for one not in the
    /// arena).
    pub fn kept(&self, pose: Option<[f64; 2]>) -> Vec<usize> {
        match pose {
            Some([x, y]) if self.contains(x, y) => self.cells_near(x, y, self.reach + CELL_MARGIN_M),
            _ => self.subscribed(pose),
        }
    }

    /// True if `(x, y)` is inside the grid's rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x.is_finite()
            && y.is_finite()
            && (0.0..=self.cols as f64 * self.size).contains(&x)
            && (0.0..=self.rows as f64 * self.size).contains(&y)
    }
}

/// The peer-message kind of [`crate::Beacon`].
pub const BEACON_KIND: &str = "beacon";
/// The peer-message kind of [`crate::BehaviouralWindow`] (AAPD runs only).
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
/// use swarm_protocol::ipc::{agent_node, robot_of_node};
/// assert_eq!(robot_of_node(&agent_node(17)), Some(17));
/// assert_eq!(robot_of_node("world"), None);
/// ```
pub fn robot_of_node(name: &str) -> Option<RobotId> {
    name.strip_prefix("agent-")?.parse().ok()
}

/// Event ids. Events are wake-ups only; the data always travels by publish-subscribe.
pub mod event {
    /// New data on the paired publish-subscribe service.
    pub const DATA: usize = 1;
    /// The world asks the agent to exit (on an observation event service).
    pub const STOP: usize = 2;
    /// Emitted by iceoryx2 to a service's listeners when a dead notifier was cleaned up.
    pub const NOTIFIER_DEAD: usize = 3;
    /// The world lets an agent that re-subscribed (see
    /// [`super::RESUBSCRIBED_TICK`]) go on with its tick (on an observation event service).
    pub const GO: usize = 4;
    /// The largest event id in use (the services' `event_id_max_value`).
    pub const MAX: usize = 4;
}

/// The `tick` of the hello command an agent sends once all its ports exist (with
/// history 0, anything published before the world's subscriber connects would be lost,
/// so the world starts tick 0 only after every hello).
pub const HELLO_TICK: u64 = u64::MAX;

/// The `tick` of the command an agent sends, under `local` exchange, once it has
/// re-subscribed after an observation with [`crate::message::obs_flags::RESET`]: a
/// repaired robot, or a replacement that appeared elsewhere in one tick. The agent then
/// waits for [`event::GO`]: the world sends it once every such agent has re-subscribed,
/// and publishes the other robots' observations of the tick only then, so that no
/// message of the tick goes out before the new subscriptions exist.
pub const RESUBSCRIBED_TICK: u64 = u64::MAX - 1;

/// The iceoryx2 prefix of a run: every shared-memory segment, socket and file of the run
/// starts with it, so two runs never see each other.
pub fn run_prefix(run_id: &str) -> String {
    format!("sw_{run_id}_")
}

/// The start-up hand-off the orchestrator writes to a world or agent process's stdin.
///
/// The scenario travels as JSON text inside the bincode frame: its `FaultModel` is an
/// internally tagged enum, which bincode's serde path cannot decode (it is not
/// self-describing). JSON round-trips every `f64` exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Handoff {
    /// The run id (see [`run_prefix`]).
    pub run_id: String,
    /// The trial seed.
    pub seed: u64,
    /// The scenario, as JSON.
    pub scenario_json: String,
    /// Wall-clock milliseconds after which an agent that has not answered is dead.
    pub agent_timeout_ms: u64,
    /// Test hook: at this tick every agent also sends malformed messages (0 = never).
    pub inject_bad_at_tick: u64,
    /// The world runs at most this many times real time (0 = as fast as it can).
    pub max_speed: f64,
    /// Under `local` exchange, every robot's position at tick 0 (the world is
    /// deterministic, so the orchestrator knows them): an agent subscribes to the cells
    /// around its own before its first observation. Empty under `global`.
    pub initial_positions: Vec<[f64; 2]>,
}

impl Handoff {
    /// A hand-off for `scenario`.
    pub fn new(run_id: &str, seed: u64, scenario: &Scenario, agent_timeout_ms: u64) -> Self {
        Self {
            run_id: run_id.to_string(),
            seed,
            scenario_json: serde_json::to_string(scenario).expect("scenario serialises"),
            agent_timeout_ms,
            inject_bad_at_tick: 0,
            max_speed: 0.0,
            initial_positions: Vec::new(),
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> Result<Scenario, String> {
        serde_json::from_str(&self.scenario_json).map_err(|e| format!("bad scenario in hand-off: {e}"))
    }
}

/// The byte the orchestrator writes to the world's stdin to ask for a graceful stop.
pub const STOP_BYTE: u8 = b'S';

fn config() -> bincode::config::Configuration {
    bincode::config::standard()
}

/// Writes `value` as one frame: a little-endian `u32` length, then its bincode bytes.
pub fn write_frame<T: Serialize>(w: &mut impl Write, value: &T) -> std::io::Result<()> {
    let bytes = bincode::serde::encode_to_vec(value, config()).map_err(std::io::Error::other)?;
    let len = u32::try_from(bytes.len()).map_err(std::io::Error::other)?;
    w.write_all(&len.to_le_bytes())?;
    w.write_all(&bytes)?;
    w.flush()
}

/// Reads one frame written by [`write_frame`].
pub fn read_frame<T: DeserializeOwned>(r: &mut impl Read) -> std::io::Result<T> {
    let mut len = [0u8; 4];
    r.read_exact(&mut len)?;
    let mut bytes = vec![0u8; u32::from_le_bytes(len) as usize];
    r.read_exact(&mut bytes)?;
    let (v, _) = bincode::serde::decode_from_slice(&bytes, config()).map_err(std::io::Error::other)?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use iceoryx2::prelude::ZeroCopySend;

    #[test]
    fn handoff_round_trips_through_a_frame() {
        let mut s = Scenario::default();
        s.trial.duration_s = 0.1 + 0.2;
        s.degradation.faults = crate::FaultModel::Motor { share: 0.4, p: 0.33 };
        let h = Handoff::new("r1", 9, &s, 2000);
        let mut buf = Vec::new();
        write_frame(&mut buf, &h).unwrap();
        let back: Handoff = read_frame(&mut buf.as_slice()).unwrap();
        assert_eq!(back, h);
        assert_eq!(back.scenario().unwrap(), s);
    }

    #[test]
    fn a_robots_cells_cover_every_sender_it_can_hear_next_tick() {
        // Subscriptions made at t - 1 around A must hold the cell of every B that sends
        // at t from within R_c plus three ticks' moves of A's position at t - 1.
        let mut s = Scenario::default();
        s.communication.exchange = crate::Exchange::Local;
        s.arena.scale = 3.0;
        for range in [0.5, 2.0, 5.0, 40.0] {
            s.communication.range_m = range;
            let g = CellGrid::of(&s).unwrap();
            let step = 0.11;
            let mut k = 0u32;
            for i in 0..60 {
                for j in 0..60 {
                    let (ax, ay) = (i as f64 * 0.5 + 0.01, j as f64 * 0.5 + 0.01);
                    let near = g.subscribed(Some([ax, ay]));
                    let kept = g.kept(Some([ax, ay]));
                    assert!(near.iter().all(|c| kept.contains(c)));
                    for d in 0..16 {
                        k += 1;
                        let phi = d as f64 * std::f64::consts::TAU / 16.0 + (k % 7) as f64 * 0.1;
                        let r = (range + step) * ((k % 5) as f64 / 4.0);
                        let (bx, by) = (ax + r * phi.cos(), ay + r * phi.sin());
                        if g.contains(bx, by) {
                            assert!(
                                near.contains(&g.cell_of(bx, by)),
                                "R_c {range}: A ({ax}, {ay}) B ({bx}, {by})"
                            );
                        }
                    }
                }
            }
            // robots not in the arena listen on every cell within reach of the base
            let waiting = g.subscribed(None);
            assert!(waiting.contains(&g.cell_of(29.0, s.arena.base_height * 3.0 + range)));
        }
    }

    #[test]
    fn wire_types_have_stable_names() {
        // The names iceoryx2 compares when a service is opened: moving a type must not
        // silently make the world and the agents incompatible.
        unsafe {
            assert_eq!(<crate::Observation as ZeroCopySend>::type_name(), "swarm.Observation.v2");
            assert_eq!(<crate::Command as ZeroCopySend>::type_name(), "swarm.Command.v1");
            assert_eq!(<crate::Beacon as ZeroCopySend>::type_name(), "swarm.Beacon.v1");
        }
    }
}
