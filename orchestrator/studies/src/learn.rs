//! `swarm learn-y`: learning the faulty repertoires `Y_M` and `Y_S` from labelled runs.
//!
//! The paper keeps 101 motor and 93 sensor signatures "identified and labelled as faulty a
//! priori". We make them the same way a lab would: run degrading swarms with no detector
//! acting (every coefficient of every robot drops with its own p ~ U[0.01, 0.15]), take
//! every robot's signature every 5 s exactly as its detector would, and label it faulty
//! when the robot's coefficient is, at that moment, inside a label band below health and
//! above failure (motor: `motor_above < min(d_l, d_r) < motor_below`; sensor likewise). The
//! add rule drops near-duplicates. Then negative selection, as immune systems learn
//! self-tolerance: a faulty candidate that matches some healthy signature (taken the same
//! way from robots whose coefficient is still at or above `*_healthy_above`) with
//! `m >= self_tolerance * s` is dropped, since a signature healthy robots also show says
//! nothing about faults. Of the survivors, the most typical of faulty behaviour (those
//! the faulty candidates match best on average) are kept, at most the paper's counts. The learning seeds are their own (default 1001..=1010); evaluation
//! seeds start at 1.

use serde_json::json;
use swarm_agent::detector::learned::{LearnedY, FORMAT};
use swarm_agent::detector::matching::{matching_specificity, Sequence};
use swarm_agent::detector::repertoire::{params, Repertoire};
use swarm_protocol::scenario::{DetectorKind, FaultModel, MatchConfig, ResolutionPolicy};
use swarm_protocol::Scenario;
use swarm_world::degradation::{LEFT, RIGHT, SENSOR};

use crate::files::FileError;

/// What `swarm learn-y` is asked to do.
#[derive(Clone, Debug)]
pub struct LearnSpec {
    /// The base scenario (its detector timing, add rule and arena are used).
    pub scenario: Scenario,
    /// Learning seeds.
    pub seeds: Vec<u64>,
    /// Motor label band on `min(d_l, d_r)`: faulty when in `(motor_above, motor_below)`.
    pub motor_above: f64,
    /// Upper end of the motor label band.
    pub motor_below: f64,
    /// Sensor label band on `d_S`: faulty when in `(sensor_above, sensor_below)`.
    pub sensor_above: f64,
    /// Upper end of the sensor label band.
    pub sensor_below: f64,
    /// At most this many motor signatures.
    pub max_motor: usize,
    /// At most this many sensor signatures.
    pub max_sensor: usize,
    /// A motor signature counts as healthy when `min(d_l, d_r)` is at or above this.
    pub motor_healthy_above: f64,
    /// A sensor signature counts as healthy when `d_S` is at or above this.
    pub sensor_healthy_above: f64,
    /// Drop a faulty candidate matching a healthy signature with `m >= self_tolerance * s`.
    pub self_tolerance: f64,
}

/// Faulty candidates against which typicality is measured (an even subsample).
const TYPICALITY_PROBES: usize = 1000;

/// Candidates examined per repertoire, at most (an even subsample), to bound the cost of
/// negative selection.
const MAX_CANDIDATES: usize = 3000;

/// An even subsample of at most `max` items, in order.
fn thin(items: Vec<Vec<f64>>, max: usize) -> Vec<Vec<f64>> {
    if items.len() <= max {
        return items;
    }
    let n = items.len();
    (0..max).map(|i| items[i * n / max].clone()).collect()
}

/// Why learning stopped.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The empty repertoire the sampling runs use could not be written (is the temporary
    /// folder writable?).
    #[error(transparent)]
    EmptyY(#[from] FileError),
    /// A sampling run failed.
    #[error("learning run with seed {seed}: {message}")]
    Run {
        /// Its seed.
        seed: u64,
        /// Why it failed.
        message: String,
    },
}

/// The signatures the sampling runs offered, by label, after the add rule.
struct Samples {
    motor: Repertoire,
    sensor: Repertoire,
    healthy_motor: Repertoire,
    healthy_sensor: Repertoire,
    labelled_motor: usize,
    labelled_sensor: usize,
}

