//! Physics invariants over long runs of random commands: no robot ever overlaps a robot or
//! a wall, and every robot stays inside the arena.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};
use swarm_protocol::{Command, ControllerMode, Scenario};
use swarm_world::{invariants, World};

fn scenario(robots: u32, algorithm: Algorithm, arena: ArenaKind, faults: FaultModel) -> Scenario {
    let mut s = Scenario::default();
    s.trial.robots = robots;
    s.trial.algorithm = algorithm;
    s.trial.arena = arena;
    s.degradation.faults = faults;
    s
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
                if let Some(v) = invariants::violation(&world) {
                    panic!("{arena:?} N={n} tick {t}: {v}");
                }
            }
        }
    }
}
