//! The trade-off of the window-exchange policies: for `global` and `local` at each `R_c`,
//! and for each suppression variant, on the same seeds, the AAPD detector's deltas at
//! detection, its false detections, the foraging it leaves with `T_P`, and the load of the
//! exchange.
//!
//! Trials run through the campaign runner (resumable CSV, every core, a failed trial
//! reported and the others kept).

use std::path::Path;

use serde::{Deserialize, Serialize};
use swarm_protocol::scenario::{DetectorKind, FaultModel, ResolutionPolicy, Suppression};
use swarm_protocol::{Exchange, Scenario};

use super::measure::{measure, MeasureError};
use crate::campaign::experiments::Job;
use crate::campaign::runner;
use crate::campaign::stats::{summary, Summary};
use crate::campaign::store::{self, Rows, StoreError};
use swarm_orchestrator::ipc::IpcOptions;
use swarm_orchestrator::results::median;
use swarm_orchestrator::{RunOptions, Transport};

/// A window-exchange policy of the study.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Policy {
    /// `global` or `local`.
    pub exchange: Exchange,
    /// `R_c`, m (local).
    pub range_m: f64,
}

impl Policy {
    /// Its label: `global` or `local-<R_c>m`.
    pub fn label(&self) -> String {
        match self.exchange {
            Exchange::Global => "global".into(),
            Exchange::Local => format!("local-{}m", self.range_m),
        }
    }

    /// Sets it in `s`.
    pub fn apply(&self, s: &mut Scenario) {
        s.communication.exchange = self.exchange;
        if self.exchange == Exchange::Local {
            s.communication.range_m = self.range_m;
        }
    }
}

/// One cell of the trade-off table: a policy at one swarm size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyRow {
    /// The policy's label, with the suppression variant unless it is the paper's sum
    /// (`global`, `local-3m heard`).
    pub policy: String,
    /// The suppression variant.
    pub suppression: String,
    /// Robots.
    pub n: u32,
    /// Arena scale factor.
    pub arena_scale: f64,
    /// Degrading trials pooled (T_P).
    pub trials: usize,
    /// Motor detections and the quartiles of their delta.
    pub motor_detections: usize,
    /// Median delta of motor detections.
    pub motor_delta_median: Option<f64>,
    /// Its interquartile range `[q1, q3]`.
    pub motor_delta_iqr: Option<[f64; 2]>,
    /// Sensor detections.
    pub sensor_detections: usize,
    /// Median delta of sensor detections.
    pub sensor_delta_median: Option<f64>,
    /// Its interquartile range.
    pub sensor_delta_iqr: Option<[f64; 2]>,
    /// False detections per robot-hour in a fault-free swarm with T_P.
    pub false_per_robot_hour: f64,
    /// Fault-free robot-hours behind it.
    pub fault_free_robot_hours: f64,
    /// Pooled median resources per robot with T_P (degrading swarm).
    pub median_resources_tp: Option<f64>,
    /// Median swarm total with T_P.
    pub median_total_tp: Option<f64>,
    /// Others a robot hears per tick, mean (seed 1 of the degrading runs).
    pub neighbours: f64,
    /// Beacon and window bytes handed to a robot per tick (seed 1).
    pub delivered_bytes_per_tick_per_robot: f64,
    /// Others' windows in a robot's suppression term per update (seed 1).
    pub suppressors_per_update: f64,
}

/// What the policy study varies and keeps.
#[derive(Clone, Debug)]
pub struct PolicyStudy {
    /// The policies compared.
    pub policies: Vec<Policy>,
    /// The suppression variants compared under each policy.
    pub suppressions: Vec<Suppression>,
    /// Swarm sizes.
    pub robots: Vec<u32>,
    /// Seeds `1..=seeds`.
    pub seeds: u64,
    /// Simulated seconds per trial.
    pub duration_s: f64,
    /// The arena of `N` robots is scaled by `sqrt(N / density_robots)` (constant density);
    /// `None`: the paper's arena at every size.
    pub density_robots: Option<u32>,
}

/// The arena scale factor that keeps `density_robots` robots per paper arena.
pub fn arena_scale(n: u32, density_robots: Option<u32>) -> f64 {
    density_robots.map_or(1.0, |d| (n as f64 / d as f64).sqrt())
}

/// The study's base scenario: the default (GPF, open, fault-free) with `n` robots, the
/// AAPD detector on (so windows travel) and `policy`, in an arena scaled for
/// `density_robots` robots per paper arena.
pub fn study_scenario(n: u32, duration_s: f64, density_robots: Option<u32>, policy: &Policy) -> Scenario {
    let mut s = Scenario::default();
    s.trial.robots = n;
    s.trial.duration_s = duration_s;
    s.arena.scale = arena_scale(n, density_robots);
    s.detector.kind = DetectorKind::Aapd;
    policy.apply(&mut s);
    s
}

