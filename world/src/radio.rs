//! The medium between the agents: whose radio reaches whom this tick, what each
//! observation's [`swarm_protocol::Observation::radio`] says (see [`swarm_protocol::radio`]).

use nalgebra::Point2;
use swarm_protocol::{Exchange, Radio, RobotId};

use crate::grid::Grid;

/// What [`mark_heard`] keeps from tick to tick: a grid of the slots in the arena and the
/// candidates of one query.
#[derive(Clone, Debug, Default)]
pub struct Medium {
    grid: Grid,
    near: Vec<u32>,
}

/// Marks in `radios[i]` the robots slot `i` hears. `position(i)` is slot `i`'s
/// position, `None` while its body is not in the arena (a waiting replacement).
///
/// `Global`: everyone hears everyone (`everyone` set, `count` the swarm's size, a bit for
/// each of the first [`Radio::CAPACITY`] slots). `Local`: slots `i` and `j` hear each other
/// when both are in the arena within `range` of each other (a slot in the arena hears
/// itself); only the slots within `range` on both axes are tested, through a grid. Local
/// exchange needs a bit per slot: at most [`Radio::CAPACITY`] slots (validation refuses
/// more).
///
/// ```
/// use nalgebra::Point2;
/// use swarm_protocol::{Exchange, Radio};
/// use swarm_world::radio::{mark_heard, Medium};
/// let at = [Some(Point2::new(0.0, 0.0)), Some(Point2::new(3.0, 0.0)), Some(Point2::new(9.0, 0.0))];
/// let mut radios = vec![Radio::default(); 3];
/// let mut medium = Medium::default();
/// mark_heard(Exchange::Local, 5.0, |i| at[i], &mut radios, &mut medium);
/// assert!(radios[0].hears(1) && !radios[0].hears(2) && radios[2].count == 1);
/// mark_heard(Exchange::Global, 5.0, |i| at[i], &mut radios, &mut medium);
/// assert!(radios[0].hears(2) && radios[2].count == 3);
/// ```
pub fn mark_heard(
    exchange: Exchange,
    range: f64,
    position: impl Fn(usize) -> Option<Point2<f64>>,
    radios: &mut [Radio],
    medium: &mut Medium,
) {
    let n = radios.len();
    match common(exchange, n) {
        Some(all) => {
            radios.fill(all);
        }
        None => {
            radios.fill(Radio::default());
            let most = Radio::CAPACITY;
            assert!(n as u32 <= most, "local exchange over {n} robots: a radio names {most}");
            let in_arena = (0..n).filter_map(|i| position(i).map(|p| (i, p)));
            let bounds = in_arena.clone().fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, (_, p)| {
                [b[0].min(p.x), b[1].min(p.y), b[2].max(p.x), b[3].max(p.y)]
            });
            medium.grid.rebuild(bounds, range, in_arena);
            let r2 = range * range;
            for i in 0..n {
                let Some(pi) = position(i) else { continue };
                radios[i].insert(i as RobotId);
                medium.grid.near(pi, range, &mut medium.near);
                for j in medium.near.iter().map(|&j| j as usize).filter(|&j| j > i) {
                    let Some(pj) = position(j) else { continue };
                    if (pi - pj).norm_squared() <= r2 {
                        radios[i].insert(j as RobotId);
                        radios[j].insert(i as RobotId);
                    }
                }
            }
        }
    }
}

/// The radio every slot of a swarm of `n` has alike, if `exchange` gives them all the
/// same one: under `Global`, `everyone` set, `count` the swarm's size, a bit for each of
/// the first [`Radio::CAPACITY`] slots. `None` under `Local`, where each slot hears its
/// own neighbours ([`mark_heard`]).
///
/// ```
/// use swarm_protocol::Exchange;
/// let r = swarm_world::radio::common(Exchange::Global, 3).unwrap();
/// assert!(r.everyone == 1 && r.count == 3 && r.hears(2) && !r.hears(3));
/// assert!(swarm_world::radio::common(Exchange::Local, 3).is_none());
/// ```
pub fn common(exchange: Exchange, n: usize) -> Option<Radio> {
    (exchange == Exchange::Global).then(|| {
        let mut all = Radio { everyone: 1, ..Radio::default() };
        for j in 0..(n as u32).min(Radio::CAPACITY) {
            all.insert(j);
        }
        all.count = n as u32;
        all
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn local_hearing_is_that_of_every_pair_tested() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut medium = Medium::default();
        for _ in 0..30 {
            let n: usize = rng.random_range(1..200);
            let side = rng.random_range(1.0..80.0);
            let range = rng.random_range(0.1..20.0);
            let at: Vec<Option<Point2<f64>>> = (0..n)
                .map(|_| {
                    rng.random_bool(0.9)
                        .then(|| Point2::new(rng.random_range(0.0..side), rng.random_range(0.0..side)))
                })
                .collect();
            let mut radios = vec![Radio::default(); n];
            mark_heard(Exchange::Local, range, |i| at[i], &mut radios, &mut medium);
            for i in 0..n {
                let mut every = Radio::default();
                for j in 0..n {
                    if let (Some(a), Some(b)) = (at[i], at[j]) {
                        if (a - b).norm_squared() <= range * range {
                            every.insert(j as RobotId);
                        }
                    }
                }
                assert_eq!(radios[i], every, "slot {i} of {n}");
            }
        }
    }

    #[test]
    fn global_hearing_past_the_bits_counts_the_whole_swarm() {
        let n = Radio::CAPACITY as usize + 500;
        let mut radios = vec![Radio::default(); n];
        mark_heard(Exchange::Global, 5.0, |_| None, &mut radios, &mut Medium::default());
        let r = &radios[n - 1];
        assert!(r.everyone == 1 && r.count == n as u32 && r.hears(Radio::CAPACITY - 1));
        assert!(r.words.iter().all(|w| *w == u64::MAX));
    }
}
