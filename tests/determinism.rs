//! A (scenario, seed) pair fixes a trial bit for bit.

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};

#[test]
fn same_scenario_and_seed_give_byte_identical_results() {
    for (alg, arena) in [(Algorithm::Gpf, ArenaKind::Open), (Algorithm::Lpf, ArenaKind::Constrained)] {
        let mut s = scenario(10, alg, arena, FaultModel::All { p_min: 0.01, p_max: 0.15 });
        s.trial.duration_s = 300.0;
        let a = trial(&s, 11).to_json();
        let b = trial(&s, 11).to_json();
        assert_eq!(a, b, "{alg:?} {arena:?}");
        let c = trial(&s, 12).to_json();
        assert_ne!(a, c, "a different seed must give a different trial");
    }
}

#[test]
fn the_cli_writes_identical_json_twice_and_it_holds_the_required_fields() {
    let dir = scratch("determinism");
    let out = |name: &str, seed: &str| {
        let path = dir.join(name);
        let o = swarm(&[
            "run",
            "--robots",
            "10",
            "--seed",
            seed,
            "--duration",
            "120",
            "--faults",
            "motor:0.4",
            "--out",
            path.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // `run` defaults to the ipc transport, whose wall-clock figures (the report's
        // communication section) are not deterministic; the results are
        let report = read_report(&path);
        assert!(report.communication.is_some(), "an ipc run reports its communication");
        report.results.to_json().into_bytes()
    };
    let a = out("a.json", "5");
    assert_eq!(a, out("b.json", "5"));
    assert_ne!(a, out("c.json", "6"));
    let v: serde_json::Value = serde_json::from_slice(&a).unwrap();
    let per_slot = v["resources_per_slot"].as_array().unwrap();
    assert_eq!(per_slot.len(), 10);
    let total: u64 = per_slot.iter().map(|x| x.as_u64().unwrap()).sum();
    assert_eq!(v["total_resources"].as_u64().unwrap(), total);
    assert!(v["median_resources_per_robot"].is_number());
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 10);
    for r in robots {
        for key in ["d_l", "d_r", "d_s"] {
            let d = r["final_coefficients"][key].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&d));
        }
        assert!(r["energy_used"].as_f64().unwrap() > 0.0);
        assert!(r["seconds_stuck"].as_f64().unwrap() >= 0.0);
    }
    // Four of ten robots were afflicted with motor faults, and only they degraded.
    let afflicted: Vec<bool> = robots.iter().map(|r| r["afflicted"].as_bool().unwrap()).collect();
    assert_eq!(afflicted.iter().filter(|a| **a).count(), 4);
    for r in robots {
        let d_l = r["final_coefficients"]["d_l"].as_f64().unwrap();
        assert_eq!(d_l < 1.0, r["afflicted"].as_bool().unwrap());
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// The results of `s` with its `[communication]` section set to the defaults, so two
/// exchange policies' results can be compared on everything else.
fn results_without_exchange(s: &swarm_protocol::Scenario, seed: u64) -> String {
    let mut r = trial(s, seed);
    r.scenario.communication = swarm_protocol::Scenario::default().communication;
    r.to_json()
}

#[test]
fn local_exchange_with_a_range_past_the_arena_equals_global_bit_for_bit() {
    use swarm_protocol::scenario::{DetectorKind, ResolutionPolicy};
    use swarm_protocol::Exchange;
    // Every combination that reads beacons or windows: LPF networking, gamma, the LPF
    // rule of X_M, and the AAPD suppression term, under T_P.
    for (k, (alg, arena)) in [
        (Algorithm::Gpf, ArenaKind::Open),
        (Algorithm::Lpf, ArenaKind::Open),
        (Algorithm::Lpf, ArenaKind::Constrained),
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = scenario(10, alg, arena, FaultModel::All { p_min: 0.05, p_max: 0.15 });
        s.trial.duration_s = 400.0;
        s.detector.kind = DetectorKind::Aapd;
        s.resolution.policy = ResolutionPolicy::Predictive;
        let global = results_without_exchange(&s, 60 + k as u64);
        s.communication.exchange = Exchange::Local;
        s.communication.range_m = 14.2; // past the 10 m x 10 m arena's diagonal
        assert_eq!(results_without_exchange(&s, 60 + k as u64), global, "{alg:?} {arena:?}");
        // a short range does change what the agents hear, and so the trial
        s.communication.range_m = 1.0;
        assert_ne!(results_without_exchange(&s, 60 + k as u64), global, "{alg:?} {arena:?}");
    }
}

#[test]
fn under_local_exchange_an_agent_hears_only_robots_within_range() {
    use swarm_protocol::Exchange;
    let mut s = scenario(20, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.trial.duration_s = 60.0;
    s.communication.exchange = Exchange::Local;
    s.communication.range_m = 3.0;
    let mut checked = 0;
    let mut sim = swarm_orchestrator::Simulation::new(&s, 4).unwrap();
    sim.keep_observations(true);
    while !sim.is_done() {
        sim.step();
        let world = sim.world();
        let bodies = world.bodies();
        let at = |slot: u32| bodies.iter().find(|b| b.slot == Some(slot)).unwrap().pose;
        for obs in world.observations() {
            for j in 0..20 {
                let (a, b) = (at(obs.robot), at(j));
                let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert_eq!(obs.radio.hears(j), d <= 3.0, "robot {} and {j} at {d} m", obs.robot);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 360 * 20 * 20);
}

/// A swarm large enough to be sensed and stepped in pieces over threads
/// (`swarm_world::parallel`) gives the same results on one, two or three threads (three
/// cut it at other robots): LPF among corridors with noise, AAPD and local exchange
/// (windows travel); GPF with the ideal detector and `T_R` (detections, replacements).
#[test]
fn a_large_swarm_gives_the_same_results_on_any_number_of_threads() {
    use swarm_orchestrator::inproc::Simulation;
    use swarm_protocol::scenario::{DetectorKind, NoiseConfig, ResolutionPolicy};
    let n = 2 * swarm_world::parallel::PARALLEL_FROM as u32;
    let faults = FaultModel::All { p_min: 0.05, p_max: 0.3 };
    let mut windows = scenario(n, Algorithm::Lpf, ArenaKind::Constrained, faults);
    windows.detector.kind = DetectorKind::Aapd;
    windows.noise = NoiseConfig::TURTLEBOT3;
    windows.communication.exchange = swarm_protocol::Exchange::Local;
    windows.communication.range_m = 5.0;
    let mut replaced = scenario(n, Algorithm::Gpf, ArenaKind::Open, faults);
    replaced.detector.kind = DetectorKind::Ideal;
    for s in [&mut windows, &mut replaced] {
        s.arena.scale = (f64::from(n) / 10.0).sqrt();
        s.trial.duration_s = 120.0;
        s.resolution.policy = ResolutionPolicy::Reactive;
    }
    let on = |s: &swarm_protocol::Scenario, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            assert_eq!(swarm_world::parallel::chunk_len(n as usize).is_some(), threads > 1);
            let mut sim = Simulation::new(s, 4).unwrap();
            sim.run_to_end();
            let figures = sim.figures();
            (sim.finish(), figures.delivered, figures.others_heard)
        })
    };
    let ones = [&windows, &replaced].map(|s| {
        let one = on(s, 1);
        for threads in [2, 3] {
            assert!(one == on(s, threads), "{threads} threads: results differ from one thread's");
        }
        one
    });
    assert!(ones[0].1.windows > 0, "windows travelled");
    let r = &ones[1].0.resolution;
    assert!(r.detections > 0 && r.replacements > 0, "{r:?}");
}

/// The three scenarios whose results JSON the pinned fingerprint covers: each touches a
/// different part of the model (AAPD with `T_P`; the ideal detector with `T_R`, LPF in
/// corridors and sensor noise; local exchange with the `heard` suppression).
fn fingerprint_scenarios() -> Vec<(swarm_protocol::Scenario, u64)> {
    use swarm_protocol::scenario::{DetectorKind, NoiseConfig, ResolutionPolicy, Suppression};
    let all = FaultModel::All { p_min: 0.01, p_max: 0.15 };
    let mut a = scenario(10, Algorithm::Gpf, ArenaKind::Open, all);
    a.trial.duration_s = 600.0;
    a.detector.kind = DetectorKind::Aapd;
    a.resolution.policy = ResolutionPolicy::Predictive;
    let mut b = scenario(10, Algorithm::Lpf, ArenaKind::Constrained, all);
    b.trial.duration_s = 600.0;
    b.detector.kind = DetectorKind::Ideal;
    b.resolution.policy = ResolutionPolicy::Reactive;
    b.noise = NoiseConfig::TURTLEBOT3;
    let mut c = scenario(20, Algorithm::Gpf, ArenaKind::Open, all);
    c.trial.duration_s = 400.0;
    c.detector.kind = DetectorKind::Aapd;
    c.detector.suppression = Suppression::Heard;
    c.resolution.policy = ResolutionPolicy::Predictive;
    c.communication.exchange = swarm_protocol::Exchange::Local;
    c.communication.range_m = 3.0;
    vec![(a, 1), (b, 2), (c, 3)]
}

/// FNV-1a, 64 bits: a stable digest without a dependency (it guards against accidents,
/// not adversaries).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Any change to what a trial computes changes this digest. An intended change updates
/// tests/data/fingerprint.txt in the same commit: run this test with
/// `SWARM_UPDATE_FINGERPRINT=1` and commit the file it writes.
#[test]
fn the_results_of_three_fixed_scenarios_match_the_pinned_fingerprint() {
    let lines: Vec<String> = fingerprint_scenarios()
        .iter()
        .map(|(s, seed)| format!("{:016x}", fnv1a(trial(s, *seed).to_json().as_bytes())))
        .collect();
    let got = lines.join("\n") + "\n";
    let path = repo_root().join("tests/data/fingerprint.txt");
    if std::env::var_os("SWARM_UPDATE_FINGERPRINT").is_some() {
        std::fs::write(&path, &got).unwrap();
    }
    let pinned = std::fs::read_to_string(&path).expect("tests/data/fingerprint.txt is committed");
    assert_eq!(
        got, pinned,
        "the results changed; if that is intended, rerun with SWARM_UPDATE_FINGERPRINT=1 and commit the file"
    );
}
