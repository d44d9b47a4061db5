//! The analytic model of the communication load: messages and bytes from the message
//! sizes and the tick protocol alone, to print beside what a run measured.
//!
//! Per tick, the world publishes one [`Observation`] per robot and every agent one
//! [`Command`] and one [`Beacon`]; every `U` ticks (the detector's update period, 50 s)
//! every agent also publishes its [`BehaviouralWindow`] `W_j`. A robot's beacon and
//! window of tick `t` are handed, at `t + 1`, to every robot that hears it: `N - 1` of
//! them under `global` exchange, the robot's radio neighbourhood under `local`. So what
//! a robot *sends* per tick is constant in `N`, and what it is *handed* grows with `N`
//! (global) or with its neighbourhood (local).

use std::mem::size_of;

use swarm_protocol::scenario::DetectorKind;
use swarm_protocol::{Beacon, BehaviouralWindow, Command, Observation, Scenario};

/// Messages and payload bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Load {
    /// Messages (samples).
    pub messages: u64,
    /// Payload bytes.
    pub bytes: u64,
}

impl Load {
    fn of<T>(messages: u64) -> Self {
        Self { messages, bytes: messages * size_of::<T>() as u64 }
    }
}

/// Whole-run totals the protocol implies for a run of `N` robots over `T` ticks in
/// which no agent dies and no detector is reset (no repair, no replacement).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RunModel {
    /// Observations published by the world: `N T`.
    pub observations: Load,
    /// Data notifications on the observation event services: `N T`.
    pub observation_events: u64,
    /// Commands published, with each agent's hello: `N (T + 1)`.
    pub commands: Load,
    /// Notifications of the world's command event: `N (T + 1)`.
    pub command_events: u64,
    /// Beacons published: `N T`.
    pub beacons: Load,
    /// Windows published: `N` per round (AAPD only).
    pub windows: Load,
    /// Beacons handed to other agents: `sum over t in 0..T-1 of sum_i |H_i(t)|`, `H_i(t)`
    /// the others robot `i`'s radio reaches at `t` (`N - 1` each under global): a beacon
    /// sent at `t` is read at `t + 1`, so the last tick's are never handed over.
    pub beacons_delivered: Load,
    /// Windows handed to other agents: the same sum over the ticks windows are sent at.
    pub windows_delivered: Load,
}

pub use swarm_bridge::model::window_ticks;

/// Whose radio reached whom over a run, as the world marked it
/// ([`swarm_protocol::radio`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hearing {
    /// `sum_i |H_i(t)|` for every tick `t` (others only).
    pub others_heard: Vec<u64>,
}

impl Hearing {
    /// Everyone hears everyone (`global`): `N (N - 1)` per tick.
    pub fn global(n: u64, ticks: u64) -> Self {
        Self { others_heard: vec![n * n.saturating_sub(1); ticks as usize] }
    }

    /// Mean others reached per robot and tick.
    pub fn mean_neighbours(&self, n: u64) -> f64 {
        let t = self.others_heard.len();
        if t == 0 || n == 0 {
            return 0.0;
        }
        self.others_heard.iter().sum::<u64>() as f64 / (t as f64 * n as f64)
    }
}

