//! A grid point run split over several iceoryx2 domains: what its gateways carried,
//! against the load model of [`swarm_bridge::model`] (fed the radios of the in-process
//! run of the same trial), and the figures of the same trial in one domain beside it.

use serde::{Deserialize, Serialize};
use swarm_bridge::model::{bridged, loads, measured};
use swarm_bridge::wire::KINDS;
use swarm_orchestrator::ipc::domain::Domains;
use swarm_orchestrator::ipc::figures::{BridgeLoad, GatewayReport};
use swarm_protocol::{Radio, Scenario};

/// Messages and their encoded bytes (Zenoh's framing not counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Carried {
    /// Messages (frames).
    pub messages: u64,
    /// Their bytes.
    pub bytes: u64,
}

impl Carried {
    /// The loads of the kinds named in `kinds`, summed.
    fn of(loads: &[BridgeLoad], kinds: &[&str]) -> Self {
        loads.iter().filter(|l| kinds.contains(&l.kind.as_str())).fold(Self::default(), |a, l| Self {
            messages: a.messages + l.messages,
            bytes: a.bytes + l.bytes,
        })
    }
}

/// What one gateway sent and received, every kind together.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GatewayFigures {
    /// Its domain (0: the world's).
    pub domain: u32,
    /// The robots whose agents live in its domain.
    pub robots: u32,
    /// What it sent to the other domains.
    pub sent: Carried,
    /// What it received from them.
    pub received: Carried,
    /// It lost its peer during the run.
    pub lost: bool,
}

/// The same trial's one-domain run (same `N`, policy and seed), for the cost of the split.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OneDomain {
    /// Its simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Its tick latency, median (us).
    pub tick_p50_us: f64,
    /// Its tick latency, 99th percentile (us).
    pub tick_p99_us: f64,
}

/// The figures of a run split over domains that a one-domain run has not.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Split {
    /// Domains the robots were dealt over, round robin (robot `i` in domain `i mod K`).
    pub domains: u32,
    /// What the gateways sent, every kind, summed over the gateways.
    pub bridged: Carried,
    /// Of it, beacons and windows (the boards heard across a boundary).
    pub boards: Carried,
    /// Of it, observations and commands (every robot outside the world's domain, every tick).
    pub control: Carried,
    /// Bridged bytes per tick.
    pub bridged_bytes_per_tick: f64,
    /// What the load model predicts the gateways send, summed.
    pub model: Carried,
    /// The model's bytes per tick.
    pub model_bytes_per_tick: f64,
    /// Every kind's frames and bytes equal the model's.
    pub model_exact: bool,
    /// What differed, if anything.
    pub mismatch: String,
    /// Each gateway, by domain.
    pub gateways: Vec<GatewayFigures>,
    /// The same trial in one domain (absent if that run is not on record).
    pub one_domain: Option<OneDomain>,
    /// This run's tick latency median less the one-domain run's (us).
    pub added_tick_p50_us: Option<f64>,
}

/// The split figures of a run of `s` over `domains` whose gateways reported `gateways`,
/// every robot's radio of tick `t` being `radios[t]` (from the in-process run).
pub fn of(s: &Scenario, domains: &Domains, gateways: &[GatewayReport], radios: &[Vec<Radio>]) -> Split {
    let ticks = s.ticks().max(1) as f64;
    let model_frames = bridged(s, domains, |t| radios.get(t as usize).cloned().unwrap_or_default());
    let model_loads = loads(&model_frames);
    let sent: Vec<BridgeLoad> = model_loads
        .iter()
        .map(|m| {
            let of_kind = gateways.iter().flat_map(|g| &g.sent).filter(|l| l.kind == m.kind);
            let (messages, bytes) = of_kind.fold((0, 0), |a, l| (a.0 + l.messages, a.1 + l.bytes));
            BridgeLoad { kind: m.kind.clone(), messages, bytes }
        })
        .collect();
    let frames = measured(gateways);
    let mut mismatch: Vec<String> = model_loads
        .iter()
        .zip(&sent)
        .zip(frames)
        .filter(|((m, s), f)| m.messages != s.messages || m.bytes != s.bytes || *f != s.messages)
        .map(|((m, s), _)| {
            format!(
                "{} frames: model {} ({} B) measured {} ({} B)",
                m.kind, m.messages, m.bytes, s.messages, s.bytes
            )
        })
        .collect();
    if gateways.len() != domains.count as usize {
        mismatch.push(format!("{} gateway reports of {} domains", gateways.len(), domains.count));
    }
    let bridged = Carried::of(&sent, &KINDS);
    let model = Carried::of(&model_loads, &KINDS);
    let mut by_domain: Vec<GatewayFigures> = gateways
        .iter()
        .map(|g| GatewayFigures {
            domain: g.domain,
            robots: g.robots,
            sent: Carried::of(&g.sent, &KINDS),
            received: Carried::of(&g.received, &KINDS),
            lost: g.lost,
        })
        .collect();
    by_domain.sort_by_key(|g| g.domain);
    Split {
        domains: domains.count,
        bridged,
        boards: Carried::of(&sent, &["beacon", "window"]),
        control: Carried::of(&sent, &["observation", "command"]),
        bridged_bytes_per_tick: bridged.bytes as f64 / ticks,
        model,
        model_bytes_per_tick: model.bytes as f64 / ticks,
        model_exact: mismatch.is_empty(),
        mismatch: mismatch.join("; "),
        gateways: by_domain,
        one_domain: None,
        added_tick_p50_us: None,
    }
}
