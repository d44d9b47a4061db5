//! Where robots appear: the starting grid in the base, the seeded choice of the slots
//! that degrade (the paper's `R*`), and a free spot in the base for a `T_R` replacement.

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_protocol::scenario::FaultModel;
use swarm_protocol::seed::stream_seed;
use swarm_protocol::{RobotId, Scenario};

use crate::arena::Arena;
use crate::body::{Body, BodyState, Fresh, NOWHERE};
use crate::collision;
use crate::error::WorldError;

/// Smallest gap left between robots placed in the base at the start, m.
const SPAWN_GAP: f64 = 0.05;
/// Room left around a spawned replacement, m.
const SPAWN_MARGIN: f64 = 0.02;

/// Makes and places bodies, with the trial's spawn stream (headings and spots) and one
/// degradation stream per body.
#[derive(Clone, Debug)]
pub(crate) struct Spawner {
    rng: ChaCha8Rng,
    seed: u64,
    radius: f64,
    fresh: Fresh,
}

impl Spawner {
    /// The spawner of `scenario` under `seed`.
    pub(crate) fn new(scenario: &Scenario, seed: u64) -> Self {
        Spawner {
            rng: ChaCha8Rng::seed_from_u64(stream_seed(seed, "world.spawn", 0)),
            seed,
            radius: scenario.robot.radius,
            fresh: Fresh::of(scenario),
        }
    }

    /// The `n` bodies of tick 0, one per slot, spread over the base.
    pub(crate) fn first_bodies(&mut self, arena: &Arena, n: u32) -> Result<Vec<Body>, WorldError> {
        let spots = start_grid(arena, self.radius, n)?;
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
        let r = self.radius;
        let cell = 2.0 * r + 2.0 * SPAWN_MARGIN;
        let cols = ((arena.width - 2.0 * r) / cell).floor().max(1.0) as usize;
        let rows = ((arena.base_height - 2.0 * r) / cell).floor().max(1.0) as usize;
        let solid: Vec<Point2<f64>> = bodies.iter().map(Body::solid_pos).collect();
        let start = self.rng.random_range(0..cols * rows);
        let spot = (0..cols * rows).map(|i| (start + i) % (cols * rows)).find_map(|i| {
            let p = Point2::new(r + cell * ((i % cols) as f64 + 0.5), r + cell * ((i / cols) as f64 + 0.5));
            collision::is_clear(arena, &solid, b, r + SPAWN_MARGIN, &p).then_some(p)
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
    let (w, h) = (arena.width, arena.base_height);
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
    Ok((0..n).map(|i| Point2::new(cw * ((i % cols) as f64 + 0.5), ch * ((i / cols) as f64 + 0.5))).collect())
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
