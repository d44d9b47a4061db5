//! One point of the scaling grid: a trial of `N` robots over one transport and exchange
//! policy, reduced to the figures the study plots, with the analytic model's counts
//! beside the measured ones.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use swarm_protocol::{Exchange, Scenario};

use super::model::{run_model, Hearing, RunModel};
use super::split::{self, OneDomain, Split};
use swarm_orchestrator::ipc::{launcher, names, IpcOptions};
use swarm_orchestrator::trial::TrialError;
use swarm_orchestrator::Simulation;
use swarm_orchestrator::Transport;

/// What one trial of the grid measured. Figures a transport cannot measure are `None`
/// (an in-process run has no wake-ups, processes or shared memory).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Robots.
    pub n: u32,
    /// The transport.
    pub transport: Transport,
    /// `global` or `local`.
    pub exchange: String,
    /// `R_c`, m (local only).
    pub range_m: Option<f64>,
    /// The arena's scale factor.
    pub arena_scale: f64,
    /// Seed.
    pub seed: u64,
    /// Ticks simulated.
    pub ticks: u64,
    /// Wall seconds of the tick loop.
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Tick latency, wall, median and 99th percentile (us).
    pub tick_p50_us: f64,
    /// See `tick_p50_us`.
    pub tick_p99_us: f64,
    /// Wake-ups of all processes per tick (ipc).
    pub wakeups_per_tick: Option<f64>,
    /// Samples published per tick, all services (ipc).
    pub messages_per_tick: Option<f64>,
    /// Payload bytes published per tick per robot, all services (ipc).
    pub published_bytes_per_tick_per_robot: Option<f64>,
    /// Beacon and window bytes handed to a robot per tick (what it hears).
    pub delivered_bytes_per_tick_per_robot: f64,
    /// Others a robot hears per tick, mean (the world's radio marks).
    pub neighbours: f64,
    /// CPU microseconds per agent per tick in the tick loop, start-up excluded (ipc).
    pub cpu_per_agent_per_tick_us: Option<f64>,
    /// CPU seconds of an agent's start-up (opening its services), mean (ipc).
    pub agent_startup_cpu_s: Option<f64>,
    /// CPU seconds of the world process (ipc).
    pub world_cpu_s: Option<f64>,
    /// Peak RSS of an agent process, mean, MB (ipc).
    pub agent_rss_mb: Option<f64>,
    /// Shared memory iceoryx2 reserved, MB (ipc).
    pub shm_reserved_mb: Option<f64>,
    /// Shared memory actually touched, MB (ipc).
    pub shm_touched_mb: Option<f64>,
    /// Window matches `m(p, W)` per robot per population update (AAPD).
    pub matches_per_update: f64,
    /// Others' windows in the suppression term per robot per update (AAPD).
    pub suppressors_per_update: f64,
    /// Wall microseconds of an agent's step on an update tick (AAPD; timed in an
    /// in-process run of the same trial, for either transport).
    pub update_step_us: Option<f64>,
    /// Agents the world gave up on (ipc).
    pub deaths: usize,
    /// The model's counts equal the measured ones (ipc; inproc counts deliveries only).
    pub model_exact: bool,
    /// The ipc trial's results equal the in-process trial's, byte for byte (ipc only).
    #[serde(default)]
    pub equals_inproc: Option<bool>,
    /// What differed, if anything.
    pub model_mismatch: String,
    /// A run split over domains: its gateways' figures (absent for one domain, so a
    /// one-domain point reads and writes as it always has).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<Split>,
}

impl Point {
    /// Sets, on a split point, the figures of `one`, the same trial in one domain.
    pub fn beside(&mut self, one: &Point) {
        let (p50, rtf, p99) = (self.tick_p50_us, one.real_time_factor, one.tick_p99_us);
        if let Some(s) = self.split.as_mut() {
            s.one_domain =
                Some(OneDomain { real_time_factor: rtf, tick_p50_us: one.tick_p50_us, tick_p99_us: p99 });
            s.added_tick_p50_us = Some(p50 - one.tick_p50_us);
        }
    }
}

/// An in-process run of `s`: the world's radio marks per tick, what the agents'
/// detectors counted, the wall time of every tick, and the run's own figures.
struct InprocRun {
    hearing: Hearing,
    matches_per_update: f64,
    suppressors_per_update: f64,
    tick_ns: Vec<u64>,
    figures: swarm_orchestrator::inproc::InprocFigures,
    /// The trial's results JSON.
    results_json: String,
    /// Every robot's radio at every tick (kept for a split run's load model only).
    radios: Vec<Vec<swarm_protocol::Radio>>,
}

