//! Physics invariants over long runs: no robot ever overlaps a robot or a wall, and every
//! robot stays inside the arena, whatever it is commanded.

use crate::support::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};
use swarm_protocol::{Command, ControllerMode};
use swarm_world::World;

fn assert_invariants(world: &World, context: &str) {
    let r = world.radius();
    let arena = world.arena();
    let bodies: Vec<_> = world.body_positions().map(|(p, _)| p).collect();
    for (i, p) in bodies.iter().enumerate() {
        assert!(
            p.x >= r - 1e-9
                && p.x <= arena.width - r + 1e-9
                && p.y >= r - 1e-9
                && p.y <= arena.height - r + 1e-9,
            "{context}: robot {i} left the arena at {p:?}"
        );
        assert!(arena.disc_is_clear(p, r), "{context}: robot {i} overlaps a wall at {p:?}");
        for (j, q) in bodies.iter().enumerate().skip(i + 1) {
            let d = (p - q).norm();
            assert!(d >= 2.0 * r - 1e-9, "{context}: robots {i} and {j} overlap ({d} m apart)");
        }
    }
}

#[test]
fn random_commands_never_break_the_invariants() {
    for arena in [ArenaKind::Open, ArenaKind::Constrained] {
        for (n, seed) in [(20u32, 1u64), (60, 2)] {
            let s = scenario(n, Algorithm::Gpf, arena, FaultModel::Motor { share: 0.3, p: 0.33 });
            let mut world = World::new(&s, seed).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut cmds: Vec<Command> = (0..n).map(|i| Command::idle(0, i)).collect();
            for t in 0..3000u64 {
                for c in cmds.iter_mut() {
                    c.tick = t;
                    c.mode = ControllerMode::Explore as u32;
                    // Hold a random command for a while: long pushes into walls and crowds.
                    if rng.random_bool(0.05) {
                        c.v = rng.random_range(-0.3..0.3);
                        c.omega = rng.random_range(-3.0..3.0);
                    }
                }
                world.step(&cmds);
                assert_invariants(&world, &format!("{arena:?} N={n} tick {t}"));
            }
        }
    }
}

#[test]
fn the_foraging_swarm_never_breaks_the_invariants() {
    for (alg, arena) in [(Algorithm::Gpf, ArenaKind::Constrained), (Algorithm::Lpf, ArenaKind::Open)] {
        let s = scenario(20, alg, arena, FaultModel::All { p_min: 0.01, p_max: 0.15 });
        let mut sim = swarm_orchestrator::Simulation::new(&s, 3).unwrap();
        while !sim.is_done() {
            sim.step();
            let w = sim.world();
            assert_invariants(w, &format!("{alg:?} {arena:?} tick {}", w.tick()))
        }
    }
}
