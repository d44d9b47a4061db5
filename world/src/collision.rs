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
use crate::grid::Grid;

/// Rounds of push-out before giving up on a move.
const PUSH_ROUNDS: usize = 4;
/// Extra clearance left after a push-out, m: keeps contacts from re-penetrating by
/// rounding error.
const SKIN: f64 = 1e-6;
/// Overlap tolerated by the final check, m (far below anything physical).
pub const TOLERANCE: f64 = 1e-9;

/// The other discs a moving disc may meet: their centres now, and a grid of where they
/// were when it was built. None has moved more than `drift` along either axis since, so
/// a query widened by `drift` finds every disc a scan of the centres would.
#[derive(Clone, Copy, Debug)]
pub struct Discs<'a> {
    /// Every disc's centre (index = body).
    pub centres: &'a [Point2<f64>],
    /// The centres when the grid was built.
    pub grid: &'a Grid,
    /// How far any centre has moved since, along either axis, at most, m.
    pub drift: f64,
}

impl Discs<'_> {
    /// Sets `out` to the discs whose centres may lie within `reach` of `p` along both
    /// axes, in no particular order.
    pub fn near(&self, p: Point2<f64>, reach: f64, out: &mut Vec<u32>) {
        self.grid.near(p, reach + self.drift, out);
    }
}