fn inproc_run(s: &Scenario, seed: u64, keep_radios: bool) -> Result<InprocRun, TrialError> {
    let mut det = (0u64, 0u64, 0u64);
    let mut tick_ns = Vec::with_capacity(s.ticks() as usize);
    let mut last = Instant::now();
    let mut radios = Vec::new();
    let mut sim = Simulation::new(s, seed).map_err(TrialError::World)?;
    sim.keep_observations(keep_radios);
    while !sim.is_done() {
        if keep_radios {
            radios.push(sim.world().observations().iter().map(|o| o.radio).collect());
        }
        sim.step();
        let now = Instant::now();
        tick_ns.push((now - last).as_nanos() as u64);
        last = now;
        det = sim.controllers().filter_map(|a| a.detector()).fold((0, 0, 0), |d, x| {
            (d.0 + x.window_matches(), d.1 + x.suppressing_windows(), d.2 + x.updates())
        });
    }
    let figures = sim.figures();
    let per = |v: u64| if det.2 == 0 { 0.0 } else { v as f64 / det.2 as f64 };
    Ok(InprocRun {
        hearing: Hearing { others_heard: figures.others_heard.clone() },
        matches_per_update: per(det.0),
        suppressors_per_update: per(det.1),
        tick_ns,
        figures,
        results_json: sim.finish().to_json(),
        radios,
    })
}

/// Why a point has no figures.
#[derive(Debug)]
pub enum MeasureError {
    /// The trial could not run.
    Trial(TrialError),
    /// Ctrl-C (or SIGTERM) stopped the ipc trial: its figures are partial, and the study
    /// stops.
    Interrupted,
}

impl std::fmt::Display for MeasureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeasureError::Trial(e) => e.fmt(f),
            MeasureError::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for MeasureError {}

impl From<TrialError> for MeasureError {
    fn from(e: TrialError) -> Self {
        MeasureError::Trial(e)
    }
}

/// One ipc trial; stopped before its first tick (no results) it is the study's interruption.
fn run_ipc(s: &Scenario, seed: u64, ipc: &IpcOptions) -> Result<swarm_orchestrator::RunReport, MeasureError> {
    match launcher::run(s, seed, ipc) {
        Err(swarm_orchestrator::ipc::IpcError::Interrupted { .. }) => Err(MeasureError::Interrupted),
        r => Ok(r.map_err(TrialError::Ipc)?),
    }
}

/// Runs one point: over ipc split as `ipc.domains` says (more than one domain: the
/// gateways' figures in [`Point::split`], their frames checked against the load model).
pub fn measure(
    s: &Scenario,
    seed: u64,
    transport: Transport,
    ipc: &IpcOptions,
) -> Result<Point, MeasureError> {
    let n = s.trial.robots as u64;
    let split = ipc.domains.as_ref().filter(|d| d.count > 1 && transport == Transport::Ipc);
    let mut run = inproc_run(s, seed, split.is_some())?;
    let model = run_model(s, &run.hearing);
    let mut p = Point {
        n: s.trial.robots,
        transport,
        exchange: match s.communication.exchange {
            Exchange::Global => "global".into(),
            Exchange::Local => "local".into(),
        },
        range_m: (s.communication.exchange == Exchange::Local).then_some(s.communication.range_m),
        arena_scale: s.arena.scale,
        seed,
        ticks: s.ticks(),
        neighbours: run.hearing.mean_neighbours(n),
        matches_per_update: run.matches_per_update,
        suppressors_per_update: run.suppressors_per_update,
        // the detector's compute is the same in either transport; timed in one thread
        update_step_us: (run.figures.update_steps > 0)
            .then(|| run.figures.update_step_ns as f64 / run.figures.update_steps as f64 / 1e3),
        ..Point::default()
    };
    match transport {
        Transport::Inproc => {
            let f = &run.figures;
            // the first sample also holds building the world and the agents
            let skip = 1.min(run.tick_ns.len());
            let l = swarm_orchestrator::ipc::figures::Latency::of(&mut run.tick_ns[skip..]);
            p.wall_s = f.wall_s;
            p.real_time_factor = s.trial.duration_s / f.wall_s.max(1e-9);
            (p.tick_p50_us, p.tick_p99_us) = (l.p50_us, l.p99_us);
            p.delivered_bytes_per_tick_per_robot = per_robot_tick(s, delivered_bytes(&f.delivered));
            let mismatch = compare_deliveries(&model, &f.delivered);
            p.model_exact = mismatch.is_empty();
            p.model_mismatch = mismatch;
        }
        Transport::Ipc => {
            let out = run_ipc(s, seed, ipc)?;
            p.equals_inproc = Some(out.results.to_json() == run.results_json);
            let c = out.communication.expect("an ipc run reports its communication");
            if c.interrupted {
                return Err(MeasureError::Interrupted);
            }
            ipc_figures(&mut p, s, &c);
            let mut mismatch = compare_ipc(&model, &c);
            if let Some(d) = split {
                let sp = split::of(s, d, &c.gateways, &run.radios);
                if !sp.model_exact {
                    mismatch +=
                        &format!("{}gateways: {}", if mismatch.is_empty() { "" } else { "; " }, sp.mismatch);
                }
                p.split = Some(sp);
            }
            p.model_exact = mismatch.is_empty();
            p.model_mismatch = mismatch;
        }
    }
    Ok(p)
}

