//! The swarm behaves as the paper's Table Bases says, over several seeds.
//!
//! Seeds 1..=5 are the evaluation seeds of these checks. Pooling follows the paper: every
//! robot slot of every replicate goes into one pool, and the median of the pool is "the
//! median resources per robot".

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};

const SEEDS: std::ops::RangeInclusive<u64> = 1..=5;

fn pool(n: u32, alg: Algorithm, arena: ArenaKind, faults: FaultModel) -> (Vec<u32>, Vec<u32>) {
    let (mut normal, mut faulty) = (Vec::new(), Vec::new());
    for seed in SEEDS {
        for r in trial(&scenario(n, alg, arena, faults), seed).robots {
            if r.afflicted {
                faulty.push(r.resources)
            } else {
                normal.push(r.resources)
            }
        }
    }
    (normal, faulty)
}

#[test]
fn gpf_ten_robots_in_the_open_deliver_like_the_paper() {
    let (normal, _) = pool(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::None);
    let m = pooled_median(&normal);
    // The paper: 10 per robot in 900 s.
    assert!((5.0..=15.0).contains(&m), "median {m}");
}

#[test]
fn the_constrained_arena_delivers_less_than_the_open_one() {
    for alg in [Algorithm::Gpf, Algorithm::Lpf] {
        for n in [10, 20] {
            let open: u32 = pool(n, alg, ArenaKind::Open, FaultModel::None).0.iter().sum();
            let constrained: u32 = pool(n, alg, ArenaKind::Constrained, FaultModel::None).0.iter().sum();
            assert!(constrained < open, "{alg:?} N={n}: constrained {constrained} vs open {open}");
        }
    }
}

#[test]
fn lpf_needs_more_than_five_robots() {
    let five = pooled_median(&pool(5, Algorithm::Lpf, ArenaKind::Open, FaultModel::None).0);
    let ten = pooled_median(&pool(10, Algorithm::Lpf, ArenaKind::Open, FaultModel::None).0);
    // The paper: 2 against 10.
    assert!(five <= 0.5 * ten, "LPF N=5 {five} vs N=10 {ten}");
}

#[test]
fn motor_faults_stop_their_robots_sensor_faults_are_milder() {
    let (normal, motor) =
        pool(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::Motor { share: 0.4, p: 0.33 });
    let m_motor = pooled_median(&motor);
    assert!(m_motor <= 2.0, "motor-afflicted robots collected {m_motor}");
    assert!(pooled_median(&normal) >= 5.0);
    let (_, sensor) = pool(10, Algorithm::Gpf, ArenaKind::Open, FaultModel::Sensor { share: 0.4, p: 0.33 });
    assert!(pooled_median(&sensor) > m_motor, "sensor faults are milder than motor faults");
}

#[test]
fn no_healthy_robot_is_stuck_for_over_30_seconds() {
    for alg in [Algorithm::Gpf, Algorithm::Lpf] {
        for arena in [ArenaKind::Open, ArenaKind::Constrained] {
            for n in [5, 10, 20] {
                for seed in 1..=3 {
                    let r = trial(&scenario(n, alg, arena, FaultModel::None), seed);
                    for robot in &r.robots {
                        assert!(
                            robot.longest_in_place_s <= 30.0,
                            "{alg:?} {arena:?} N={n} seed {seed}: robot {} stayed in place {} s",
                            robot.slot,
                            robot.longest_in_place_s
                        );
                    }
                }
            }
        }
    }
}
