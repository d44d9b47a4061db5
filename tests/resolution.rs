//! Fault detection and resolution, in the world and across the whole system.

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, DetectorKind, FaultModel, ResolutionPolicy};
use swarm_protocol::{Command, ControllerMode, Scenario};
use swarm_world::degradation::{LEFT, RIGHT, SENSOR};
use swarm_world::{BodyState, FaultKind, World};

fn drive(world: &mut World, v: &[f64]) {
    let cmds: Vec<Command> = v
        .iter()
        .enumerate()
        .map(|(i, &v)| Command {
            v,
            mode: ControllerMode::Explore as u32,
            ..Command::idle(world.tick(), i as u32)
        })
        .collect();
    world.step(&cmds);
}

fn ideal(policy: ResolutionPolicy, robots: u32) -> Scenario {
    let mut s = scenario(robots, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    s.detector.kind = DetectorKind::Ideal;
    s.detector.d0 = 0.6;
    s.resolution.policy = policy;
    s
}

/// Steers robot 0 toward the global `heading` (turning on the spot first) while the
/// others stand still, until `done` holds.
fn steer_robot0(world: &mut World, heading: f64, done: impl Fn(&World) -> bool) {
    for _ in 0..20_000 {
        if done(world) {
            return;
        }
        let err = swarm_protocol::angle::wrap(heading - world.pose(0)[2]);
        let mut cmds: Vec<Command> =
            (0..world.observations().len() as u32).map(|i| Command::idle(world.tick(), i)).collect();
        let v = if err.abs() < 0.3 { 0.2 } else { 0.0 };
        cmds[0] = Command { v, omega: 2.0 * err, mode: ControllerMode::Explore as u32, ..cmds[0] };
        world.step(&cmds);
    }
    panic!("robot 0 never got where it was sent");
}

/// Drives robot 0 straight up out of the base until it is at least `y` high.
fn leave_base(world: &mut World, y: f64) {
    steer_robot0(world, std::f64::consts::FRAC_PI_2, |w| w.pose(0)[1] >= y);
}

#[test]
fn predictive_resolution_repairs_in_the_base() {
    let s = ideal(ResolutionPolicy::Predictive, 2);
    let mut world = World::new(&s, 1).unwrap();
    leave_base(&mut world, 4.0);
    // Degrade robot 0's left motor below d0: detected, told to return.
    let mut c = world.coefficients(0);
    c.set_levels(LEFT, 55);
    world.set_coefficients(0, c);
    drive(&mut world, &[0.0, 0.0]);
    assert_eq!(world.resolution().detections.len(), 1);
    let d = &world.resolution().detections[0];
    assert_eq!((d.robot, d.kind, d.delta), (0, FaultKind::Motor, 0.55));
    assert!(world.observations()[0].has(swarm_protocol::message::obs_flags::MAINTENANCE));
    // Drive it down into the base: repaired at once, with a fresh start.
    steer_robot0(&mut world, -std::f64::consts::FRAC_PI_2, |w| w.resolution().repairs > 0);
    assert_eq!(world.resolution().repairs, 1);
    assert_eq!(world.coefficients(0).all(), [1.0, 1.0, 1.0]);
    assert!(world.observations()[0].has(swarm_protocol::message::obs_flags::RESET));
    assert_eq!(world.resolution().strandings, 0);
}

#[test]
fn predictive_resolution_strands_a_robot_whose_motors_fail_on_the_way() {
    let s = ideal(ResolutionPolicy::Predictive, 2);
    let mut world = World::new(&s, 1).unwrap();
    leave_base(&mut world, 4.0);
    let mut c = world.coefficients(0);
    c.set_levels(RIGHT, 50);
    world.set_coefficients(0, c);
    drive(&mut world, &[0.0, 0.0]);
    assert_eq!(world.resolution().detections.len(), 1);
    // Its right motor fails before it gets home.
    c.set_levels(RIGHT, 0);
    world.set_coefficients(0, c);
    drive(&mut world, &[0.2, 0.0]);
    assert_eq!(world.resolution().strandings, 1);
    let before = world.pose(0);
    for _ in 0..60 {
        drive(&mut world, &[0.2, 0.0]);
    }
    assert_eq!(world.pose(0), before, "a stranded robot does not move");
    assert_eq!(world.resolution().repairs, 0);
    assert_eq!(world.resolution().replacements, 0, "no replacement under T_P");
}

#[test]
fn reactive_resolution_leaves_an_obstacle_outside_the_base_and_spawns_a_replacement() {
    let s = ideal(ResolutionPolicy::Reactive, 3);
    let mut world = World::new(&s, 2).unwrap();
    leave_base(&mut world, 4.0);
    let hulk_at = world.pose(0);
    let mut c = world.coefficients(0);
    c.set_levels(SENSOR, 40);
    world.set_coefficients(0, c);
    drive(&mut world, &[0.0, 0.0, 0.0]);
    let r = world.resolution();
    assert_eq!((r.shutdowns, r.removals, r.replacements), (1, 0, 1));
    assert_eq!(r.detections[0].kind, FaultKind::Sensor);
    // The hulk stays where it stood; slot 0 now drives a fresh robot in the base.
    let hulks: Vec<_> = world.body_positions().filter(|(_, st)| *st == BodyState::Hulk).collect();
    assert_eq!(hulks.len(), 1);
    assert!((hulks[0].0.x - hulk_at[0]).abs() < 1e-12 && (hulks[0].0.y - hulk_at[1]).abs() < 1e-12);
    assert!(world.arena().in_base(&nalgebra::Point2::new(world.pose(0)[0], world.pose(0)[1])));
    assert_eq!(world.coefficients(0).all(), [1.0, 1.0, 1.0]);
    assert!(world.observations()[0].has(swarm_protocol::message::obs_flags::RESET));
}

#[test]
fn reactive_resolution_removes_a_robot_detected_in_the_base() {
    let s = ideal(ResolutionPolicy::Reactive, 3);
    let mut world = World::new(&s, 2).unwrap();
    let mut c = world.coefficients(1);
    c.set_levels(LEFT, 10);
    world.set_coefficients(1, c);
    drive(&mut world, &[0.0, 0.0, 0.0]);
    let r = world.resolution();
    assert_eq!((r.shutdowns, r.removals, r.replacements), (0, 1, 1));
    assert_eq!(world.body_positions().filter(|(_, st)| *st == BodyState::Hulk).count(), 0);
    assert_eq!(world.body_positions().filter(|(_, st)| *st == BodyState::Removed).count(), 1);
}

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
        if r.detections.iter().any(|d| d.kind == "motor" && d.delta > 0.0) {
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
