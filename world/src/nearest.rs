//! Which of a sensor's readings an observation keeps: the nearest, as many as it holds
//! ([`swarm_protocol::MAX_OBSTACLES`], [`swarm_protocol::MAX_SENSED_ROBOTS`]), ties in the
//! order a scan of the walls by index, then of every body by index, meets them. That is
//! what inserting each reading in scan order after the equally near ones leaves, so the
//! order in which a grid hands the candidates over does not matter.

use swarm_protocol::message::{ObstacleReading, RobotReading};
use swarm_protocol::{Observation, RobotId};

/// A body within reach and in line of sight.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    /// The body's index.
    pub(crate) j: usize,
    /// Centre to centre, m.
    pub(crate) d: f64,
    /// Toward it, in the sensing robot's frame.
    pub(crate) direction: [f64; 2],
    /// Its slot, if it is a live robot.
    pub(crate) slot: Option<RobotId>,
}

/// A sort key of a distance and a rank: the distance first (never NaN nor negative, nor
/// -0: a square root, or clamped to 0, so its bits order as its value does),
/// ties by rank (the order a scan meets the readings: walls by index, then bodies by
/// index).
pub(crate) fn key(distance: f64, rank: usize) -> (u64, usize) {
    (distance.to_bits(), rank)
}

/// Sorts `items` by `key` by insertion: linear on items nearly in order, the case of every
/// caller (items already in buckets, or a few ties to reorder).
fn insertion_sort<T: Copy, K: PartialOrd>(items: &mut [T], key: impl Fn(T) -> K) {
    for i in 1..items.len() {
        let item = items[i];
        let k = key(item);
        let mut at = i;
        while at > 0 && key(items[at - 1]) > k {
            items[at] = items[at - 1];
            at -= 1;
        }
        items[at] = item;
    }
}

/// Puts `items`, already in order but for runs of neighbours that `tie`, in order by
/// `key` (which must agree with the order between items that do not tie): sorts only
/// the runs, so a list without ties costs one comparison per neighbour, not a `key`.
fn sort_ties<T: Copy, K: PartialOrd>(items: &mut [T], tie: impl Fn(T, T) -> bool, key: impl Fn(T) -> K) {
    let mut from = 0;
    while let Some(at) = items[from..].windows(2).position(|w| tie(w[0], w[1])) {
        let start = from + at;
        let mut end = start + 2;
        while end < items.len() && tie(items[end - 1], items[end]) {
            end += 1;
        }
        insertion_sort(&mut items[start..end], &key);
        from = end;
    }
}

/// What [`crate::sensing::sense`] found around one body, before the nearest are kept;
/// kept from call to call to avoid allocating.
#[derive(Clone, Debug, Default)]
pub struct Found {
    /// The walls within range, by (distance, index).
    pub(crate) walls: Vec<(ObstacleReading, (u64, usize))>,
    /// The candidates within reach, by index (and room for [`crate::within::within`]
    /// past them).
    pub(crate) within: Vec<u32>,
    /// The bodies within reach and in line of sight, in the order found.
    pub(crate) hits: Vec<Hit>,
    /// The hits by (centre distance, index) once [`sort_hits`] has run, each as its
    /// distance's bits with the lowest ones (`low`) replaced by its position in `hits`.
    order: Vec<u64>,
    /// The bits of a key in `order` that hold the position.
    low: u64,
    /// The hits nearest as obstacles: surface distance and position in `hits`, by
    /// (surface distance, index).
    obstacles: Vec<(f64, u32)>,
}

impl Found {
    /// The hit of a key in `order`.
    fn hit(&self, key: u64) -> &Hit {
        &self.hits[(key & self.low) as usize]
    }

    /// The hits by (centre distance, index). [`sort_hits`] must have run.
    fn nearest(&self) -> impl Iterator<Item = &Hit> + '_ {
        self.order.iter().map(|&k| self.hit(k))
    }
}

