//! What a robot's 360 degree range sensor reports, with line of sight.
//!
//! Instead of casting rays, the sensor is computed exactly from closest points: for every
//! wall box and every other robot within the degraded range `r = r_max sqrt(d_S)`, the
//! closest point of its surface, as the shortest return of a dense laser scan would give
//! it. That costs one point projection per box and one distance per nearby robot (the
//! world's [`crate::grid::Grid`] hands over the candidates), where a 36-ray scan costs 36
//! ray casts against everything (see docs/spec/READING.md: the benchmark rules that out).

use nalgebra::Point2;
use swarm_protocol::message::{NestReading, ObstacleReading};
use swarm_protocol::{Observation, RobotId, NEST_COUNT};

use crate::arena::Arena;
use crate::bearing::Frame;
use crate::grid::Grid;
use crate::heading::Heading;
use crate::nearest::{keep_obstacles, keep_robots, key, sort_hits, Found};

/// The paper's sensing-range equation, `r = r_max sqrt(d_S)`.
///
/// ```
/// use swarm_world::sensing::sensing_range;
/// assert_eq!(sensing_range(4.0, 0.25), 2.0);
/// ```
pub fn sensing_range(r_max: f64, d_s: f64) -> f64 {
    r_max * d_s.sqrt()
}

/// A body as the sensor sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seen {
    /// Centre.
    pub pos: Point2<f64>,
    /// The slot whose agent drives it (a live robot), or `None` for an abandoned hulk,
    /// which is only an obstacle.
    pub slot: Option<RobotId>,
}

/// The bodies around the sensing one.
#[derive(Clone, Copy, Debug)]
pub struct Around<'a> {
    /// Every body.
    pub bodies: &'a [Seen],
    /// The positions of `bodies`, by index, binned in cells of any size (the world's
    /// sensing grid): the candidates come from it, in its order, with their positions.
    pub grid: &'a Grid,
    /// The sensing body's index.
    pub me: usize,
}

/// How far a body senses, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranges {
    /// Walls and robots: the degraded range `r`.
    pub bodies: f64,
    /// Nests, by their edge: `max(r, sensing.nest_min_range)`.
    pub nests: f64,
}

impl Ranges {
    /// One range for everything.
    pub fn all(range: f64) -> Self {
        Self { bodies: range, nests: range }
    }
}

/// Fills the sensed part of `obs` (obstacles, robots, nests) for body `around.me`.
pub fn sense(
    arena: &Arena,
    around: &Around<'_>,
    heading: Heading,
    radius: f64,
    ranges: Ranges,
    obs: &mut Observation,
    found: &mut Found,
) {
    let frame = Frame { p: around.bodies[around.me].pos, sin_h: heading.sin, cos_h: heading.cos };
    sense_walls(arena, &frame, radius, ranges.bodies, found);
    sense_robots(arena, around, &frame, radius, ranges.bodies, found);
    keep_robots(found, ranges.bodies, |j| around.bodies[j as usize].slot, obs);
    keep_obstacles(found, radius, obs);
    sense_nests(arena, &frame, ranges.nests, obs);
}

/// The closest point of every wall box within `range`, as an obstacle, by (distance,
/// index).
fn sense_walls(arena: &Arena, frame: &Frame, radius: f64, range: f64, found: &mut Found) {
    let p = frame.p;
    found.walls.clear();
    for i in (0..arena.walls.len()).filter(|&i| !arena.wall_beyond(i, &p, range)) {
        let (closest, d) = arena.closest_wall_point(i, &p);
        if d <= range {
            let distance = (d - radius).max(0.0);
            let direction = frame.direction(closest.x - p.x, closest.y - p.y, d);
            found.walls.push((ObstacleReading { distance, direction }, key(distance, i)));
        }
    }
    found.walls.sort_unstable_by_key(|w| w.1);
}

/// Every other body in line of sight whose centre is within `range + radius` (its surface
/// within `range`), as a hit, and the hits by (centre distance, index).
fn sense_robots(
    arena: &Arena,
    around: &Around<'_>,
    frame: &Frame,
    radius: f64,
    range: f64,
    found: &mut Found,
) {
    let p = frame.p;
    let reach = range + radius;
    let reach2 = reach * reach;
    let in_sight = (!arena.occluders.is_empty()).then_some(|q: Point2<f64>| arena.line_of_sight(&p, &q));
    found.hits.find(frame, around.grid.rows(p, reach), reach2, around.me as u32, in_sight);
    sort_hits(found);
}

