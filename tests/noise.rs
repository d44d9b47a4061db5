//! `[noise]`: off is the noiseless trial byte for byte, on is seeded, and only the
//! readings an agent sees are noisy (the world keeps the ground truth).

use crate::support::*;
use swarm_orchestrator::TrialResults;
use swarm_protocol::scenario::{
    Algorithm, ArenaKind, DetectorKind, FaultModel, NoiseConfig, ResolutionPolicy,
};
use swarm_protocol::{Command, Scenario};
use swarm_world::World;

/// N robots degrading as in the paper's AAPD study, detected by AAPD and repaired (T_P).
fn aapd(robots: u32, duration_s: f64) -> Scenario {
    let mut s =
        scenario(robots, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.01, p_max: 0.15 });
    s.detector.kind = DetectorKind::Aapd;
    s.resolution.policy = ResolutionPolicy::Predictive;
    s.trial.duration_s = duration_s;
    s
}

/// The results JSON as if run under `scenario`: compares what happened, not the
/// scenario section that names the noise.
fn json_under(mut r: TrialResults, scenario: &Scenario) -> String {
    r.scenario = scenario.clone();
    r.to_json()
}

#[test]
fn noise_at_zero_is_the_noiseless_trial_and_noise_on_is_seeded() {
    let s = aapd(10, 300.0);
    let quiet = trial(&s, 4).to_json();
    assert!(!quiet.contains("\"noise\""), "an off [noise] is left out of the results");
    let zeros = "[noise]\nodometry_v = 0.0\nodometry_omega = 0.0\npower = 0.0\nrange = 0.0\n";
    let explicit = Scenario::from_toml_str(&format!("{}\n{zeros}", s.to_toml_string())).unwrap();
    assert_eq!(trial(&explicit, 4).to_json(), quiet, "noise explicitly 0 is the noiseless trial");

    let mut noisy = s.clone();
    noisy.noise = NoiseConfig::TURTLEBOT3;
    let a = trial(&noisy, 4);
    assert!(a.to_json().contains("\"noise\""), "a noisy scenario says so in its results");
    let a = json_under(a, &s);
    assert_ne!(a, quiet, "noise must change what the swarm does");
    assert_eq!(json_under(trial(&noisy, 4), &s), a, "one seed, one noisy trial");
    let other_seed = json_under(trial(&noisy, 5), &s);
    assert_ne!(other_seed, a);
    assert_ne!(other_seed, trial(&s, 5).to_json());
}

#[test]
fn noise_reaches_the_observations_and_the_world_keeps_the_ground_truth() {
    let s = scenario(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.01, p_max: 0.15 });
    let mut noisy = s.clone();
    noisy.noise = NoiseConfig::TURTLEBOT3;
    let (mut a, mut b) = (World::new(&s, 8).unwrap(), World::new(&noisy, 8).unwrap());
    let commands: Vec<Command> =
        (0..10).map(|id| Command { v: 0.2, omega: 0.3, ..Command::idle(0, id) }).collect();
    for tick in 0..30 {
        let c: Vec<Command> = commands.iter().map(|c| Command { tick, ..*c }).collect();
        a.step(&c);
        b.step(&c);
    }
    for (x, y) in a.observations().iter().zip(b.observations()) {
        assert_eq!(x.pose, y.pose, "same physics");
        assert_eq!(x.robot_count, y.robot_count, "whether a robot is sensed stays exact");
        assert_ne!(x.odometry, y.odometry);
        assert_ne!(x.power, y.power);
        let (dx, dy) = (x.obstacles()[0].distance, y.obstacles()[0].distance);
        assert!(dx != dy && (dx - dy).abs() < 0.3, "{dx} {dy}");
    }
    assert_eq!(a.reports(), b.reports(), "energy, coefficients and metrics are ground truth");

    // Odometry and power feed only the detector: without one, the trial is unchanged.
    let mut unread = s.clone();
    unread.trial.duration_s = 120.0;
    let mut odometry_only = unread.clone();
    odometry_only.noise = NoiseConfig { range: 0.0, ..NoiseConfig::TURTLEBOT3 };
    assert_eq!(json_under(trial(&odometry_only, 3), &unread), trial(&unread, 3).to_json());
}

#[test]
fn the_cli_sets_the_reference_level_and_prints_the_section() {
    let o = swarm(&["scenario"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("[noise]") && text.contains("odometry_omega = 0.0"), "{text}");
    let dir = scratch("noise-cli");
    let out = dir.join("r.json");
    let o = swarm(&[
        "run",
        "-q",
        "--transport",
        "inproc",
        "--robots",
        "5",
        "--duration",
        "20",
        "--noise",
        "turtlebot3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["scenario"]["noise"]["range"].as_f64(), Some(NoiseConfig::TURTLEBOT3.range));
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[noise]\nodometry_v = -1.0\n").unwrap();
    let o = swarm(&["run", "--transport", "inproc", "--config", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("noise.odometry_v"));
    std::fs::remove_dir_all(dir).unwrap();
}
