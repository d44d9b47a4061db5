//! The arena: outer walls, wall rectangles (the constrained preset's blocks and the
//! scenario's walls), the base rectangle and the resource nests.

use nalgebra::{Point2, Vector2};
use parry2d::bounding_volume::Aabb;
use parry2d::query::{PointQuery, Ray, RayCast};
use swarm_protocol::scenario::{Base, Occlusion};
use swarm_protocol::Scenario;

/// A resource nest: an inexhaustible disc on the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nest {
    /// Centre, m.
    pub center: Point2<f64>,
    /// Radius, m.
    pub radius: f64,
}

impl Nest {
    /// Distance from `p` to the nest's edge, 0 inside (docs/spec/READING.md: "distance to a nest").
    pub fn edge_distance(&self, p: &Point2<f64>) -> f64 {
        ((p - self.center).norm() - self.radius).max(0.0)
    }
}

/// The static geometry of one trial, scaled as the scenario says.
#[derive(Clone, Debug)]
pub struct Arena {
    /// Width (x extent), m.
    pub width: f64,
    /// Height (y extent), m.
    pub height: f64,
    /// The base rectangle (the paper's: the strip `0 <= y <= base_height`).
    pub base: Base,
    /// The nests, in the scenario's order.
    pub nests: Vec<Nest>,
    /// Every solid box: the four outer walls (as boxes outside the arena), then the
    /// constrained preset's blocks (if placed), then the scenario's walls. Robots collide
    /// with all of them.
    pub walls: Vec<Aabb>,
    /// The boxes that block line of sight (every box but the outer walls, if occlusion
    /// is on).
    pub occluders: Vec<Aabb>,
}

/// Thickness of the boxes that stand for the outer walls, m (any positive value works).
const OUTER_WALL_THICKNESS: f64 = 1.0;

/// How much more than a reach a wall's gap along one axis must be for
/// [`Arena::wall_beyond`] to rule the wall out, m: far above the rounding of a distance
/// (ulps of coordinates below 10^6 m), far below anything a robot senses or meets.
pub const WALL_SLACK: f64 = 1e-6;

impl Arena {
    /// Builds the arena the scenario describes.
    pub fn new(scenario: &Scenario) -> Self {
        let a = &scenario.arena;
        let k = a.scale;
        let (w, h) = (a.width * k, a.height * k);
        let t = OUTER_WALL_THICKNESS;
        let aabb = |x0: f64, y0: f64, x1: f64, y1: f64| Aabb::new(Point2::new(x0, y0), Point2::new(x1, y1));
        let mut walls = vec![
            aabb(-t, -t, 0.0, h + t),
            aabb(w, -t, w + t, h + t),
            aabb(-t, -t, w + t, 0.0),
            aabb(-t, h, w + t, h + t),
        ];
        let blocks: Vec<Aabb> = a
            .placed_walls(scenario.trial.arena)
            .iter()
            .map(|b| aabb(b[0] * k, b[1] * k, b[2] * k, b[3] * k))
            .collect();
        walls.extend(blocks.iter().copied());
        let occluders = match scenario.sensing.occlusion {
            Occlusion::Walls => blocks,
            Occlusion::None => Vec::new(),
        };
        Self {
            width: w,
            height: h,
            base: Base::of(&scenario.arena),
            nests: a
                .nests
                .iter()
                .map(|c| Nest { center: Point2::new(c[0] * k, c[1] * k), radius: a.nest_radius * k })
                .collect(),
            walls,
            occluders,
        }
    }

    /// True if `p` is inside the base.
    pub fn in_base(&self, p: &Point2<f64>) -> bool {
        self.base.contains(p.x, p.y)
    }

    /// Distance from `p` to the base (0 inside).
    pub fn base_distance(&self, p: &Point2<f64>) -> f64 {
        self.base.distance(p.x, p.y)
    }

    /// True if wall box `i` is certainly farther than `reach` from `p`, so that
    /// [`Arena::closest_wall_point`] would give a distance above `reach`: its gap along one
    /// axis exceeds `reach` by more than a rounding ([`WALL_SLACK`]). A few comparisons,
    /// where the closest point costs a projection and a square root; callers skip the
    /// walls it rules out and test the others exactly, so the result is the same.
    ///
    /// ```
    /// use nalgebra::Point2;
    /// use swarm_protocol::Scenario;
    /// use swarm_world::arena::Arena;
    /// let arena = Arena::new(&Scenario::default()); // 10 m x 10 m, walls 0 and 2 at x, y = 0
    /// let p = Point2::new(3.0, 5.0);
    /// assert!(arena.wall_beyond(0, &p, 2.9) && !arena.wall_beyond(0, &p, 3.0));
    /// assert!(arena.closest_wall_point(0, &p).1 > 2.9);
    /// ```
    pub fn wall_beyond(&self, i: usize, p: &Point2<f64>, reach: f64) -> bool {
        let w = &self.walls[i];
        let gap = (w.mins.x - p.x).max(p.x - w.maxs.x).max(w.mins.y - p.y).max(p.y - w.maxs.y);
        gap > reach + WALL_SLACK
    }

    /// The closest point of wall box `i` to `p`, and its distance (0 if inside).
    pub fn closest_wall_point(&self, i: usize, p: &Point2<f64>) -> (Point2<f64>, f64) {
        let proj = self.walls[i].project_local_point(p, true);
        let d = (proj.point - p).norm();
        (proj.point, d)
    }