/// The nearest robots of the hits (live, centre within `range`), nearest first, ties by
/// index. [`sort_hits`] must have run.
pub(crate) fn keep_robots(found: &Found, range: f64, obs: &mut Observation) {
    let robots = found.nearest().filter_map(|h| {
        let id = h.slot.filter(|_| h.d <= range)?;
        Some(RobotReading { id, _pad: 0, distance: h.d, direction: h.direction })
    });
    let mut n = 0;
    for (slot, reading) in obs.robots.iter_mut().zip(robots) {
        *slot = reading;
        n += 1;
    }
    obs.robot_count = n;
}

/// The nearest obstacles of the walls and the hits (surface distance), ties walls first
/// by index, then bodies by index. [`sort_hits`] must have run.
pub(crate) fn keep_obstacles(found: &mut Found, radius: f64, obs: &mut Observation) {
    let fit = obs.obstacles.len();
    // Not `max(0.0)`, whose NaN case costs instructions on every hit: a comparison gives
    // the same for every value but -0, which a centre distance less a diameter never is.
    let surface = |h: &Hit| {
        let gap = h.d - 2.0 * radius;
        if gap > 0.0 {
            gap
        } else {
            0.0
        }
    };
    if found.walls.is_empty() {
        // Most often: no wall in range, and no two of the nearest as near as each other
        // (which would have to be in index order): the nearest hits are the obstacles.
        let kept = found.order.len().min(fit);
        let (mut last, mut tied) = (-1.0, false);
        for (slot, hit) in obs.obstacles[..kept].iter_mut().zip(found.nearest()) {
            let distance = surface(hit);
            tied |= distance == last;
            last = distance;
            *slot = ObstacleReading { distance, direction: hit.direction };
        }
        let next = found.order.get(kept).map(|&k| found.hit(k));
        if !tied && next.is_none_or(|next| surface(next) != last) {
            obs.obstacle_count = kept as u32;
            return;
        }
    }
    // The surface distance never decreases along the centre distance; equal ones (a
    // rounding, or contacts clamped to 0) are put in index order by `sort_ties`.
    // Only the first that fit can be kept, with those as near as the last of them.
    let (hits, order, low) = (&found.hits, &found.order, found.low);
    let obstacles = &mut found.obstacles;
    obstacles.clear();
    for &k in order {
        let distance = surface(&hits[(k & low) as usize]);
        if obstacles.len() >= fit && distance != obstacles[fit - 1].0 {
            break;
        }
        obstacles.push((distance, (k & low) as u32));
    }
    sort_ties(obstacles, |a, b| a.0 == b.0, |(distance, at)| (distance, hits[at as usize].j));
    let (walls, mut w, mut b) = (&found.walls, 0, 0);
    let mut n = 0;
    while n < fit {
        // A wall ranks before every body at the same distance.
        let wall_first = match (walls.get(w), obstacles.get(b)) {
            (Some(wall), Some(&(distance, _))) => wall.0.distance <= distance,
            (Some(_), None) => true,
            (None, Some(_)) => false,
            (None, None) => break,
        };
        obs.obstacles[n] = if wall_first {
            w += 1;
            walls[w - 1].0
        } else {
            let (distance, at) = obstacles[b];
            b += 1;
            ObstacleReading { distance, direction: hits[at as usize].direction }
        };
        n += 1;
    }
    obs.obstacle_count = n as u32;
}

