//! Physics invariants over a whole foraging trial: no robot ever overlaps a robot or a
//! wall, and every robot stays inside the arena (random commands: world/tests/physics.rs).

use crate::support::*;
use swarm_protocol::scenario::{Algorithm, ArenaKind, FaultModel};
use swarm_world::invariants;

#[test]
fn the_foraging_swarm_never_breaks_the_invariants() {
    for (alg, arena) in [(Algorithm::Gpf, ArenaKind::Constrained), (Algorithm::Lpf, ArenaKind::Open)] {
        let s = scenario(20, alg, arena, FaultModel::All { p_min: 0.01, p_max: 0.15 });
        let mut sim = swarm_orchestrator::Simulation::new(&s, 3).unwrap();
        while !sim.is_done() {
            sim.step();
            let w = sim.world();
            if let Some(v) = invariants::violation(w) {
                panic!("{alg:?} {arena:?} tick {}: {v}", w.tick());
            }
        }
    }
}