/// The model of a run of `s` with the world's `hearing`.
///
/// ```
/// use swarm_studies::scale::model::{run_model, Hearing};
/// use swarm_protocol::Scenario;
/// let mut s = Scenario::default();
/// s.trial.robots = 4;
/// s.trial.duration_s = 10.0; // 60 ticks
/// let m = run_model(&s, &Hearing::global(4, 60));
/// assert_eq!(m.beacons.messages, 4 * 60);
/// assert_eq!(m.beacons_delivered.messages, 4 * 3 * 59);
/// assert_eq!(m.commands.messages, 4 * 61);
/// ```
pub fn run_model(s: &Scenario, hearing: &Hearing) -> RunModel {
    let n = s.trial.robots as u64;
    let t = s.ticks();
    let rounds = window_ticks(s);
    let heard_at = |tick: u64| hearing.others_heard.get(tick as usize).copied().unwrap_or(0);
    RunModel {
        observations: Load::of::<Observation>(n * t),
        observation_events: n * t,
        commands: Load::of::<Command>(n * (t + 1)),
        command_events: n * (t + 1),
        beacons: Load::of::<Beacon>(n * t),
        windows: Load::of::<BehaviouralWindow>(n * rounds.len() as u64),
        beacons_delivered: Load::of::<Beacon>((0..t.saturating_sub(1)).map(heard_at).sum()),
        windows_delivered: Load::of::<BehaviouralWindow>(
            rounds.iter().filter(|&&r| r + 1 < t).map(|&r| heard_at(r)).sum(),
        ),
    }
}

/// Steady-state load per robot: per tick, and per detector round of `U` ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PerRobot {
    /// Bytes it publishes per tick: its command and beacon, plus `1 / U` of a window.
    pub sent_bytes_per_tick: f64,
    /// Bytes it is handed per tick: `k` beacons plus `k / U` windows, `k` the robots it
    /// hears.
    pub delivered_bytes_per_tick: f64,
    /// Messages it is handed per tick.
    pub delivered_messages_per_tick: f64,
    /// Bytes it publishes per round (`U` commands, beacons and one window).
    pub sent_bytes_per_round: f64,
    /// Bytes it is handed per round (`U k` beacons and `k` windows).
    pub delivered_bytes_per_round: f64,
    /// Bytes the world publishes to it per tick (its observation).
    pub observation_bytes_per_tick: f64,
    /// Samples published on its behalf per tick: its observation, command and beacon,
    /// plus `1 / U` of a window.
    pub sent_messages_per_tick: f64,
}

/// The steady-state per-robot load of `s` when each robot hears `k` others.
///
/// ```
/// use swarm_studies::scale::model::per_robot;
/// use swarm_protocol::{scenario::DetectorKind, Scenario};
/// let mut s = Scenario::default();
/// s.detector.kind = DetectorKind::Aapd;
/// let a = per_robot(&s, 9.0);
/// let b = per_robot(&s, 19.0);
/// assert!(b.delivered_bytes_per_tick > 2.0 * a.delivered_bytes_per_tick);
/// assert_eq!(a.sent_bytes_per_tick, b.sent_bytes_per_tick);
/// ```
pub fn per_robot(s: &Scenario, k: f64) -> PerRobot {
    let u = s.ticks_in(s.detector.update_every_s).max(1) as f64;
    let window =
        if s.detector.kind == DetectorKind::Aapd { size_of::<BehaviouralWindow>() as f64 } else { 0.0 };
    let (cmd, beacon) = (size_of::<Command>() as f64, size_of::<Beacon>() as f64);
    PerRobot {
        sent_bytes_per_tick: cmd + beacon + window / u,
        delivered_bytes_per_tick: k * (beacon + window / u),
        delivered_messages_per_tick: k * (1.0 + if window > 0.0 { 1.0 / u } else { 0.0 }),
        sent_bytes_per_round: u * (cmd + beacon) + window,
        delivered_bytes_per_round: k * (u * beacon + window),
        observation_bytes_per_tick: size_of::<Observation>() as f64,
        sent_messages_per_tick: 3.0 + if window > 0.0 { 1.0 / u } else { 0.0 },
    }
}

/// The neighbourhood a uniform spread predicts: the `N - 1` others times the share of
/// the arena's area `A` within `R_c` (edges ignored), at most `N - 1`.
pub fn predicted_neighbours(n: u64, range_m: f64, area_m2: f64) -> f64 {
    let others = n.saturating_sub(1) as f64;
    others * (std::f64::consts::PI * range_m * range_m / area_m2).min(1.0)
}