/// The scenario that samples signatures: degrading, AAPD sampling only, nothing resolved,
/// with an empty Y written to the file it returns (learning must not depend on what it
/// learns).
fn sampling_scenario(spec: &LearnSpec) -> Result<(Scenario, tempfile::NamedTempFile), FileError> {
    let mut s = spec.scenario.clone();
    s.detector.kind = DetectorKind::Aapd;
    s.resolution.policy = ResolutionPolicy::None;
    s.degradation.faults = FaultModel::All { p_min: 0.01, p_max: 0.15 };
    // a fresh name (O_EXCL) in the shared temporary folder, removed when learning ends
    let dir = std::env::temp_dir();
    let mut empty = tempfile::Builder::new()
        .prefix("swarm-learn-y-empty-")
        .suffix(".json")
        .tempfile_in(&dir)
        .map_err(FileError::on("create a file in", &dir))?;
    let text = serde_json::to_string(&LearnedY::empty(s.detector.signature_len)).unwrap();
    std::io::Write::write_all(empty.as_file_mut(), text.as_bytes())
        .map_err(FileError::on("write", empty.path()))?;
    s.detector.learned_y = empty.path().to_string_lossy().into_owned();
    Ok((s, empty))
}

/// Learns `Y_M` and `Y_S`.
pub fn learn(spec: &LearnSpec, mut progress: impl FnMut(usize, usize)) -> Result<LearnedY, LearnError> {
    let (s, empty) = sampling_scenario(spec)?;
    let every = s.ticks_in(s.detector.signature_every_s).max(1);
    let det = s.detector.clone();
    let mut samples = Samples {
        motor: Repertoire::new(3),
        sensor: Repertoire::new(1),
        healthy_motor: Repertoire::new(3),
        healthy_sensor: Repertoire::new(1),
        labelled_motor: 0,
        labelled_sensor: 0,
    };
    // Each seed runs twice: degrading (faulty and still-healthy signatures) and fault-free
    // (healthy signatures of every kind of normal behaviour, for negative selection).
    let mut healthy_run = s.clone();
    healthy_run.degradation.faults = FaultModel::None;
    let runs: Vec<(u64, &Scenario)> =
        spec.seeds.iter().flat_map(|&seed| [(seed, &s), (seed, &healthy_run)]).collect();
    for (i, &(seed, scenario)) in runs.iter().enumerate() {
        sample_run(spec, scenario, seed, every, &mut samples)
            .map_err(|message| LearnError::Run { seed, message })?;
        progress(i + 1, runs.len());
    }
    drop(empty);
    let (m_candidates, s_candidates) = (candidates(&samples.motor), candidates(&samples.sensor));
    let (m_healthy, s_healthy) = (candidates(&samples.healthy_motor), candidates(&samples.healthy_sensor));
    let (m_kept, m_survivors) =
        negative_selection(spec, m_candidates.clone(), &m_healthy, 3, det.motor.learned, spec.max_motor);
    let (s_kept, s_survivors) =
        negative_selection(spec, s_candidates.clone(), &s_healthy, 1, det.sensor.learned, spec.max_sensor);
    let counts = Counts {
        healthy: [m_healthy.len(), s_healthy.len()],
        candidates: [m_candidates.len(), s_candidates.len()],
        survivors: [m_survivors, s_survivors],
    };
    Ok(LearnedY {
        format: FORMAT.into(),
        provenance: provenance(spec, &samples, det.theta_add, &counts),
        signature_len: det.signature_len,
        motor: m_kept,
        sensor: s_kept,
    })
}

/// Runs one sampling trial, offering every robot's signatures every `every` ticks to the
/// repertoire its coefficients label them for.
fn sample_run(
    spec: &LearnSpec,
    scenario: &Scenario,
    seed: u64,
    every: u64,
    samples: &mut Samples,
) -> Result<(), String> {
    let det = scenario.detector.clone();
    let Samples { motor, sensor, healthy_motor, healthy_sensor, .. } = &mut *samples;
    let (mut labelled_motor, mut labelled_sensor) = (0usize, 0usize);
    let mut sim = swarm_orchestrator::Simulation::new(scenario, seed).map_err(|e| e.to_string())?;
    while !sim.is_done() {
        // A robot's signatures are labelled with its coefficients of the tick after (the
        // world has applied that tick's commands), as the built-in Y was learned.
        let labelled = (sim.tick() + 1).is_multiple_of(every);
        let signatures: Vec<_> = if labelled {
            sim.controllers().map(|a| (a.id(), a.detector().and_then(|d| d.latest_signatures()))).collect()
        } else {
            Vec::new()
        };
        sim.step();
        let world = sim.world();
        for (robot, taken) in signatures {
            let Some((pm, ps)) = taken else { continue };
            let c = world.coefficients(robot);
            let dm = c.get(LEFT).min(c.get(RIGHT));
            if dm > spec.motor_above && dm < spec.motor_below {
                labelled_motor += 1;
                motor.offer(pm, det.add_rule, det.theta_add, &[], det.motor.learned);
            } else if dm >= spec.motor_healthy_above {
                healthy_motor.offer(pm, det.add_rule, det.theta_add, &[], det.motor.learned);
            }
            let ds = c.get(SENSOR);
            if ds > spec.sensor_above && ds < spec.sensor_below {
                labelled_sensor += 1;
                sensor.offer(ps, det.add_rule, det.theta_add, &[], det.sensor.learned);
            } else if ds >= spec.sensor_healthy_above {
                healthy_sensor.offer(ps, det.add_rule, det.theta_add, &[], det.sensor.learned);
            }
        }
    }
    samples.labelled_motor += labelled_motor;
    samples.labelled_sensor += labelled_sensor;
    Ok(())
}

