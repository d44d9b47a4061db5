//! The world state machine through its public API: start positions, refused commands,
//! degradation and the power equation.

use swarm_protocol::message::obs_flags;
use swarm_protocol::message::{NestReading, ObstacleReading, RobotReading};
use swarm_protocol::scenario::{FaultModel, MotorLoad};
use swarm_protocol::{Command, ControllerMode, Observation, Radio, Scenario};
use swarm_world::degradation::LEFT;
use swarm_world::power::PowerModel;
use swarm_world::{World, WorldError};

fn commands(world: &World, v: f64, omega: f64) -> Vec<Command> {
    (0..world.observations().len() as u32)
        .map(|i| Command { v, omega, mode: ControllerMode::Explore as u32, ..Command::idle(world.tick(), i) })
        .collect()
}

#[test]
fn robots_start_inside_the_base_without_overlap() {
    for n in [1, 5, 10, 20, 100, 200] {
        let mut s = Scenario::default();
        s.trial.robots = n;
        let w = World::new(&s, 1).unwrap();
        let pos: Vec<_> = w.body_positions().map(|(p, _)| p).collect();
        assert_eq!(pos.len(), n as usize);
        for (i, p) in pos.iter().enumerate() {
            assert!(w.arena().in_base(p) && w.arena().disc_is_clear(p, w.radius()));
            for q in &pos[i + 1..] {
                assert!((p - q).norm() >= 2.0 * w.radius());
            }
        }
    }
    let mut s = Scenario::default();
    s.trial.robots = 1000;
    assert!(matches!(World::new(&s, 1), Err(WorldError::BaseTooSmall { .. })));
}

#[test]
fn invalid_commands_are_counted_and_never_applied() {
    let s = Scenario::default();
    let mut w = World::new(&s, 1).unwrap();
    let before = w.pose(0);
    let mut cmds = commands(&w, 0.2, 0.0);
    cmds[0].v = f64::NAN;
    cmds[1].tick = 99;
    cmds.push(Command { robot: 77, ..cmds[2] });
    cmds.push(cmds[3]);
    cmds[4].action = 9;
    w.step(&cmds);
    let r = w.rejections();
    assert_eq!((r.non_finite, r.wrong_tick, r.unknown_robot, r.duplicate, r.bad_code), (1, 1, 1, 1, 1));
    assert_eq!(r.missing, 3, "robots 0, 1 and 4 had no valid command");
    assert_eq!(w.pose(0)[..2], before[..2]);
    assert_ne!(w.pose(2)[..2], World::new(&s, 1).unwrap().pose(2)[..2]);
}

#[test]
fn motor_afflicted_robots_degrade_and_stop() {
    let mut s = Scenario::default();
    s.degradation.faults = FaultModel::Motor { share: 1.0, p: 1.0 };
    s.trial.robots = 2;
    let mut w = World::new(&s, 1).unwrap();
    for _ in 0..(100 * 6) {
        let c = commands(&w, 0.0, 0.5);
        w.step(&c);
    }
    let r = w.reports();
    assert_eq!(r[0].coefficients, [0.0, 0.0, 1.0]);
    assert_eq!(r[0].motor_failed_at_s, Some(100.0));
    assert!(w.observations()[0].has(obs_flags::IMMOBILE));
    let before = w.pose(0);
    let c = commands(&w, 0.2, 0.0);
    w.step(&c);
    assert_eq!(before, w.pose(0), "a robot with failed motors does not move");
}

#[test]
fn energy_follows_the_power_equation() {
    let s = Scenario::default();
    let mut w = World::new(&s, 1).unwrap();
    for _ in 0..6 {
        let c = commands(&w, 0.0, 0.0);
        w.step(&c);
    }
    // Idle for one second: only Delta P_S = 1/5 * 1/300 was drawn.
    let e = w.reports()[0].energy_used;
    assert!((e - 0.2 / 300.0).abs() < 1e-15, "{e}");
}

