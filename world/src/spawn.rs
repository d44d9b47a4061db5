//! Where robots appear: the starting grid in the base (or seeded uniform starts in a
//! region), the seeded choice of the slots that degrade (the paper's `R*`), and a free
//! spot in the base for a `T_R` replacement.

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::{FaultModel, Starts};
use swarm_protocol::seed::stream_seed;
use swarm_protocol::{RobotId, Scenario};

use crate::arena::Arena;
use crate::body::{Body, BodyState, Fresh, NOWHERE};
use crate::collision;
use crate::error::WorldError;
use crate::grid::Grid;

/// Smallest gap left between robots placed in the base at the start, m.
const SPAWN_GAP: f64 = 0.05;
/// Room left around a spawned replacement, m.
const SPAWN_MARGIN: f64 = 0.02;
/// Draws per robot of uniform starts before the region counts as full (validation
/// leaves the region twice the room the grid would need, so a few draws do).
const UNIFORM_TRIES: u32 = 10_000;

/// Makes and places bodies, with the trial's spawn stream (headings and spots) and one
/// degradation stream per body.
#[derive(Clone, Debug)]
pub(crate) struct Spawner {
    rng: ChaCha8Rng,
    seed: u64,
    radius: f64,
    starts: Starts,
    fresh: Fresh,
}

impl Spawner {
    /// The spawner of `scenario` under `seed`.
    pub(crate) fn new(scenario: &Scenario, seed: u64) -> Self {
        Spawner {
            rng: ChaCha8Rng::seed_from_u64(stream_seed(seed, "world.spawn", 0)),
            seed,
            radius: scenario.robot.radius,
            starts: match scenario.arena.starts {
                Starts::Uniform { region: Some(r) } => {
                    Starts::Uniform { region: Some(r.map(|v| v * scenario.arena.scale)) }
                }
                other => other,
            },
            fresh: Fresh::of(scenario),
        }
    }

    /// The `n` bodies of tick 0, one per slot, where `arena.starts` puts them.
    pub(crate) fn first_bodies(&mut self, arena: &Arena, n: u32) -> Result<Vec<Body>, WorldError> {
        let spots = match self.starts {
            Starts::Grid => start_grid(arena, self.radius, n)?,
            Starts::Uniform { region } => {
                let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(self.seed, "world.starts", 0));
                let b = arena.base;
                let region = region.unwrap_or([b.x0, b.y0, b.x1, b.y1]);
                start_uniform(arena, region, self.radius, n, &mut rng)?
            }
        };
        let afflicted = choose_afflicted(&self.fresh.faults, n, self.seed);
        Ok((0..n)
            .map(|i| {
                let theta = self.rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                let rng = self.degradation_stream(i as usize);
                Body::new(i, spots[i as usize], theta, afflicted[i as usize], &self.fresh, rng)
            })
            .collect())
    }

    /// `T_R`: adds a fresh body for `slot` waiting for room, places it if there is room
    /// at `tick`, and returns its index.
    pub(crate) fn replacement(
        &mut self,
        arena: &Arena,
        bodies: &mut Vec<Body>,
        slot: RobotId,
        afflicted: bool,
        tick: u64,
    ) -> usize {
        let index = bodies.len();
        let rng = self.degradation_stream(index);
        let mut fresh = Body::new(slot, NOWHERE, 0.0, afflicted, &self.fresh, rng);
        fresh.state = BodyState::Waiting;
        bodies.push(fresh);
        self.place_waiting(arena, bodies, index, tick);
        index
    }

    /// Puts waiting body `b` on a free spot of the base, if there is one: the first clear
    /// point of a grid over the base, starting at a random one.
    pub(crate) fn place_waiting(&mut self, arena: &Arena, bodies: &mut [Body], b: usize, tick: u64) {
        let (r, base) = (self.radius, arena.base);
        let cell = 2.0 * r + 2.0 * SPAWN_MARGIN;
        let cols = ((base.x1 - base.x0 - 2.0 * r) / cell).floor().max(1.0) as usize;
        let rows = ((base.y1 - base.y0 - 2.0 * r) / cell).floor().max(1.0) as usize;
        let solid: Vec<Point2<f64>> = bodies.iter().map(Body::solid_pos).collect();
        // A spot is clear of the bodies within twice the padded radius: those of a grid's
        // cells around it.
        let reach = 2.0 * (r + SPAWN_MARGIN);
        let mut grid = Grid::default();
        grid.rebuild([base.x0, base.y0, base.x1, base.y1], reach, solid.iter().copied().enumerate());
        let mut near = Vec::new();
        let start = self.rng.random_range(0..cols * rows);
        let spot = (0..cols * rows).map(|i| (start + i) % (cols * rows)).find_map(|i| {
            let p = Point2::new(
                base.x0 + (r + cell * ((i % cols) as f64 + 0.5)),
                base.y0 + (r + cell * ((i / cols) as f64 + 0.5)),
            );
            grid.near(p, reach, &mut near);
            let near = near.iter().map(|&j| j as usize);
            collision::is_clear(arena, &solid, near, b, r + SPAWN_MARGIN, &p).then_some(p)
        });
        if let Some(p) = spot {
            let theta = self.rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            bodies[b].place(p, theta, tick);
        }
    }

    /// Body `index`'s own degradation stream: its draws do not depend on any other body.
    fn degradation_stream(&self, index: usize) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(stream_seed(self.seed, "world.degradation", index as u64))
    }
}