/// Puts `found.hits` in order by (centre distance, index), in `found.order`.
///
/// Sorts one word per hit: the distance's bits with the lowest few replaced by the
/// position (cutting low bits keeps the order of distances but for ties). Only the runs of
/// hits whose cut distances tie are then put in exact order, by insertion. The hits
/// themselves stay where they were found: the words say where each is.
pub(crate) fn sort_hits(found: &mut Found) {
    let (hits, order) = (&found.hits, &mut found.order);
    let low = (1u64 << (usize::BITS - hits.len().leading_zeros())) - 1;
    found.low = low;
    order.clear();
    order.extend(hits.iter().enumerate().map(|(at, h)| (h.d.to_bits() & !low) | at as u64));
    crate::bitonic::sort(order);
    let exact = |k: u64| key(hits[(k & low) as usize].d, hits[(k & low) as usize].j);
    let tie = |a: u64, b: u64| (a ^ b) <= low;
    // Most lists have no tie: a pass without branches tells.
    if order.iter().zip(order.iter().skip(1)).fold(false, |any, (&a, &b)| any | tie(a, b)) {
        sort_ties(order, tie, exact);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_order_by_distance_then_rank() {
        let mut keys = vec![key(1.0, 3), key(0.5, 9), key(1.0, 2), key(0.0, 7), key(4.0, 0)];
        insertion_sort(&mut keys, |k| k);
        assert_eq!(keys.iter().map(|k| k.1).collect::<Vec<_>>(), [7, 9, 2, 3, 0]);
    }

    /// Runs of equal primaries come out by the secondary, wherever they lie (first, last,
    /// the whole list, alone); the rest is left as it was.
    #[test]
    fn only_the_tied_runs_are_sorted_and_all_of_them() {
        for primaries in [vec![], vec![1], vec![1, 1, 1], vec![0, 0, 1, 2, 2, 2, 3, 4, 4], vec![1, 2, 3]] {
            let n = primaries.len();
            let mut items: Vec<(u32, usize)> =
                primaries.iter().enumerate().map(|(i, &p)| (p, n - i)).collect();
            let mut want = items.clone();
            want.sort_unstable();
            sort_ties(&mut items, |a, b| a.0 == b.0, |x| x);
            assert_eq!(items, want, "{primaries:?}");
        }
    }

    /// Two hits whose centre distances differ but whose surface distances round to the
    /// same value, the second nearer by index, are kept by index: also when they are the
    /// last that fits and the first that does not.
    #[test]
    fn obstacles_as_near_as_each_other_are_kept_by_index() {
        let radius = 0.093_896_163_004_456_3;
        let (d1, d2) = (1.811_460_571_755_741, 1.811_460_571_755_741_3);
        assert!(d1 < d2 && d1 - 2.0 * radius == d2 - 2.0 * radius, "a rounding tie");
        let hit = |j: usize, d: f64| Hit { j, d, direction: [j as f64, 0.0], slot: Some(j as u32) };
        let fit = swarm_protocol::MAX_OBSTACLES;
        for before in [fit - 1, 3] {
            let mut hits: Vec<Hit> = (0..before).map(|k| hit(100 + k, 0.3 + 0.1 * k as f64)).collect();
            hits.extend([hit(40, d1), hit(20, d2)]);
            let mut found = Found { hits, ..Found::default() };
            sort_hits(&mut found);
            let mut obs = Observation::empty(0, 0);
            keep_obstacles(&mut found, radius, &mut obs);
            let kept: Vec<f64> = obs.obstacles().iter().map(|o| o.direction[0]).collect();
            assert_eq!(kept[before], 20.0, "{before} before: {kept:?}");
            if before + 1 < fit {
                assert_eq!(kept[before + 1], 40.0, "{before} before: {kept:?}");
            }
        }
    }

    /// Distances a few ulps apart (which the cut bits cannot tell apart), equal ones and
    /// zeros come out by (distance, index), whatever order they were found in.
    #[test]
    fn hits_sort_by_distance_then_index_even_a_few_ulps_apart() {
        use rand::seq::SliceRandom;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut found = Found::default();
        for n in [0usize, 1, 2, 3, 7, 8, 9, 31, 64, 200, 1500] {
            let base = f64::to_bits(rng.random_range(0.1..4.0));
            let mut hits: Vec<Hit> = (0..n)
                .map(|j| {
                    let d = match j % 4 {
                        0 => f64::from_bits(base + rng.random_range(0..40)),
                        1 => 0.0,
                        2 => f64::from_bits(base),
                        _ => rng.random_range(0.0..4.0),
                    };
                    Hit { j, d, direction: [1.0, 0.0], slot: None }
                })
                .collect();
            hits.shuffle(&mut rng);
            let mut want: Vec<(u64, usize)> = hits.iter().map(|h| (h.d.to_bits(), h.j)).collect();
            want.sort_unstable();
            found.hits = hits;
            sort_hits(&mut found);
            let got: Vec<(u64, usize)> = found.nearest().map(|h| (h.d.to_bits(), h.j)).collect();
            assert_eq!(got, want, "{n} hits");
        }
    }
}