fn scenario(
    n: u32,
    study: &PolicyStudy,
    policy: &Policy,
    suppression: Suppression,
    degrading: bool,
) -> Scenario {
    let mut s = study_scenario(n, study.duration_s, study.density_robots, policy);
    s.detector.suppression = suppression;
    // T_P in both: a detected robot is repaired and starts a new life, so a healthy one
    // can be falsely detected again (without resolution a body records each kind once,
    // which would cap the false-detection rate at 2 per robot and trial)
    s.resolution.policy = ResolutionPolicy::Predictive;
    if degrading {
        // the paper's AAPD_Dets setup: every coefficient degrading
        s.degradation.faults = FaultModel::All { p_min: 0.01, p_max: 0.15 };
    }
    s
}

/// A cell's label: the policy's, and the suppression variant unless it is the sum.
fn label(policy: &Policy, suppression: Suppression) -> String {
    match suppression {
        Suppression::Sum => policy.label(),
        v => format!("{} {}", policy.label(), v.name()),
    }
}

/// The key of a cell's trials: everything the study varies, so a rerun with another
/// duration or density into the same folder runs its own trials.
fn key(study: &PolicyStudy, policy: &Policy, suppression: Suppression, n: u32, degrading: bool) -> String {
    format!(
        "policy/{}/n{n}/{}/{}s/scale{}",
        label(policy, suppression).replace(' ', "/"),
        if degrading { "degrading-tp" } else { "fault-free-tp" },
        study.duration_s,
        arena_scale(n, study.density_robots)
    )
}

/// Every trial of the study.
pub fn jobs(study: &PolicyStudy) -> Vec<Job> {
    let mut v = Vec::new();
    for policy in &study.policies {
        for &suppression in &study.suppressions {
            for &n in &study.robots {
                for degrading in [true, false] {
                    let scenario = scenario(n, study, policy, suppression, degrading);
                    let key = key(study, policy, suppression, n, degrading);
                    for seed in 1..=study.seeds {
                        v.push(Job { key: key.clone(), seed, scenario: scenario.clone() });
                    }
                }
            }
        }
    }
    v
}

/// Why the trade-off table could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TradeOffError {
    /// Its trials could not be read or recorded.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The trial that measures a policy's load failed.
    #[error("policy {policy} N = {n}: {source}")]
    Load {
        /// The policy's label.
        policy: String,
        /// Robots.
        n: u32,
        /// Why the trial failed.
        #[source]
        source: MeasureError,
    },
}

/// Runs what is not yet in `trials_csv` and aggregates the table.
pub fn run(
    study: &PolicyStudy,
    trials_csv: &Path,
    progress: bool,
) -> Result<(Vec<PolicyRow>, usize), TradeOffError> {
    let jobs = jobs(study);
    let summary = runner::run(&jobs, trials_csv, runner::default_jobs(), &RunOptions::inproc(), progress)?;
    let rows = store::read(trials_csv)?;
    let mut out = Vec::new();
    for policy in &study.policies {
        for &suppression in &study.suppressions {
            for &n in &study.robots {
                out.push(row(study, policy, suppression, n, &rows)?);
            }
        }
    }
    Ok((out, summary.failures.len()))
}

fn iqr(s: Option<Summary>) -> Option<[f64; 2]> {
    s.map(|s| [s.q1, s.q3])
}

fn row(
    study: &PolicyStudy,
    policy: &Policy,
    suppression: Suppression,
    n: u32,
    rows: &Rows,
) -> Result<PolicyRow, TradeOffError> {
    let (mut motor, mut sensor, mut resources, mut totals, mut trials) = (vec![], vec![], vec![], vec![], 0);
    let (mut false_free, mut free_trials) = (0u64, 0usize);
    for seed in 1..=study.seeds {
        if let Some(r) = rows.get(&(key(study, policy, suppression, n, true), seed)) {
            trials += 1;
            motor.extend(&r.motor_deltas);
            sensor.extend(&r.sensor_deltas);
            resources.extend(&r.resources);
            totals.push(r.total_resources);
        }
        if let Some(r) = rows.get(&(key(study, policy, suppression, n, false), seed)) {
            free_trials += 1;
            false_free += r.counts[1];
        }
    }
    let hours = free_trials as f64 * n as f64 * study.duration_s / 3600.0;
    // the load of the exchange, from one degrading trial (the same seed for every policy)
    let load =
        measure(&scenario(n, study, policy, suppression, true), 1, Transport::Inproc, &IpcOptions::default())
            .map_err(|source| TradeOffError::Load { policy: label(policy, suppression), n, source })?;
    let (ms, ss) = (summary(&motor), summary(&sensor));
    Ok(PolicyRow {
        policy: label(policy, suppression),
        suppression: suppression.name().to_string(),
        n,
        arena_scale: arena_scale(n, study.density_robots),
        trials,
        motor_detections: motor.len(),
        motor_delta_median: ms.map(|s| s.median),
        motor_delta_iqr: iqr(ms),
        sensor_detections: sensor.len(),
        sensor_delta_median: ss.map(|s| s.median),
        sensor_delta_iqr: iqr(ss),
        false_per_robot_hour: if hours > 0.0 { false_free as f64 / hours } else { 0.0 },
        fault_free_robot_hours: hours,
        median_resources_tp: median(&resources),
        median_total_tp: median(&totals),
        neighbours: load.neighbours,
        delivered_bytes_per_tick_per_robot: load.delivered_bytes_per_tick_per_robot,
        suppressors_per_update: load.suppressors_per_update,
    })
}