/// Robots start spread over the base on a grid of cells, one robot at each cell's centre.
fn start_grid(arena: &Arena, radius: f64, n: u32) -> Result<Vec<Point2<f64>>, WorldError> {
    let b = arena.base;
    let (w, h) = (b.x1 - b.x0, b.y1 - b.y0);
    let min_cell = 2.0 * radius + SPAWN_GAP;
    let max_cols = (w / min_cell).floor() as u32;
    let max_rows = (h / min_cell).floor() as u32;
    let fits = max_cols * max_rows;
    if n > fits {
        return Err(WorldError::BaseTooSmall { robots: n, fits });
    }
    // As square a grid as the strip allows.
    let mut rows = (((n as f64) * h / w).sqrt().ceil() as u32).clamp(1, max_rows);
    while n.div_ceil(rows) > max_cols {
        rows += 1;
    }
    let cols = n.div_ceil(rows);
    let (cw, ch) = (w / cols as f64, h / rows as f64);
    Ok((0..n)
        .map(|i| Point2::new(b.x0 + cw * ((i % cols) as f64 + 0.5), b.y0 + ch * ((i / cols) as f64 + 0.5)))
        .collect())
}

/// Robots start uniformly at random in `region` (scaled), one after another: each centre
/// is drawn until its disc is clear of every wall and [`SPAWN_GAP`] from every robot
/// placed before it.
fn start_uniform(
    arena: &Arena,
    region: [f64; 4],
    radius: f64,
    n: u32,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Point2<f64>>, WorldError> {
    let [x0, y0, x1, y1] = region;
    let (lo, hi) = ((x0 + radius, y0 + radius), (x1 - radius, y1 - radius));
    let apart = 2.0 * radius + SPAWN_GAP;
    let mut spots: Vec<Point2<f64>> = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let spot = (lo.0 <= hi.0 && lo.1 <= hi.1)
            .then(|| {
                (0..UNIFORM_TRIES).find_map(|_| {
                    let p = Point2::new(rng.random_range(lo.0..=hi.0), rng.random_range(lo.1..=hi.1));
                    let clear =
                        arena.disc_is_clear(&p, radius) && spots.iter().all(|q| (p - q).norm() >= apart);
                    clear.then_some(p)
                })
            })
            .flatten();
        match spot {
            Some(p) => spots.push(p),
            None => return Err(WorldError::StartRegionFull { robots: n, placed: spots.len() as u32 }),
        }
    }
    Ok(spots)
}

/// Which slots degrade: a seeded choice of `round(share * N)` of them.
fn choose_afflicted(faults: &FaultModel, n: u32, seed: u64) -> Vec<bool> {
    let count = match *faults {
        FaultModel::None => 0,
        FaultModel::Motor { share, .. } | FaultModel::Sensor { share, .. } => {
            (share * n as f64).round() as u32
        }
        FaultModel::All { .. } => n,
    };
    let mut order: Vec<u32> = (0..n).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, "world.faults", 0));
    for i in 0..order.len() {
        let j = rng.random_range(i..order.len());
        order.swap(i, j);
    }
    let mut afflicted = vec![false; n as usize];
    for &slot in &order[..count as usize] {
        afflicted[slot as usize] = true;
    }
    afflicted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robots_start_spread_inside_the_base() {
        for n in [1, 5, 10, 20, 100, 200] {
            let mut s = Scenario::default();
            s.trial.robots = n;
            let arena = Arena::new(&s);
            let radius = s.robot.radius;
            let pos = start_grid(&arena, radius, n).unwrap();
            for (i, p) in pos.iter().enumerate() {
                assert!(arena.in_base(p) && arena.disc_is_clear(p, radius));
                for q in &pos[i + 1..] {
                    assert!((p - q).norm() >= 2.0 * radius + SPAWN_GAP - 1e-9);
                }
            }
        }
        let s = Scenario::default();
        let arena = Arena::new(&s);
        assert!(matches!(start_grid(&arena, s.robot.radius, 1000), Err(WorldError::BaseTooSmall { .. })));
    }

    #[test]
    fn uniform_starts_fall_in_their_region_apart_and_seeded() {
        let mut s = Scenario::default();
        s.trial.robots = 30;
        s.arena.walls = vec![[4.0, 4.0, 5.0, 5.0]];
        let arena = Arena::new(&s);
        let r = s.robot.radius;
        let draw = |seed: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, "world.starts", 0));
            start_uniform(&arena, [3.0, 3.0, 7.0, 6.0], r, 30, &mut rng).unwrap()
        };
        let pos = draw(1);
        for (i, p) in pos.iter().enumerate() {
            assert!((3.0 + r..=7.0 - r).contains(&p.x) && (3.0 + r..=6.0 - r).contains(&p.y), "{p}");
            assert!(arena.disc_is_clear(p, r), "{p} is in the wall");
            for q in &pos[i + 1..] {
                assert!((p - q).norm() >= 2.0 * r + SPAWN_GAP);
            }
        }
        assert_eq!(pos, draw(1));
        assert_ne!(pos, draw(2));
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let full = start_uniform(&arena, [0.0, 0.0, 0.3, 0.3], r, 2, &mut rng);
        assert_eq!(full, Err(WorldError::StartRegionFull { robots: 2, placed: 1 }));
    }

    #[test]
    fn afflicted_share_is_rounded_and_seeded() {
        let f = FaultModel::Motor { share: 0.4, p: 0.33 };
        let a = choose_afflicted(&f, 10, 3);
        assert_eq!(a.iter().filter(|x| **x).count(), 4);
        assert_eq!(a, choose_afflicted(&f, 10, 3));
        assert_eq!(
            choose_afflicted(&FaultModel::Sensor { share: 0.2, p: 0.33 }, 5, 3)
                .iter()
                .filter(|x| **x)
                .count(),
            1
        );
    }
}