/// `v` per robot and tick of `s`.
fn per_robot_tick(s: &Scenario, v: u64) -> f64 {
    v as f64 / (s.trial.robots as u64 * s.ticks()).max(1) as f64
}

/// The figures of an ipc run's `communication` section the study keeps.
fn ipc_figures(p: &mut Point, s: &Scenario, c: &swarm_orchestrator::ipc::Communication) {
    p.wall_s = c.wall_s;
    p.real_time_factor = c.real_time_factor;
    (p.tick_p50_us, p.tick_p99_us) = (c.tick_latency.p50_us, c.tick_latency.p99_us);
    p.wakeups_per_tick = Some(c.wakeups.per_tick);
    let channels = c.services.iter().filter(|x| x.pattern == names::CHANNEL_PATTERN);
    let (msgs, bytes) = channels.fold((0, 0), |a, x| (a.0 + x.messages, a.1 + x.bytes));
    p.messages_per_tick = Some(msgs as f64 / c.ticks.max(1) as f64);
    p.published_bytes_per_tick_per_robot = Some(per_robot_tick(s, bytes));
    p.delivered_bytes_per_tick_per_robot = per_robot_tick(s, delivered_bytes(&c.delivered));
    let agents: Vec<_> = c.processes.iter().filter(|x| x.role.starts_with("agent")).collect();
    let mean = |f: &dyn Fn(&swarm_orchestrator::ipc::figures::ProcessFigures) -> f64| {
        agents.iter().map(|a| f(a)).sum::<f64>() / agents.len().max(1) as f64
    };
    p.cpu_per_agent_per_tick_us = Some(mean(&|a| a.cpu_s - a.startup_cpu_s) / c.ticks.max(1) as f64 * 1e6);
    p.agent_startup_cpu_s = Some(mean(&|a| a.startup_cpu_s));
    p.agent_rss_mb = Some(mean(&|a| a.peak_rss_kb as f64) / 1024.0);
    p.world_cpu_s = c.processes.iter().find(|x| x.role == "world").map(|w| w.cpu_s);
    p.shm_reserved_mb = Some(c.shared_memory.allocated_bytes as f64 / 1e6);
    p.shm_touched_mb = Some(c.shared_memory.resident_bytes as f64 / 1e6);
    p.deaths = c.deaths.len();
}

fn delivered_bytes(d: &swarm_protocol::radio::Deliveries) -> u64 {
    use std::mem::size_of;
    d.beacons * size_of::<swarm_protocol::Beacon>() as u64
        + d.windows * size_of::<swarm_protocol::BehaviouralWindow>() as u64
}

fn compare_deliveries(m: &RunModel, d: &swarm_protocol::radio::Deliveries) -> String {
    let mut out = Vec::new();
    if m.beacons_delivered.messages != d.beacons {
        out.push(format!("beacons delivered: model {} measured {}", m.beacons_delivered.messages, d.beacons));
    }
    if m.windows_delivered.messages != d.windows {
        out.push(format!("windows delivered: model {} measured {}", m.windows_delivered.messages, d.windows));
    }
    out.join("; ")
}

/// Every count of the ipc run's `communication` section the model predicts, compared.
pub fn compare_ipc(m: &RunModel, c: &swarm_orchestrator::ipc::Communication) -> String {
    let sum = |prefix: &str, pattern: &str| {
        c.services.iter().filter(|x| x.pattern == pattern && x.service.starts_with(prefix)).fold(
            super::model::Load::default(),
            |a, x| super::model::Load { messages: a.messages + x.messages, bytes: a.bytes + x.bytes },
        )
    };

    let checks = [
        ("observations", m.observations, sum("swarm/obs/", names::CHANNEL_PATTERN)),
        ("commands", m.commands, sum("swarm/cmd/", names::CHANNEL_PATTERN)),
        ("beacons", m.beacons, sum(&names::peer_board_load(names::BEACON_KIND), names::BOARD_PATTERN)),
        ("windows", m.windows, sum(&names::peer_board_load(names::WINDOW_KIND), names::BOARD_PATTERN)),
    ];
    let mut out: Vec<String> = checks
        .iter()
        .filter(|(_, a, b)| a != b)
        .map(|(what, a, b)| format!("{what}: model {a:?} measured {b:?}"))
        .collect();
    let events = [
        ("observation events", m.observation_events, sum("swarm/obs/", names::DOORBELL_PATTERN).messages),
        ("command events", m.command_events, sum(names::COMMAND_EVENT, names::DOORBELL_PATTERN).messages),
    ];
    out.extend(
        events.iter().filter(|(_, a, b)| a != b).map(|(w, a, b)| format!("{w}: model {a} measured {b}")),
    );
    let d = compare_deliveries(m, &c.delivered);
    if !d.is_empty() {
        out.push(d);
    }
    out.join("; ")
}
