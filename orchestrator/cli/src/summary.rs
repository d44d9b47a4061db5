//! The summary `swarm run` prints.

use swarm_orchestrator::results::TrialResults;
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel};
use swarm_world::FaultKind;

fn describe_faults(f: &FaultModel) -> String {
    match f {
        FaultModel::None => "none".into(),
        FaultModel::Motor { share, p } => {
            format!("motor, {:.0}% of the swarm, p = {p}", share * 100.0)
        }
        FaultModel::Sensor { share, p } => {
            format!("sensor, {:.0}% of the swarm, p = {p}", share * 100.0)
        }
        FaultModel::All { p_min, p_max } => format!("every coefficient, p ~ U[{p_min}, {p_max}]"),
    }
}

/// `GPF, open arena`: the setup in the paper's words.
pub fn describe_setup(algorithm: Algorithm, arena: ArenaKind) -> String {
    format!("{}, {} arena,", algorithm.paper_name(), arena.name())
}

fn fmt_median(m: Option<f64>) -> String {
    m.map_or("-".into(), |m| format!("{m}"))
}

/// A speed factor with three significant digits and no trailing zeros: 5597, 237, 12.3,
/// 0.9, 0.0123 (a whole-number format printed 0.9 as "1" and 0.4 as "0").
fn fmt_factor(f: f64) -> String {
    if !(f.is_finite() && f > 0.0) {
        return "0".into();
    }
    let decimals = (2 - f.log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{f:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The summary `swarm run` prints.
pub fn summary(r: &TrialResults, wall_s: f64, quiet: bool) -> String {
    let s = &r.scenario;
    let mut out = String::new();
    let head = format!(
        "{} N={} seed={} {} s: total {} resources, median per robot {} (normal {}, faulty {}); {:.3} s wall, {}x real time",
        describe_setup(s.trial.algorithm, s.trial.arena),
        s.trial.robots,
        r.seed,
        r.simulated_s,
        r.total_resources,
        r.median_resources_per_robot,
        fmt_median(r.median_resources_normal),
        fmt_median(r.median_resources_faulty),
        wall_s,
        fmt_factor(r.simulated_s / wall_s.max(1e-9))
    );
    if quiet {
        return head + "\n";
    }
    out.push_str(&format!("faults: {}\n", describe_faults(&s.degradation.faults)));
    out.push_str(" slot  resources  afflicted   d_l   d_r   d_S   energy  stuck_s  longest_in_place_s\n");
    for robot in &r.robots {
        let [d_l, d_r, d_s] = robot.coefficients;
        out.push_str(&format!(
            " {:>4}  {:>9}  {:>9}  {:.2}  {:.2}  {:.2}  {:>7.3}  {:>7.1}  {:>18.1}\n",
            robot.slot,
            robot.resources,
            if robot.afflicted { "yes" } else { "no" },
            d_l,
            d_r,
            d_s,
            robot.energy_used,
            robot.seconds_stuck,
            robot.longest_in_place_s
        ));
    }
    let res = &r.resolution;
    if s.detector.kind != DetectorKind::None || res.detections > 0 {
        out.push_str(&format!(
            "detector {:?}, resolution {:?}: {} detections ({} false), {} repairs, {} strandings, {} shutdowns, {} removals, {} replacements\n",
            s.detector.kind, s.resolution.policy, res.detections, res.false_detections, res.repairs, res.strandings, res.shutdowns, res.removals, res.replacements
        ));
        let deltas = |kind: FaultKind| -> Vec<f64> {
            r.detections.iter().filter(|d| d.kind == kind).map(|d| d.delta).collect()
        };
        for (kind, name) in [(FaultKind::Motor, "motor"), (FaultKind::Sensor, "sensor")] {
            let mut d = deltas(kind);
            if !d.is_empty() {
                d.sort_by(f64::total_cmp);
                out.push_str(&format!(
                    "  {name} detections: {}, median delta {:.2}\n",
                    d.len(),
                    d[d.len() / 2]
                ));
            }
        }
    }
    let rej = &r.rejected_messages;
    let refused = rej.wrong_tick + rej.unknown_robot + rej.non_finite + rej.bad_code + rej.duplicate;
    if refused > 0 || rej.missing > 0 {
        out.push_str(&format!("refused commands: {refused}, missing commands: {}\n", rej.missing));
    }
    out.push_str(&head);
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setup_reads_as_the_paper_writes_it() {
        assert_eq!(describe_setup(Algorithm::Gpf, ArenaKind::Open), "GPF, open arena,");
        assert_eq!(describe_setup(Algorithm::Lpf, ArenaKind::Constrained), "LPF, constrained arena,");
    }

    #[test]
    fn speed_factors_keep_three_significant_digits() {
        let got: Vec<String> = [5597.4, 237.4, 12.34, 5.678, 0.9, 0.4, 0.0123, 0.0].map(fmt_factor).into();
        assert_eq!(got, ["5597", "237", "12.3", "5.68", "0.9", "0.4", "0.0123", "0"]);
    }
}