#[test]
fn without_a_load_factor_every_motor_draws_full_load() {
    // power.load = "none": the paper's equation as printed, u = 1 moving or not.
    let mut s = Scenario::default();
    s.power.load = MotorLoad::None;
    let mut w = World::new(&s, 1).unwrap();
    let full = PowerModel::new(1.0).total([1.0, 1.0], [1.0, 1.0]);
    for _ in 0..6 {
        let c = commands(&w, 0.0, 0.0);
        w.step(&c);
        assert!((w.observations()[0].power - full).abs() < 1e-18);
    }
    // Idle for one second, yet both motors drew 75 % of their maximum, as at full speed.
    let e = w.reports()[0].energy_used;
    assert!((e - full).abs() < 1e-15, "{e}");
    assert!((full - (0.2 + 2.0 * 0.4 * 0.750_260) / 300.0).abs() < 1e-8, "{full}");
    // A degraded motor draws more, whatever it is asked to do.
    let mut worn = World::new(&s, 1).unwrap();
    let mut c = worn.coefficients(0);
    c.set_levels(LEFT, 50);
    worn.set_coefficients(0, c);
    let cmds = commands(&worn, 0.0, 0.0);
    worn.step(&cmds);
    assert!(worn.observations()[0].power > full);
}

/// What an observation says: its readings up to their counts (past them, nothing).
type Said = (
    u64,
    u32,
    u32,
    [f64; 3],
    [f64; 2],
    f64,
    Vec<ObstacleReading>,
    Vec<RobotReading>,
    [NestReading; 3],
    Radio,
);

fn said(obs: &[Observation]) -> Vec<Said> {
    let one = |o: &Observation| {
        let (r, n) = (o.robots().to_vec(), o.nests);
        (o.tick, o.robot, o.flags, o.pose, o.odometry, o.power, o.obstacles().to_vec(), r, n, o.radio)
    };
    obs.iter().map(one).collect()
}

/// `step_then` hands every slot's observation on once, whole (radio and noise included),
/// each piece's in slot order, and they are those `step` makes, whether it keeps them or
/// not: over one thread, and over two threads in pieces.
#[test]
fn observations_handed_on_as_they_are_made_are_the_ticks_own() {
    let mut s = Scenario::default();
    (s.trial.robots, s.arena.scale) = (600, 8.0);
    // a short range, so that the radios change from tick to tick as the robots move
    (s.communication.exchange, s.communication.range_m) = (swarm_protocol::Exchange::Local, 1.5);
    s.noise = swarm_protocol::scenario::NoiseConfig::TURTLEBOT3;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (len, count) = swarm_world::parallel::pieces(600);
            assert_eq!(count > 1, threads > 1);
            let (mut stepped, mut handed) = (World::new(&s, 3).unwrap(), World::new(&s, 3).unwrap());
            let mut radios_changed = 0;
            for tick in 0..12 {
                let before: Vec<_> = stepped.observations().iter().map(|o| o.radio).collect();
                // turning each its own way, so that neighbours part and meet
                let mut c = commands(&stepped, 0.3, 0.0);
                c.iter_mut().enumerate().for_each(|(i, c)| c.omega = (i % 7) as f64 * 0.4 - 1.2);
                let want = stepped.step(&c).to_vec();
                radios_changed += want.iter().zip(&before).filter(|(o, r)| o.radio != **r).count();
                let mut pieces = vec![Vec::new(); count];
                let then = |p: &mut Vec<_>, first, obs: &[Observation]| p.push((first, obs.to_vec()));
                // kept on even ticks, handed on only on odd ones
                handed.keep_observations(tick % 2 == 0);
                handed.step_then(&c, &mut pieces, then);
                if tick % 2 == 0 {
                    let kept = said(handed.observations());
                    assert_eq!(kept, said(&want), "{threads} threads, tick {tick}: those kept");
                } else {
                    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        handed.observations().len()
                    }));
                    assert!(read.is_err(), "tick {tick}: the observations not kept are not read");
                }
                for (k, runs) in pieces.iter().enumerate() {
                    let firsts: Vec<usize> = runs.iter().map(|r| r.0).collect();
                    let mut next = k * len;
                    for (first, obs) in runs {
                        assert_eq!(*first, next, "piece {k}'s runs in slot order, one after another");
                        let made = &want[next..next + obs.len()];
                        assert_eq!(said(obs), said(made), "{threads} threads, tick {tick}");
                        next += obs.len();
                    }
                    assert_eq!(next, ((k + 1) * len).min(600), "piece {k}: {firsts:?}");
                }
            }
            assert!(radios_changed > 0, "the radios changed");
        });
    }
}