/// Where a disc of `radius` ends up when it tries to move from `from` to `to`, given the
/// other discs of the same radius (`discs`, skipping index `me`); `near` is scratch.
pub fn resolve_move(
    arena: &Arena,
    discs: &Discs<'_>,
    me: usize,
    radius: f64,
    (from, to): (Point2<f64>, Point2<f64>),
    near: &mut Vec<u32>,
) -> Point2<f64> {
    let others = discs.centres;
    let mut q = to;
    let reach = (to - from).norm() + 2.0 * radius;
    // The discs a scan of every disc would push against, in its (index) order.
    discs.near(from, reach, near);
    near.retain(|&j| {
        let p = &others[j as usize];
        !(j as usize == me || (p.x - from.x).abs() > reach || (p.y - from.y).abs() > reach)
    });
    near.sort_unstable();
    for _ in 0..PUSH_ROUNDS {
        let mut pushed = false;
        for i in 0..arena.walls.len() {
            if arena.wall_beyond(i, &q, radius) {
                continue;
            }
            let (closest, d) = arena.closest_wall_point(i, &q);
            if d < radius {
                if d <= 1e-12 {
                    return from; // centre inside a wall: never resolve by teleporting
                }
                q = closest + (q - closest) * ((radius + SKIN) / d);
                pushed = true;
            }
        }
        for &j in near.iter() {
            let p = &others[j as usize];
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
    discs.near(q, 2.0 * radius, near);
    if is_clear(arena, others, near.iter().map(|&j| j as usize), me, radius, &q) {
        q
    } else {
        from
    }
}

/// How far every other disc may still move, along either axis, before the move from
/// `from` to `to` could meet one (less a rounding's slack): `None` if it meets a wall or
/// may meet a disc already. While every disc has moved less than that since
/// `discs.grid` was built, the move meets nothing and [`resolve_move`] returns `to`
/// exactly (its first round pushes nothing): so the moves that meet nothing can be
/// found over threads before the others are resolved one at a time. Looks `look` m
/// beyond the move's reach (the margin is at most that); `discs.drift` must be 0 (the
/// grid's positions are then the centres).
pub fn free_margin(
    arena: &Arena,
    discs: &Discs<'_>,
    me: usize,
    radius: f64,
    (from, to): (Point2<f64>, Point2<f64>),
    look: f64,
) -> Option<f64> {
    // The first round of `resolve_move`, with the same expressions.
    let reach = (to - from).norm() + 2.0 * radius;
    if (0..arena.walls.len())
        .any(|i| !arena.wall_beyond(i, &to, radius) && arena.closest_wall_point(i, &to).1 < radius)
    {
        return None;
    }
    debug_assert_eq!(discs.drift, 0.0, "the grid's positions are the centres");
    let mut margin = look;
    for (items, centres) in discs.grid.rows(from, reach + look) {
        for (&j, p) in items.iter().zip(centres) {
            if j as usize == me {
                continue;
            }
            let apart = (p.x - from.x).abs().max((p.y - from.y).abs());
            if apart <= reach {
                return None;
            }
            margin = margin.min(apart - reach);
        }
    }
    Some(margin - TOLERANCE)
}

/// True if a disc at `q` overlaps neither a wall nor another disc of `others` (those of
/// `near` are checked, skipping `me`: every index, or a grid's candidates around `q`).
pub fn is_clear(
    arena: &Arena,
    others: &[Point2<f64>],
    near: impl IntoIterator<Item = usize>,
    me: usize,
    radius: f64,
    q: &Point2<f64>,
) -> bool {
    arena.disc_is_clear(q, radius)
        && near.into_iter().all(|j| j == me || (q - others[j]).norm() >= 2.0 * radius - TOLERANCE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use swarm_protocol::Scenario;

    const R: f64 = 0.105;

    /// Disc `me` of `centres` tries to move to `to`, against a grid of cells `cell` wide.
    fn moved(arena: &Arena, centres: &[Point2<f64>], me: usize, to: Point2<f64>, cell: f64) -> Point2<f64> {
        let mut grid = Grid::default();
        grid.rebuild([0.0, 0.0, arena.width, arena.height], cell, centres.iter().copied().enumerate());
        let discs = Discs { centres, grid: &grid, drift: 0.0 };
        resolve_move(arena, &discs, me, R, (centres[me], to), &mut Vec::new())
    }

    #[test]
    fn slides_along_a_wall() {
        let arena = Arena::new(&Scenario::default());
        let from = Point2::new(R + 0.01, 5.0);
        // Moving diagonally into the left wall keeps the y part of the motion.
        let q = moved(&arena, &[from], 0, Point2::new(R - 0.03, 5.03), 1.0);
        assert!((q.x - (R + SKIN)).abs() < 1e-9);
        assert!((q.y - 5.03).abs() < 1e-12);
    }

    #[test]
    fn never_overlaps_another_robot() {
        let arena = Arena::new(&Scenario::default());
        let others = [Point2::new(5.0, 5.0), Point2::new(5.0 + 2.0 * R + 0.02, 5.0)];
        let q = moved(&arena, &others, 1, Point2::new(5.0 + 2.0 * R - 0.03, 5.01), 1.0);
        assert!((q - others[0]).norm() >= 2.0 * R);
        assert!(q.y > 5.0, "slid around the contact");
    }

    #[test]
    fn squeezed_robot_stays_put() {
        let arena = Arena::new(&Scenario::default());
        // Pinned between the wall and a robot: any move into the gap is refused.
        let me = Point2::new(R + 0.001, 5.0);
        let other = Point2::new(3.0 * R + 0.002, 5.0);
        let q = moved(&arena, &[me, other], 0, Point2::new(R + 0.03, 5.0), 1.0);
        assert!(is_clear(&arena, &[me, other], 0..2, 0, R, &q));
    }

    /// 80 clear discs in the arena's 3 m x 3 m corner, and `ticks` random steps of each,
    /// at most `step` m along either axis.
    fn crowd(seed: u64, ticks: usize, step: f64) -> (Arena, Vec<Point2<f64>>, Vec<Point2<f64>>) {
        let arena = Arena::new(&Scenario::default());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut start: Vec<Point2<f64>> = Vec::new();
        while start.len() < 80 {
            let p = Point2::new(rng.random_range(R..3.0 - R), rng.random_range(R..3.0 - R));
            if is_clear(&arena, &start, 0..start.len(), usize::MAX, R, &p) {
                start.push(p);
            }
        }
        let steps = (0..ticks * start.len())
            .map(|_| Point2::new(rng.random_range(-step..step), rng.random_range(-step..step)))
            .collect();
        (arena, start, steps)
    }

    /// The crowd moves one disc at a time, as the world's tick does, tick after tick,
    /// against a grid of `cell` built before each tick's first move (widened by the drift
    /// so far); with `shortcut`, a move whose [`free_margin`] exceeds the drift is taken
    /// as it is. The final centres, and how many moves took the shortcut.
    fn walk(
        (arena, start, steps): &(Arena, Vec<Point2<f64>>, Vec<Point2<f64>>),
        cell: f64,
        shortcut: bool,
    ) -> (Vec<Point2<f64>>, usize) {
        let (mut centres, mut grid, mut near) = (start.clone(), Grid::default(), Vec::new());
        let mut free = 0;
        for step in steps.chunks(start.len()) {
            grid.rebuild([0.0, 0.0, arena.width, arena.height], cell, centres.iter().copied().enumerate());
            let still = Discs { centres: &centres, grid: &grid, drift: 0.0 };
            let margins: Vec<Option<f64>> = (0..centres.len())
                .map(|me| {
                    let mv = (centres[me], centres[me] + step[me].coords);
                    free_margin(arena, &still, me, R, mv, 2.0 * R).filter(|_| shortcut)
                })
                .collect();
            let mut drift = 0.0f64;
            for me in 0..centres.len() {
                let (from, target) = (centres[me], centres[me] + step[me].coords);
                let to = match margins[me] {
                    Some(margin) if drift < margin => {
                        free += 1;
                        target
                    }
                    _ => {
                        let discs = Discs { centres: &centres, grid: &grid, drift };
                        resolve_move(arena, &discs, me, R, (from, target), &mut near)
                    }
                };
                drift = drift.max((to.x - from.x).abs()).max((to.y - from.y).abs());
                centres[me] = to;
            }
        }
        (centres, free)
    }

    /// Against a stale grid, the moves are those against one cell holding every disc,
    /// bit for bit.
    #[test]
    fn moves_against_a_stale_grid_are_those_against_every_disc() {
        let crowd = crowd(11, 20, 0.3);
        let (every, _) = walk(&crowd, 1e9, false);
        assert_eq!(walk(&crowd, 0.25, false).0, every);
        assert_eq!(walk(&crowd, 0.05, false).0, every);
        assert_ne!(every, crowd.1, "the crowd moved");
    }

    /// Taking the moves with a free margin as they are changes no move, bit for bit,
    /// at a tick's steps (a few cm) and at steps longer than the margin looks.
    #[test]
    fn moves_with_a_free_margin_are_those_resolved() {
        for (seed, step) in [(12, 0.03), (13, 0.3)] {
            let crowd = crowd(seed, 60, step);
            let (resolved, none) = walk(&crowd, 1e9, false);
            let (shortcut, free) = walk(&crowd, 0.25, true);
            assert_eq!(none, 0);
            assert_eq!(shortcut, resolved, "steps of {step} m");
            let moves = crowd.2.len();
            assert!(free > 0 && free < moves, "{free} of {moves} moves free at steps of {step} m");
        }
    }
}
