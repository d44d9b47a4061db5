//! Collisions: discs against the arena's boxes and against each other.
//!
//! Robots move one at a time, in robot-id order, against the others' current positions.
//! A proposed move is corrected by pushing the disc out of whatever it penetrates along
//! the contact normal (which keeps the tangential part of the motion: contact slides);
//! if a few rounds of that cannot free it (squeezed between two obstacles), the robot
//! stays where it was. Since every robot starts clear and only ever moves to a clear
//! position, no robot overlaps a robot or a wall, ever.

use nalgebra::Point2;

use crate::arena::Arena;

/// Rounds of push-out before giving up on a move.
const PUSH_ROUNDS: usize = 4;
/// Extra clearance left after a push-out, m: keeps contacts from re-penetrating by
/// rounding error.
const SKIN: f64 = 1e-6;
/// Overlap tolerated by the final check, m (far below anything physical).
pub const TOLERANCE: f64 = 1e-9;

/// Where a disc of `radius` ends up when it tries to move from `from` to `to`, given the
/// centres of every other disc of the same radius (`others`, skipping index `me`).
pub fn resolve_move(
    arena: &Arena,
    others: &[Point2<f64>],
    me: usize,
    radius: f64,
    from: Point2<f64>,
    to: Point2<f64>,
) -> Point2<f64> {
    let mut q = to;
    let reach = (to - from).norm() + 2.0 * radius;
    for _ in 0..PUSH_ROUNDS {
        let mut pushed = false;
        for i in 0..arena.walls.len() {
            let (closest, d) = arena.closest_wall_point(i, &q);
            if d < radius {
                if d <= 1e-12 {
                    return from; // centre inside a wall: never resolve by teleporting
                }
                q = closest + (q - closest) * ((radius + SKIN) / d);
                pushed = true;
            }
        }
        for (j, p) in others.iter().enumerate() {
            if j == me || (p.x - from.x).abs() > reach || (p.y - from.y).abs() > reach {
                continue;
            }
            let delta = q - p;
            let d = delta.norm();
            let min = 2.0 * radius;
            if d < min {
                if d <= 1e-12 {
                    return from;
                }
                q = p + delta * ((min + SKIN) / d);
                pushed = true;
            }
        }
        if !pushed {
            return q;
        }
    }
    if is_clear(arena, others, me, radius, &q) {
        q
    } else {
        from
    }
}

/// True if a disc at `q` overlaps neither a wall nor another disc.
pub fn is_clear(arena: &Arena, others: &[Point2<f64>], me: usize, radius: f64, q: &Point2<f64>) -> bool {
    arena.disc_is_clear(q, radius)
        && others.iter().enumerate().all(|(j, p)| j == me || (q - p).norm() >= 2.0 * radius - TOLERANCE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::Scenario;

    const R: f64 = 0.105;

    #[test]
    fn slides_along_a_wall() {
        let arena = Arena::new(&Scenario::default());
        let from = Point2::new(R + 0.01, 5.0);
        // Moving diagonally into the left wall keeps the y part of the motion.
        let q = resolve_move(&arena, &[from], 0, R, from, Point2::new(R - 0.03, 5.03));
        assert!((q.x - (R + SKIN)).abs() < 1e-9);
        assert!((q.y - 5.03).abs() < 1e-12);
    }

    #[test]
    fn never_overlaps_another_robot() {
        let arena = Arena::new(&Scenario::default());
        let others = [Point2::new(5.0, 5.0), Point2::new(5.0 + 2.0 * R + 0.02, 5.0)];
        let q = resolve_move(&arena, &others, 1, R, others[1], Point2::new(5.0 + 2.0 * R - 0.03, 5.01));
        assert!((q - others[0]).norm() >= 2.0 * R);
        assert!(q.y > 5.0, "slid around the contact");
    }

    #[test]
    fn squeezed_robot_stays_put() {
        let arena = Arena::new(&Scenario::default());
        // Pinned between the wall and a robot: any move into the gap is refused.
        let me = Point2::new(R + 0.001, 5.0);
        let other = Point2::new(3.0 * R + 0.002, 5.0);
        let q = resolve_move(&arena, &[me, other], 0, R, me, Point2::new(R + 0.03, 5.0));
        assert!(is_clear(&arena, &[me, other], 0, R, &q));
    }
}
