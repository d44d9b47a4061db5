//! Fault detection and resolution across the whole system (in the world alone:
//! world/tests/resolution.rs).

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy};

#[test]
fn unchecked_robots_degrade_to_failure() {
    let mut s = scenario(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.01, p_max: 0.15 });
    s.detector.kind = DetectorKind::Ideal;
    let r = trial(&s, 4);
    assert_eq!(r.resolution.repairs + r.resolution.replacements, 0);
    assert!(r.detections.len() >= 10, "every robot crosses d0 on its way down");
    let failed =
        r.robots.iter().filter(|x| x.motor_failed_at_s.is_some() || x.sensor_failed_at_s.is_some()).count();
    assert!(failed >= 5, "only {failed} robots failed in 900 s");
}

#[test]
fn resolution_pays_off_against_unchecked_degradation() {
    let mut s = scenario(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::All { p_min: 0.01, p_max: 0.15 });
    let unchecked: u32 = (1..=3).map(|seed| trial(&s, seed).total_resources).sum();
    s.detector.kind = DetectorKind::Ideal;
    s.detector.d0 = 0.6;
    s.resolution.policy = ResolutionPolicy::Predictive;
    let predictive: u32 = (1..=3).map(|seed| trial(&s, seed).total_resources).sum();
    assert!(predictive > unchecked, "T_P* {predictive} vs unchecked {unchecked}");
}

#[test]
fn aapd_detects_the_one_robot_that_behaves_differently_and_no_healthy_one() {
    // One robot in ten has degrading motors; the other nine stay healthy.
    let mut s = scenario(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::Motor { share: 0.1, p: 0.1 });
    s.detector.kind = DetectorKind::Aapd;
    let mut detected_before_failure = 0;
    for seed in 1..=3 {
        let r = trial(&s, seed);
        let faulty = r.robots.iter().find(|x| x.afflicted).unwrap().slot;
        for d in &r.detections {
            assert_eq!(d.robot, faulty, "seed {seed}: healthy robot {} detected", d.robot);
        }
        if r.detections.iter().any(|d| d.kind == swarm_world::FaultKind::Motor && d.delta > 0.0) {
            detected_before_failure += 1;
        }
    }
    assert!(
        detected_before_failure >= 2,
        "the faulty robot was detected in time in {detected_before_failure} of 3"
    );
}

#[test]
fn aapd_raises_no_alarm_in_a_fault_free_swarm() {
    // The paper's detection setup (N = 10, GPF, open), and the constrained arena.
    for (alg, arena) in [(Algorithm::Gpf, ArenaKind::Open), (Algorithm::Gpf, ArenaKind::Constrained)] {
        let mut s = scenario(10, alg, arena, FaultModel::None);
        s.detector.kind = DetectorKind::Aapd;
        for seed in 1..=3 {
            let r = trial(&s, seed);
            assert!(r.detections.is_empty(), "{alg:?} {arena:?} seed {seed}: {:?}", r.detections);
        }
    }
}

#[test]
fn the_committed_learned_repertoires_are_valid_and_of_the_papers_size() {
    let y = swarm_agent::detector::learned::LearnedY::builtin();
    assert_eq!(y.motor.len(), 101);
    assert_eq!(y.sensor.len(), 93);
    let seeds = y.provenance["seeds"].as_array().expect("provenance lists the seeds");
    assert!(
        seeds.iter().all(|s| s.as_u64().unwrap() > 1000),
        "learning seeds stay apart from evaluation seeds"
    );
}

#[test]
fn learn_y_is_deterministic() {
    let dir = scratch("learn-y");
    let cfg = dir.join("short.toml");
    std::fs::write(&cfg, "[trial]\nduration_s = 400.0\n").unwrap();
    let run = |name: &str| {
        let out = dir.join(name);
        let o = swarm(&[
            "learn-y",
            "--config",
            cfg.to_str().unwrap(),
            "--seeds",
            "2001",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let a = run("a.json");
    assert_eq!(a, run("b.json"));
    let y = swarm_agent::detector::learned::LearnedY::from_json(std::str::from_utf8(&a).unwrap()).unwrap();
    assert!(!y.motor.is_empty());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_committed_learned_repertoires_are_what_learn_y_makes_by_default() {
    // The built-in data must be reproducible by the command its provenance names.
    let dir = scratch("learn-y-default");
    let out = dir.join("y.json");
    let o = swarm(&["learn-y", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let committed = repo_root().join("agent/data/learned-y.json");
    assert_eq!(std::fs::read(out).unwrap(), std::fs::read(committed).unwrap());
    std::fs::remove_dir_all(dir).unwrap();
}