/// The signatures of a repertoire, thinned to the candidates examined.
fn candidates(r: &Repertoire) -> Vec<Vec<f64>> {
    thin(r.members().iter().map(|m| m.signature.clone()).collect(), MAX_CANDIDATES)
}

/// Negative selection: drops each candidate that some healthy signature matches with
/// m >= self_tolerance * s, scored in the detector's order m(p_i, y) (healthy first: m
/// is one-sided). Of the survivors keeps the most typical of faulty behaviour: those
/// that the faulty candidates match best on average. Returns them and the survivors'
/// count.
fn negative_selection(
    spec: &LearnSpec,
    faulty: Vec<Vec<f64>>,
    healthy: &[Vec<f64>],
    dims: usize,
    m: MatchConfig,
    max: usize,
) -> (Vec<Vec<f64>>, usize) {
    let limit = spec.self_tolerance * m.s;
    let score = |a: &[f64], b: &[f64]| {
        matching_specificity(Sequence::new(a, dims), Sequence::new(b, dims), params(m))
    };
    let survivors: Vec<usize> =
        (0..faulty.len()).filter(|&i| healthy.iter().all(|h| score(h, &faulty[i]) < limit)).collect();
    let probes = thin(faulty.clone(), TYPICALITY_PROBES);
    let mut ranked: Vec<(f64, usize)> = survivors
        .iter()
        .map(|&i| (probes.iter().map(|c| score(c, &faulty[i])).sum::<f64>() / probes.len().max(1) as f64, i))
        .collect();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    ranked.truncate(max);
    ranked.sort_by_key(|&(_, i)| i); // back in the order they were seen
    (ranked.into_iter().map(|(_, i)| faulty[i].clone()).collect::<Vec<_>>(), survivors.len())
}

/// How many signatures each step of learning kept, motor then sensor.
struct Counts {
    healthy: [usize; 2],
    candidates: [usize; 2],
    survivors: [usize; 2],
}

/// How the repertoires were learned, for the file's provenance.
fn provenance(spec: &LearnSpec, samples: &Samples, theta_add: f64, counts: &Counts) -> serde_json::Value {
    json!({
        "command": format!(
            "swarm learn-y --seeds {} --motor-above {} --motor-below {} --sensor-above {} --sensor-below {} --motor-healthy-above {} --sensor-healthy-above {} --self-tolerance {} --max-motor {} --max-sensor {}",
            seed_list(&spec.seeds), spec.motor_above, spec.motor_below, spec.sensor_above, spec.sensor_below, spec.motor_healthy_above,
            spec.sensor_healthy_above, spec.self_tolerance, spec.max_motor, spec.max_sensor
        ),
        "scenario": "per seed, the default scenario with --degrade-all 0.01:0.15 and without faults, both with --detector aapd (sampling only, empty Y) and --resolution none",
        "label": format!(
            "motor: {} < min(d_l, d_r) < {}; sensor: {} < d_S < {}",
            spec.motor_above, spec.motor_below, spec.sensor_above, spec.sensor_below
        ),
        "seeds": spec.seeds,
        "labelled_samples": { "motor": samples.labelled_motor, "sensor": samples.labelled_sensor },
        "after_add_rule": { "motor": samples.motor.members().len(), "sensor": samples.sensor.members().len(), "theta_add": theta_add },
        "healthy_reference": {
            "motor": counts.healthy[0], "sensor": counts.healthy[1],
            "motor_healthy_above": spec.motor_healthy_above, "sensor_healthy_above": spec.sensor_healthy_above,
        },
        "candidates": { "motor": counts.candidates[0], "sensor": counts.candidates[1] },
        "after_negative_selection": { "motor": counts.survivors[0], "sensor": counts.survivors[1], "self_tolerance": spec.self_tolerance },
        "kept": "the survivors the faulty candidates match best on average, up to --max-motor / --max-sensor",
    })
}

/// `1001..=1010` for a contiguous list, else the list.
pub fn seed_list(seeds: &[u64]) -> String {
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if seeds.windows(2).all(|w| w[1] == w[0] + 1) => format!("{a}..={b}"),
        _ => seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","),
    }
}
