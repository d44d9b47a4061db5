//! Fault resolution in the world, driven by hand: `T_P` repairs in the base or strands a
//! robot whose motors fail on the way, `T_R` leaves an obstacle or removes the robot and
//! spawns a replacement.

use swarm_protocol::scenario::{DetectorKind, FaultModel, ResolutionPolicy};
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
    let mut s = Scenario::default();
    s.trial.robots = robots;
    s.degradation.faults = FaultModel::None;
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
