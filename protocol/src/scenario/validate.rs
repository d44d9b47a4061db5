//! The accepted range of every field, one check per section: a field out of range is a
//! [`ConfigError`] that names it (dotted, as in the TOML) and says what is accepted.

use super::arena::MAX_NESTS;
use super::behaviour::{ForagingConfig, MetricsConfig, NoiseConfig, SensingConfig};
use super::communication::{CommunicationConfig, Exchange};
use super::degradation::{DegradationConfig, FaultModel, PowerConfig};
use super::detector::DetectorConfig;
use super::trial::{ArenaConfig, RobotConfig, Starts, TrialConfig, MAX_ROBOTS};
use crate::error::ConfigError;
use crate::message::{Radio, WINDOW_CAPACITY};

/// `[trial]`; `ticks` is the trial's length in ticks, which must be at least one.
pub fn trial(t: &TrialConfig, ticks: u64) -> Result<(), ConfigError> {
    if !(1..=MAX_ROBOTS).contains(&t.robots) {
        return Err(ConfigError::new("trial.robots", format!("an integer in [1, {MAX_ROBOTS}]"), t.robots));
    }
    range("trial.duration_s", t.duration_s, 0.0, 86_400.0, false)?;
    if !(1..=1000).contains(&t.tick_hz) {
        return Err(ConfigError::new("trial.tick_hz", "an integer in [1, 1000]", t.tick_hz));
    }
    if ticks == 0 {
        return Err(ConfigError::new(
            "trial.duration_s",
            "at least one tick (duration_s * tick_hz >= 0.5)",
            t.duration_s,
        ));
    }
    Ok(())
}

/// `[arena]`: its size, base and scale.
pub fn arena_size(a: &ArenaConfig) -> Result<(), ConfigError> {
    range("arena.width", a.width, 0.0, 10_000.0, false)?;
    range("arena.height", a.height, 0.0, 10_000.0, false)?;
    range("arena.base_height", a.base_height, 0.0, a.height, false)?;
    range("arena.nest_radius", a.nest_radius, 0.0, a.width.min(a.height), false)?;
    range("arena.scale", a.scale, 0.1, 100.0, true)
}

/// `[communication]`, for a swarm of `robots`: local exchange names each robot heard in
/// an observation's [`Radio`], which holds [`Radio::CAPACITY`] of them.
pub fn communication(c: &CommunicationConfig, robots: u32) -> Result<(), ConfigError> {
    if c.exchange == Exchange::Local && robots > Radio::CAPACITY {
        return Err(ConfigError::new(
            "trial.robots",
            format!(
                "an integer in [1, {}] under communication.exchange = \"local\" (a radio names at most {} robots; global exchange goes to {MAX_ROBOTS})",
                Radio::CAPACITY,
                Radio::CAPACITY
            ),
            robots,
        ));
    }
    range("communication.range_m", c.range_m, 0.0, 100_000.0, false)
}

/// `[arena]`: the nests inside it, and well-formed rectangles (blocks, walls, the base,
/// the start region).
pub fn arena_layout(a: &ArenaConfig) -> Result<(), ConfigError> {
    if !(1..=MAX_NESTS).contains(&a.nests.len()) {
        return Err(ConfigError::new(
            "arena.nests",
            format!("from 1 to {MAX_NESTS} nest centres"),
            a.nests.len(),
        ));
    }
    for (i, n) in a.nests.iter().enumerate() {
        range(&format!("arena.nests[{i}][0]"), n[0], 0.0, a.width, true)?;
        range(&format!("arena.nests[{i}][1]"), n[1], 0.0, a.height, true)?;
    }
    for (name, list) in [("arena.blocks", &a.blocks), ("arena.walls", &a.walls)] {
        for (i, b) in list.iter().enumerate() {
            rectangle(&format!("{name}[{i}]"), b)?;
        }
    }
    if let Some(b) = &a.base {
        rectangle("arena.base", b)?;
    }
    if let Starts::Uniform { region: Some(r) } = &a.starts {
        rectangle("arena.starts.region", r)?;
    }
    Ok(())
}

/// A rectangle `[x0, y0, x1, y1]` of finite numbers with `x0 < x1` and `y0 < y1`.
fn rectangle(field: &str, b: &[f64; 4]) -> Result<(), ConfigError> {
    let ok = b.iter().all(|v| v.is_finite()) && b[0] < b[2] && b[1] < b[3];
    if ok {
        Ok(())
    } else {
        Err(ConfigError::new(field, "[x0, y0, x1, y1] with x0 < x1 and y0 < y1", format!("{b:?}")))
    }
}

/// `[robot]`.
pub fn robot(r: &RobotConfig) -> Result<(), ConfigError> {
    range("robot.radius", r.radius, 0.0, 10.0, false)?;
    range("robot.wheel_separation", r.wheel_separation, 0.0, 10.0, false)?;
    range("robot.v_max", r.v_max, 0.0, 100.0, false)?;
    range("robot.omega_max", r.omega_max, 0.0, 100.0, false)?;
    range("robot.r_max", r.r_max, 0.0, 1000.0, false)
}

/// `[power]` and `[sensing]`.
pub fn power_and_sensing(p: &PowerConfig, s: &SensingConfig) -> Result<(), ConfigError> {
    range("power.p0", p.p0, 0.0, 1e9, false)?;
    range("sensing.nest_min_range", s.nest_min_range, 0.0, 100.0, true)
}