    /// True if nothing in [`Arena::occluders`] cuts the segment from `a` to `b`.
    pub fn line_of_sight(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        if self.occluders.is_empty() {
            return true;
        }
        let dir: Vector2<f64> = b - a;
        let ray = Ray::new(*a, dir);
        // The segment is t in [0, 1]; an end point lying exactly on a face does not count.
        !self.occluders.iter().any(|o| o.intersects_local_ray(&ray, 1.0 - 1e-9))
    }

    /// True if a disc of `radius` at `p` overlaps no wall (touching is allowed).
    pub fn disc_is_clear(&self, p: &Point2<f64>, radius: f64) -> bool {
        (0..self.walls.len())
            .all(|i| self.wall_beyond(i, p, radius) || self.closest_wall_point(i, p).1 >= radius - 1e-9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use swarm_protocol::scenario::ArenaKind;

    fn scenario(kind: ArenaKind) -> Scenario {
        let mut s = Scenario::default();
        s.trial.arena = kind;
        s
    }

    #[test]
    fn open_arena_is_walled_with_three_nests() {
        let a = Arena::new(&scenario(ArenaKind::Open));
        assert_eq!(a.walls.len(), 4);
        assert_eq!(a.nests.len(), 3);
        assert!(a.in_base(&Point2::new(5.0, 1.9)));
        assert!(!a.in_base(&Point2::new(5.0, 2.1)));
        assert!(a.disc_is_clear(&Point2::new(0.2, 0.2), 0.105));
        assert!(!a.disc_is_clear(&Point2::new(0.1, 5.0), 0.105));
        assert_eq!(a.nests[1].edge_distance(&Point2::new(5.0, 6.0)), 1.0);
        assert_eq!(a.nests[1].edge_distance(&Point2::new(5.0, 8.5)), 0.0);
    }

    #[test]
    fn constrained_arena_has_three_corridors_two_metres_wide() {
        let a = Arena::new(&scenario(ArenaKind::Constrained));
        assert_eq!(a.walls.len(), 8);
        for x in [2.0, 5.0, 8.0] {
            // The corridor centre line is free from y = 2 to y = 7 with 1 m to each side.
            for y in [2.5, 4.5, 6.5] {
                let p = Point2::new(x, y);
                let free = (0..a.walls.len()).map(|i| a.closest_wall_point(i, &p).1).fold(f64::MAX, f64::min);
                assert!((free - 1.0).abs() < 1e-12, "{x},{y}: {free}");
            }
        }
        assert!(!a.disc_is_clear(&Point2::new(3.5, 4.0), 0.105));
        // A block hides the next corridor.
        assert!(!a.line_of_sight(&Point2::new(2.0, 4.0), &Point2::new(5.0, 4.0)));
        assert!(a.line_of_sight(&Point2::new(2.0, 3.0), &Point2::new(2.0, 6.9)));
        assert!(a.line_of_sight(&Point2::new(2.0, 8.0), &Point2::new(5.0, 8.0)));
    }

    #[test]
    fn walls_stand_in_either_arena_and_the_base_can_be_anywhere() {
        let mut s = scenario(ArenaKind::Open);
        s.arena.walls = vec![[4.0, 4.0, 6.0, 5.0]];
        s.arena.base = Some([0.0, 0.0, 2.0, 10.0]);
        s.arena.scale = 2.0;
        let a = Arena::new(&s);
        assert_eq!(a.walls.len(), 5);
        assert_eq!((a.walls[4].mins, a.walls[4].maxs), (Point2::new(8.0, 8.0), Point2::new(12.0, 10.0)));
        assert!(!a.line_of_sight(&Point2::new(10.0, 6.0), &Point2::new(10.0, 12.0)));
        assert!(a.in_base(&Point2::new(3.9, 19.0)) && !a.in_base(&Point2::new(4.1, 1.0)));
        assert_eq!(a.base_distance(&Point2::new(10.0, 1.0)), 6.0);
        s.trial.arena = ArenaKind::Constrained;
        assert_eq!(Arena::new(&s).walls.len(), 9, "the preset's blocks, then the walls");
    }

    /// A wall ruled out by `wall_beyond` is always farther than the reach by the closest
    /// point's distance, at gaps just past the reach (up to a thousand times the slack
    /// either side), at any scale and on either side of every box.
    #[test]
    fn a_wall_ruled_out_is_never_within_reach() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut ruled_out, mut near_misses) = (0, 0);
        for (kind, scale) in [(ArenaKind::Open, 1.0), (ArenaKind::Constrained, 1.0), (ArenaKind::Open, 300.0)]
        {
            let mut s = scenario(kind);
            s.arena.scale = scale;
            let a = Arena::new(&s);
            for _ in 0..20_000 {
                let p = Point2::new(
                    rng.random_range(-2.0..a.width + 2.0),
                    rng.random_range(-2.0..a.height + 2.0),
                );
                for i in 0..a.walls.len() {
                    let d = a.closest_wall_point(i, &p).1;
                    // reaches about the wall's distance, where a rounding could matter
                    let reach = (d + rng.random_range(-1e3..1e3) * WALL_SLACK).max(0.0);
                    if a.wall_beyond(i, &p, reach) {
                        ruled_out += 1;
                        assert!(d > reach, "wall {i} at {d} from {p:?}, reach {reach}");
                        near_misses += usize::from(d - reach < 2.0 * WALL_SLACK);
                    }
                }
            }
        }
        assert!(ruled_out > 10_000 && near_misses > 10, "{ruled_out} ruled out, {near_misses} near");
    }
}