/// Each nest whose edge is within `range` with line of sight to its nearest point. An
/// arena of more nests than an observation holds reports the [`NEST_COUNT`] nearest
/// visible ones (ties: the first), still in the scenario's order, so the nearest visible
/// nest, which the controller heads for, is always among them.
fn sense_nests(arena: &Arena, frame: &Frame, range: f64, obs: &mut Observation) {
    let p = frame.p;
    let reading = |nest: &crate::arena::Nest| {
        let to_centre = nest.center - p;
        let dc = to_centre.norm();
        let edge = (dc - nest.radius).max(0.0);
        let nearest_point = if dc > nest.radius { p + to_centre * (edge / dc) } else { p };
        let visible = edge <= range && arena.line_of_sight(&p, &nearest_point);
        if visible {
            NestReading {
                visible: 1,
                _pad: 0,
                distance: edge,
                direction: frame.direction(to_centre.x, to_centre.y, dc),
            }
        } else {
            NestReading::default()
        }
    };
    if arena.nests.len() <= NEST_COUNT {
        for (k, nest) in arena.nests.iter().enumerate() {
            obs.nests[k] = reading(nest);
        }
        obs.nests[arena.nests.len()..].fill(NestReading::default());
        return;
    }
    let mut seen: Vec<(usize, NestReading)> =
        arena.nests.iter().map(reading).enumerate().filter(|(_, r)| r.visible != 0).collect();
    seen.sort_by(|a, b| a.1.distance.total_cmp(&b.1.distance).then(a.0.cmp(&b.0)));
    seen.truncate(NEST_COUNT);
    seen.sort_by_key(|(k, _)| *k);
    obs.nests = [NestReading::default(); NEST_COUNT];
    for (slot, (_, r)) in seen.into_iter().enumerate() {
        obs.nests[slot] = r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::message::RobotReading;
    use swarm_protocol::scenario::ArenaKind;
    use swarm_protocol::Scenario;

    const R: f64 = 0.105;

    /// Senses for body 0, heading 0, with every body a candidate (binned in one cell).
    fn sense_all(arena: &Arena, bodies: &[Seen], ranges: Ranges, obs: &mut Observation) {
        let mut grid = Grid::default();
        grid.rebuild([0.0, 0.0, 0.0, 0.0], 1.0, bodies.iter().map(|b| b.pos).enumerate());
        let around = Around { bodies, grid: &grid, me: 0 };
        sense(arena, &around, Heading::new(0.0), R, ranges, obs, &mut Found::default());
    }

    #[test]
    fn range_equation_closed_form() {
        assert_eq!(sensing_range(4.0, 1.0), 4.0);
        assert!((sensing_range(4.0, 0.63) - 4.0 * 0.63f64.sqrt()).abs() < 1e-15);
        assert!((sensing_range(4.0, 0.63) - 3.174_901).abs() < 1e-6);
        assert!((sensing_range(4.0, 0.5) - 2.828_427).abs() < 1e-6);
        assert_eq!(sensing_range(4.0, 0.0), 0.0);
    }

    #[test]
    fn sees_walls_robots_and_nests_within_range_only() {
        let arena = Arena::new(&Scenario::default());
        let bodies = [
            Seen { pos: Point2::new(5.0, 5.5), slot: Some(0) },
            Seen { pos: Point2::new(6.0, 5.5), slot: Some(1) },
            Seen { pos: Point2::new(5.0, 3.0), slot: None },
            Seen { pos: Point2::new(9.5, 1.0), slot: Some(3) },
        ];
        let mut obs = Observation::empty(0, 0);
        sense_all(&arena, &bodies, Ranges::all(4.0), &mut obs);
        let robots = obs.robots();
        assert_eq!(robots.len(), 1, "the hulk is no robot, robot 3 is out of range");
        assert_eq!(robots[0].id, 1);
        assert!((robots[0].distance - 1.0).abs() < 1e-12);
        assert!((robots[0].direction[0] - 1.0).abs() < 1e-12 && robots[0].direction[1].abs() < 1e-12);
        // Nearest obstacle: robot 1 at 1 - 2R; then the hulk at 2.5 - 2R, then walls.
        let o = obs.obstacles();
        assert!((o[0].distance - (1.0 - 2.0 * R)).abs() < 1e-12);
        assert!((o[1].distance - (2.5 - 2.0 * R)).abs() < 1e-12);
        assert!((o[1].bearing() + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Nest (5, 8) edge is 1.5 m away straight to the left of a robot facing +x.
        assert_eq!(obs.nests[1].visible, 1);
        assert!((obs.nests[1].distance - 1.5).abs() < 1e-12);
        assert!((obs.nests[1].bearing() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // With a degraded sensor (r = 1.2 m) the hulk and the nest vanish.
        sense_all(&arena, &bodies, Ranges::all(1.2), &mut obs);
        assert_eq!(obs.nests[1].visible, 0);
        assert!(obs.obstacles().iter().all(|o| o.distance <= 1.2));
        assert_eq!(obs.obstacle_count, 1);
        // A nest range of its own (sensing.nest_min_range) shows the nest, nothing else.
        sense_all(&arena, &bodies, Ranges { bodies: 1.2, nests: 1.5 }, &mut obs);
        assert_eq!(obs.nests[1].visible, 1);
        assert_eq!(obs.obstacle_count, 1);
        // A failed sensor (r = 0) with nest_min_range 0.5 finds a nest 0.5 m off its edge.
        sense_all(&arena, &bodies, Ranges { bodies: 0.0, nests: 0.5 }, &mut obs);
        assert_eq!(obs.nests[1].visible, 0, "1.5 m off");
        assert_eq!(obs.robot_count, 0);
    }

    #[test]
    fn of_five_nests_the_three_nearest_visible_are_reported_in_order() {
        let mut s = Scenario::default();
        s.arena.nests = vec![[1.5, 8.0], [5.0, 8.0], [8.5, 8.0], [2.0, 4.5], [8.0, 4.5]];
        let arena = Arena::new(&s);
        let bodies = [Seen { pos: Point2::new(7.0, 5.0), slot: Some(0) }];
        let mut obs = Observation::empty(0, 0);
        sense_all(&arena, &bodies, Ranges::all(4.5), &mut obs);
        // Edges: nest 4 at 0.12, nest 2 at 2.35, nest 1 at 2.61, nest 3 at 4.02 (visible,
        // the fourth nearest), nest 0 out of range: 1, 2, 4 in the scenario's order.
        let d: Vec<f64> = obs.nests.iter().map(|n| n.distance).collect();
        assert!(obs.nests.iter().all(|n| n.visible == 1));
        assert!((d[0] - (2.0f64.hypot(3.0) - 1.0)).abs() < 1e-12, "{d:?}");
        assert!((d[1] - (1.5f64.hypot(3.0) - 1.0)).abs() < 1e-12, "{d:?}");
        assert!((d[2] - (1.0f64.hypot(0.5) - 1.0)).abs() < 1e-12, "{d:?}");
        // Out of sight of all but one: that one first, the rest empty.
        sense_all(&arena, &bodies, Ranges::all(0.5), &mut obs);
        assert_eq!(obs.nests.iter().map(|n| n.visible).collect::<Vec<_>>(), [1, 0, 0]);
    }

    #[test]
    fn blocks_hide_robots_in_the_next_corridor() {
        let mut s = Scenario::default();
        s.trial.arena = ArenaKind::Constrained;
        let arena = Arena::new(&s);
        let bodies = [
            Seen { pos: Point2::new(2.0, 4.0), slot: Some(0) },
            Seen { pos: Point2::new(5.0, 4.0), slot: Some(1) },
        ];
        let mut obs = Observation::empty(0, 0);
        sense_all(&arena, &bodies, Ranges::all(4.0), &mut obs);
        assert_eq!(obs.robot_count, 0);
        // The corridor walls are 1 m to either side.
        assert!((obs.obstacles()[0].distance - (1.0 - R)).abs() < 1e-12);
    }

    /// The sensor as a scan of the walls, then of every body in index order, computes it,
    /// inserting each reading after the equally near ones: the reference [`Found`] must
    /// match.
    fn scan(arena: &Arena, bodies: &[Seen], me: usize, heading: f64, range: f64) -> Observation {
        fn insert<T: Copy>(items: &mut [T], count: &mut u32, item: T, key: impl Fn(&T) -> f64) {
            let (cap, n) = (items.len(), *count as usize);
            let mut at = n;
            while at > 0 && key(&items[at - 1]) > key(&item) {
                at -= 1;
            }
            if at < cap {
                items.copy_within(at..n.min(cap - 1), at + 1);
                items[at] = item;
                *count = (n + 1).min(cap) as u32;
            }
        }
        let (sin_h, cos_h) = heading.sin_cos();
        let frame = Frame { p: bodies[me].pos, sin_h, cos_h };
        let p = frame.p;
        let mut obs = Observation::empty(0, 0);
        for i in 0..arena.walls.len() {
            let (closest, d) = arena.closest_wall_point(i, &p);
            if d <= range {
                let direction = frame.direction(closest.x - p.x, closest.y - p.y, d);
                let o = ObstacleReading { distance: (d - R).max(0.0), direction };
                insert(&mut obs.obstacles, &mut obs.obstacle_count, o, |o| o.distance);
            }
        }
        for (j, other) in bodies.iter().enumerate() {
            let (dx, dy) = (other.pos.x - p.x, other.pos.y - p.y);
            let d2 = dx * dx + dy * dy;
            if j == me || d2 > (range + R) * (range + R) || !arena.line_of_sight(&p, &other.pos) {
                continue;
            }
            let d = d2.sqrt();
            let direction = frame.direction(dx, dy, d);
            let o = ObstacleReading { distance: (d - 2.0 * R).max(0.0), direction };
            insert(&mut obs.obstacles, &mut obs.obstacle_count, o, |o| o.distance);
            if let (Some(id), true) = (other.slot, d <= range) {
                let r = RobotReading { id, _pad: 0, distance: d, direction };
                insert(&mut obs.robots, &mut obs.robot_count, r, |r| r.distance);
            }
        }
        obs
    }

    /// Sensing from a grid's candidates (in the grid's order) reads what a scan of every
    /// body reads, bit for bit, in crowds of random ranges, hulks, bodies out of the
    /// arena and equal distances: among blocks, and in the middle of an open arena, where
    /// most bodies sense no wall (the obstacles are then taken straight from the hits).
    #[test]
    fn a_grid_s_candidates_sense_what_a_scan_of_every_body_does() {
        for (kind, scale, offset) in [(ArenaKind::Constrained, 1.0, 0.0), (ArenaKind::Open, 3.0, 10.0)] {
            grid_s_candidates_sense_what_a_scan_does(kind, scale, offset);
        }
    }

    fn grid_s_candidates_sense_what_a_scan_does(kind: ArenaKind, scale: f64, offset: f64) {
        use rand::{Rng, SeedableRng};
        use rand_chacha::ChaCha8Rng;
        let mut s = Scenario::default();
        s.trial.arena = kind;
        s.arena.scale = scale;
        let arena = Arena::new(&s);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (mut grid, mut found) = (Grid::default(), Found::default());
        for crowd in [20u32, 300, 1500] {
            let bodies: Vec<Seen> = (0..crowd)
                .map(|i| {
                    let pos = match i % 50 {
                        0 | 1 => crate::body::NOWHERE,
                        // 0.5 m apart in a row: ties among the distances.
                        2..=19 => Point2::new(offset + 0.5 * f64::from(i % 50), offset + 9.0),
                        _ => Point2::new(
                            offset + rng.random_range(0.0..10.0),
                            offset + rng.random_range(0.0..10.0),
                        ),
                    };
                    Seen { pos, slot: (i % 7 != 0).then_some(i) }
                })
                .collect();
            let area = [0.0, 0.0, arena.width, arena.height];
            grid.rebuild(area, 4.0 + R, bodies.iter().map(|b| b.pos).enumerate());
            for me in 0..bodies.len() {
                let (range, heading) = (rng.random_range(0.0..4.0), rng.random_range(-3.0..3.0));
                let mut obs = Observation::empty(0, 0);
                let around = Around { bodies: &bodies, grid: &grid, me };
                sense(&arena, &around, Heading::new(heading), R, Ranges::all(range), &mut obs, &mut found);
                let reference = scan(&arena, &bodies, me, heading, range);
                let (got, want) = (format!("{:?}", obs.obstacles()), format!("{:?}", reference.obstacles()));
                assert_eq!(got, want, "{kind:?} {me}");
                let (got, want) = (format!("{:?}", obs.robots()), format!("{:?}", reference.robots()));
                assert_eq!(got, want, "{kind:?} {me}");
            }
        }
    }
}