/// `[degradation]`: a step that divides 1, and the fault model's shares and probabilities.
pub fn degradation(d: &DegradationConfig) -> Result<(), ConfigError> {
    range("degradation.step", d.step, 0.0, 1.0, false)?;
    let levels = 1.0 / d.step;
    if (levels - levels.round()).abs() > 1e-6 {
        return Err(ConfigError::new(
            "degradation.step",
            "a step that divides 1 exactly (e.g. 0.01, 0.02, 0.05)",
            d.step,
        ));
    }
    range("degradation.period_s", d.period_s, 0.0, 86_400.0, false)?;
    match d.faults {
        FaultModel::None => Ok(()),
        FaultModel::Motor { share, p } | FaultModel::Sensor { share, p } => {
            range("degradation.faults.share", share, 0.0, 1.0, true)?;
            range("degradation.faults.p", p, 0.0, 1.0, true)
        }
        FaultModel::All { p_min, p_max } => {
            range("degradation.faults.p_min", p_min, 0.0, 1.0, true)?;
            range("degradation.faults.p_max", p_max, p_min, 1.0, true)
        }
    }
}

/// `[foraging]`.
pub fn foraging(f: &ForagingConfig) -> Result<(), ConfigError> {
    range("foraging.avoid_distance", f.avoid_distance, 0.0, 100.0, true)?;
    range("foraging.avoid_cone_deg", f.avoid_cone_deg, 0.0, 180.0, false)?;
    range("foraging.collect_distance", f.collect_distance, 0.0, 100.0, true)?;
    range("foraging.lpf_link_range", f.lpf_link_range, 0.0, 1000.0, true)?;
    range("foraging.cruise_speed", f.cruise_speed, 0.0, 1.0, false)?;
    range("foraging.turn_gain", f.turn_gain, 0.0, 100.0, false)?;
    range("foraging.leg_min_s", f.leg_min_s, 0.0, 3600.0, false)?;
    range("foraging.leg_max_s", f.leg_max_s, f.leg_min_s, 3600.0, true)?;
    range("foraging.keep_right_margin_deg", f.keep_right_margin_deg, 0.0, 180.0, true)?;
    range("foraging.unstick_after_s", f.unstick_after_s, 0.0, 3600.0, false)?;
    range("foraging.unstick_radius", f.unstick_radius, 0.0, 100.0, true)?;
    range("foraging.unstick_for_s", f.unstick_for_s, 0.0, 3600.0, true)
}

/// `[detector]`: `d0`, the window and signature lengths, the matching parameters and the
/// population dynamics `k1`, `k2`, `k3`.
pub fn detector(det: &DetectorConfig) -> Result<(), ConfigError> {
    range("detector.d0", det.d0, 0.0, 1.0, true)?;
    if !(1..=WINDOW_CAPACITY).contains(&det.window_len) {
        return Err(ConfigError::new(
            "detector.window_len",
            format!("an integer in [1, {WINDOW_CAPACITY}]"),
            det.window_len,
        ));
    }
    if !(1..=det.window_len).contains(&det.signature_len) {
        return Err(ConfigError::new(
            "detector.signature_len",
            format!("an integer in [1, window_len = {}]", det.window_len),
            det.signature_len,
        ));
    }
    range("detector.signature_every_s", det.signature_every_s, 0.0, 86_400.0, false)?;
    range("detector.update_every_s", det.update_every_s, 0.0, 86_400.0, false)?;
    for (name, m) in [
        ("detector.add_rule", det.add_rule),
        ("detector.motor.window", det.motor.window),
        ("detector.motor.learned", det.motor.learned),
        ("detector.sensor.window", det.sensor.window),
        ("detector.sensor.learned", det.sensor.learned),
    ] {
        range(&format!("{name}.s"), m.s, 0.0, 1e6, false)?;
        if m.g == 0 {
            return Err(ConfigError::new(format!("{name}.g"), "an integer >= 1", m.g));
        }
    }
    range("detector.theta_add", det.theta_add, 0.0, det.add_rule.s, false)?;
    range("detector.false_detection_above", det.false_detection_above, 0.0, 1.0, true)?;
    if !(2..=1000).contains(&det.reference_n) {
        return Err(ConfigError::new("detector.reference_n", "an integer in [2, 1000]", det.reference_n));
    }
    for (name, p) in [("detector.motor", &det.motor), ("detector.sensor", &det.sensor)] {
        range(&format!("{name}.k1"), p.k1, 0.0, 1e6, true)?;
        range(&format!("{name}.k2"), p.k2, 0.0, 1e6, true)?;
        range(&format!("{name}.k3"), p.k3, 0.0, 1e6, true)?;
    }
    Ok(())
}

/// `[noise]` and `[metrics]`.
pub fn noise_and_metrics(z: &NoiseConfig, m: &MetricsConfig) -> Result<(), ConfigError> {
    range("noise.odometry_v", z.odometry_v, 0.0, 10.0, true)?;
    range("noise.odometry_omega", z.odometry_omega, 0.0, 100.0, true)?;
    range("noise.power", z.power, 0.0, 1.0, true)?;
    range("noise.range", z.range, 0.0, 100.0, true)?;
    range("metrics.stuck_radius", m.stuck_radius, 0.0, 100.0, false)?;
    range("metrics.stuck_grace_s", m.stuck_grace_s, 0.0, 86_400.0, true)
}

/// Checks `lo < v <= hi` (or `lo <= v <= hi` when `lo_inclusive`), and finiteness.
fn range(field: &str, v: f64, lo: f64, hi: f64, lo_inclusive: bool) -> Result<(), ConfigError> {
    let above = if lo_inclusive { v >= lo } else { v > lo };
    if v.is_finite() && above && v <= hi {
        Ok(())
    } else {
        let open = if lo_inclusive { '[' } else { '(' };
        // 1e-300 in full is 300 digits
        let got =
            if v != 0.0 && (v.abs() < 1e-4 || v.abs() >= 1e15) { format!("{v:e}") } else { v.to_string() };
        Err(ConfigError::new(field, format!("a number in {open}{lo}, {hi}]"), got))
    }
}
