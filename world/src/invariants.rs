//! The physical invariants every tick must keep, whatever the robots are commanded: each
//! robot inside the arena, clear of every wall, and no two robots overlapping.

use crate::world::World;

/// Slack for floating-point contact, m.
const SLACK: f64 = 1e-9;

/// The first invariant `world` breaks, described, or `None`.
///
/// ```
/// use swarm_protocol::Scenario;
/// use swarm_world::{invariants, World};
/// let world = World::new(&Scenario::default(), 1).unwrap();
/// assert_eq!(invariants::violation(&world), None);
/// ```
pub fn violation(world: &World) -> Option<String> {
    let r = world.radius();
    let arena = world.arena();
    let bodies: Vec<_> = world.body_positions().map(|(p, _)| p).collect();
    for (i, p) in bodies.iter().enumerate() {
        let inside = p.x >= r - SLACK
            && p.x <= arena.width - r + SLACK
            && p.y >= r - SLACK
            && p.y <= arena.height - r + SLACK;
        if !inside {
            return Some(format!("robot {i} left the arena at {p:?}"));
        }
        if !arena.disc_is_clear(p, r) {
            return Some(format!("robot {i} overlaps a wall at {p:?}"));
        }
        for (j, q) in bodies.iter().enumerate().skip(i + 1) {
            let d = (p - q).norm();
            if d < 2.0 * r - SLACK {
                return Some(format!("robots {i} and {j} overlap ({d} m apart)"));
            }
        }
    }
    None
}
