//! The results of one trial, as `swarm run --out` writes them.
//!
//! Everything here is a pure function of (scenario, seed): no wall-clock figure belongs
//! in it, so two runs of the same pair give byte-identical JSON.

use serde::{Deserialize, Serialize};
use swarm_protocol::Scenario;
use swarm_world::{FaultKind, Rejections, SlotReport, World};

/// `d_l`, `d_r`, `d_S` by name.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// Left motor.
    pub d_l: f64,
    /// Right motor.
    pub d_r: f64,
    /// Sensor.
    pub d_s: f64,
}

impl From<[f64; 3]> for Coefficients {
    fn from(c: [f64; 3]) -> Self {
        Self { d_l: c[0], d_r: c[1], d_s: c[2] }
    }
}

/// One fault detection, with the ground truth at that moment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectionResult {
    /// Tick of the detection.
    pub tick: u64,
    /// Slot.
    pub robot: u32,
    /// What it blamed.
    pub kind: FaultKind,
    /// `min(d_l, d_r)` (motor) or `d_S` (sensor).
    pub delta: f64,
    /// All three coefficients.
    pub coefficients: Coefficients,
    /// `delta` was still at or above `detector.false_detection_above`.
    pub false_detection: bool,
}

/// What fault resolution did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResolutionCounts {
    /// Detections recorded.
    pub detections: u64,
    /// Of them, false ones.
    pub false_detections: u64,
    /// `T_P`: robots repaired in the base.
    pub repairs: u64,
    /// `T_P`: robots stranded before reaching the base.
    pub strandings: u64,
    /// `T_R`: robots shut down outside the base (left as obstacles).
    pub shutdowns: u64,
    /// `T_R`: robots shut down inside the base (removed).
    pub removals: u64,
    /// `T_R`: replacements spawned.
    pub replacements: u64,
}

impl ResolutionCounts {
    /// The counters of what the world's resolution did.
    pub fn of(r: &swarm_world::Resolution) -> Self {
        Self {
            detections: r.detections.len() as u64,
            false_detections: r.false_detections,
            repairs: r.repairs,
            strandings: r.strandings,
            shutdowns: r.shutdowns,
            removals: r.removals,
            replacements: r.replacements,
        }
    }
}

/// The results of one trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialResults {
    /// The seed.
    pub seed: u64,
    /// The scenario, complete.
    pub scenario: Scenario,
    /// Ticks simulated.
    pub ticks: u64,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Resources delivered by the whole swarm.
    pub total_resources: u32,
    /// Resources delivered per slot, in slot order.
    pub resources_per_slot: Vec<u32>,
    /// Median of `resources_per_slot`.
    pub median_resources_per_robot: f64,
    /// Median over the slots that do not degrade (the paper's `R`), if any.
    pub median_resources_normal: Option<f64>,
    /// Median over the slots that degrade (the paper's `R*`), if any.
    pub median_resources_faulty: Option<f64>,
    /// Per slot, in slot order.
    pub robots: Vec<SlotReport>,
    /// Commands refused by the world.
    pub rejected_messages: Rejections,
    /// Every fault detection, in order.
    pub detections: Vec<DetectionResult>,
    /// What fault resolution did.
    pub resolution: ResolutionCounts,
}

/// The median of `values` (the mean of the middle two for an even count); `None` if empty.
///
/// ```
/// use swarm_orchestrator::results::median;
/// assert_eq!(median(&[3, 1, 2]), Some(2.0));
/// assert_eq!(median(&[4, 1, 2, 3]), Some(2.5));
/// assert_eq!(median(&[]), None);
/// ```
pub fn median(values: &[u32]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_unstable();
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] as f64 } else { (v[n / 2 - 1] as f64 + v[n / 2] as f64) / 2.0 })
}

impl TrialResults {
    /// The results of the trial `world` has finished.
    pub fn from_world(scenario: &Scenario, seed: u64, world: &World) -> Self {
        let reports: Vec<SlotReport> = world.reports();
        let per_slot: Vec<u32> = reports.iter().map(|r| r.resources).collect();
        let of = |afflicted: bool| -> Vec<u32> {
            reports.iter().filter(|r| r.afflicted == afflicted).map(|r| r.resources).collect()
        };
        let res = world.resolution();
        TrialResults {
            seed,
            scenario: scenario.clone(),
            ticks: world.tick(),
            simulated_s: world.tick() as f64 * scenario.dt(),
            total_resources: per_slot.iter().sum(),
            median_resources_per_robot: median(&per_slot).unwrap_or(0.0),
            median_resources_normal: median(&of(false)),
            median_resources_faulty: median(&of(true)),
            resources_per_slot: per_slot,
            robots: reports,
            rejected_messages: world.rejections(),
            detections: res
                .detections
                .iter()
                .map(|d| DetectionResult {
                    tick: d.tick,
                    robot: d.robot,
                    kind: d.kind,
                    delta: d.delta,
                    coefficients: d.coefficients.into(),
                    false_detection: d.false_detection,
                })
                .collect(),
            resolution: ResolutionCounts::of(res),
        }
    }

    /// The results as pretty JSON (the bytes `--out` writes).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("results serialise");
        s.push('\n');
        s
    }
}
