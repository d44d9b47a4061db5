//! Which of a sensor's readings an observation keeps: the nearest, as many as it holds
//! ([`swarm_protocol::MAX_OBSTACLES`], [`swarm_protocol::MAX_SENSED_ROBOTS`]), ties in the
//! order a scan of the walls by index, then of every body by index, meets them. That is
//! what inserting each reading in scan order after the equally near ones leaves, so the
//! order in which a grid hands the candidates over does not matter.

use nalgebra::Point2;
use swarm_protocol::message::{ObstacleReading, RobotReading};
use swarm_protocol::{Observation, RobotId};

use crate::bearing::{bearings, Frame};
use crate::within::{within, Kept};

/// The bodies within reach and in line of sight, a list per field: their indices and
/// centres at the front of the sensing query's candidates ([`Kept`], scratch), and their
/// distances and directions, worked out four at a time ([`bearings`]) from the centres.
/// Their order is that of no scan: [`sort_hits`] orders them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Hits {
    /// The candidates, of which the first `d.len()` are the hits.
    kept: Kept,
    /// Centre to centre, m: one per hit.
    d: Vec<f64>,
    /// Toward it, in the sensing robot's frame.
    direction: Vec<[f64; 2]>,
}

impl Hits {
    /// Makes the hits the candidates of `rows` whose centre is within `reach2` squared
    /// distance of `frame`'s, but body `me`, and, if `in_sight` is given, those it says
    /// are out of sight; and works out their distances and directions.
    pub(crate) fn find<'a>(
        &mut self,
        frame: &Frame,
        rows: impl IntoIterator<Item = (&'a [u32], &'a [Point2<f64>])>,
        reach2: f64,
        me: u32,
        in_sight: Option<impl Fn(Point2<f64>) -> bool>,
    ) {
        let mut n = within(rows, frame.p, reach2, &mut self.kept);
        let (j, centre) = (&mut self.kept.indices[..n], &mut self.kept.positions[..n]);
        match in_sight {
            // The last candidate takes the sensing body's place (the order does not matter).
            None => {
                if let Some(at) = j.iter().position(|&k| k == me) {
                    n -= 1;
                    (j[at], centre[at]) = (j[n], centre[n]);
                }
            }
            Some(in_sight) => {
                let mut m = 0;
                for k in 0..n {
                    let (i, q) = (j[k], centre[k]);
                    (j[m], centre[m]) = (i, q);
                    m += usize::from(i != me && in_sight(q));
                }
                n = m;
            }
        }
        bearings(frame, &self.kept.positions[..n], &mut self.d, &mut self.direction);
    }

    /// How many.
    pub(crate) fn len(&self) -> usize {
        self.d.len()
    }

    /// The hits' body indices.
    fn j(&self) -> &[u32] {
        &self.kept.indices[..self.len()]
    }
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
    /// The bodies within reach and in line of sight, in no order but [`sort_hits`]'s.
    pub(crate) hits: Hits,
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
    /// The position in `hits` of a key in `order`.
    fn at(&self, key: u64) -> usize {
        (key & self.low) as usize
    }

    /// The hits' positions in `hits` by (centre distance, index). [`sort_hits`] must
    /// have run.
    fn nearest(&self) -> impl Iterator<Item = usize> + '_ {
        self.order.iter().map(|&k| self.at(k))
    }
}

/// The nearest robots of the hits (live, centre within `range`), nearest first, ties by
/// index; `slot_of` gives a body's slot if it is a live robot. [`sort_hits`] must have
/// run.
pub(crate) fn keep_robots(
    found: &Found,
    range: f64,
    slot_of: impl Fn(u32) -> Option<RobotId>,
    obs: &mut Observation,
) {
    let hits = &found.hits;
    let (j, mut n) = (hits.j(), 0);
    for at in found.nearest() {
        let d = hits.d[at];
        if let Some(id) = slot_of(j[at]).filter(|_| d <= range) {
            let Some(slot) = obs.robots.get_mut(n) else { break };
            *slot = RobotReading { id, _pad: 0, distance: d, direction: hits.direction[at] };
            n += 1;
        }
    }
    obs.robot_count = n as u32;
}

/// The nearest obstacles of the walls and the hits (surface distance), ties walls first
/// by index, then bodies by index. [`sort_hits`] must have run.
pub(crate) fn keep_obstacles(found: &mut Found, radius: f64, obs: &mut Observation) {
    let fit = obs.obstacles.len();
    // Not `max(0.0)`, whose NaN case costs instructions on every hit: a comparison gives
    // the same for every value but -0, which a centre distance less a diameter never is.
    let surface = |d: f64| {
        let gap = d - 2.0 * radius;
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
        let hits = &found.hits;
        for (slot, at) in obs.obstacles[..kept].iter_mut().zip(found.nearest()) {
            let distance = surface(hits.d[at]);
            tied |= distance == last;
            last = distance;
            *slot = ObstacleReading { distance, direction: hits.direction[at] };
        }
        let next = found.order.get(kept).map(|&k| hits.d[found.at(k)]);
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
        let distance = surface(hits.d[(k & low) as usize]);
        if obstacles.len() >= fit && distance != obstacles[fit - 1].0 {
            break;
        }
        obstacles.push((distance, (k & low) as u32));
    }
    sort_ties(obstacles, |a, b| a.0 == b.0, |(distance, at)| (distance, hits.j()[at as usize]));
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
            ObstacleReading { distance, direction: hits.direction[at as usize] }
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
    order.extend(hits.d.iter().enumerate().map(|(at, d)| (d.to_bits() & !low) | at as u64));
    crate::bitonic::sort(order);
    let j = hits.j();
    let exact = |k: u64| key(hits.d[(k & low) as usize], j[(k & low) as usize] as usize);
    let tie = |a: u64, b: u64| (a ^ b) <= low;
    // Most lists have no tie: a pass without branches tells.
    if order.iter().zip(order.iter().skip(1)).fold(false, |any, (&a, &b)| any | tie(a, b)) {
        sort_ties(order, tie, exact);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hits of (index, centre distance, direction), in that order.
    fn hits_of(list: impl IntoIterator<Item = (usize, f64, [f64; 2])>) -> Hits {
        let mut hits = Hits::default();
        for (j, d, direction) in list {
            hits.kept.indices.push(j as u32);
            hits.kept.positions.push(Point2::new(d, 0.0));
            hits.d.push(d);
            hits.direction.push(direction);
        }
        hits
    }

    #[test]
    fn the_hits_are_the_candidates_in_reach_but_the_sensing_body_and_those_out_of_sight() {
        let frame = Frame { p: Point2::new(1.0, 1.0), sin_h: 0.0, cos_h: 1.0 };
        let items: Vec<u32> = (0..9).collect();
        let centres: Vec<Point2<f64>> = (0..9).map(|c| Point2::new(1.0 + c as f64, 1.0)).collect();
        let rows = || [(&items[..4], &centres[..4]), (&items[4..], &centres[4..])];
        let mut hits = Hits::default();
        let sorted = |hits: &Hits| {
            let mut v: Vec<(u32, f64, [f64; 2])> =
                (0..hits.len()).map(|at| (hits.j()[at], hits.d[at], hits.direction[at])).collect();
            v.sort_by_key(|h| h.0);
            v
        };
        let all_but = |me: u32, reach: u32| -> Vec<(u32, f64, [f64; 2])> {
            (0..=reach).filter(|&c| c != me).map(|c| (c, c as f64, [1.0, 0.0])).collect()
        };
        for me in [0, 3, 6] {
            hits.find(&frame, rows(), 6.5 * 6.5, me, None::<fn(Point2<f64>) -> bool>);
            assert_eq!(sorted(&hits), all_but(me, 6), "the sensing body {me}");
        }
        hits.find(&frame, rows(), 6.5 * 6.5, 0, Some(|q: Point2<f64>| q.x < 5.5));
        assert_eq!(sorted(&hits), all_but(0, 4));
        hits.find(&frame, rows(), 0.0, 0, None::<fn(Point2<f64>) -> bool>);
        assert_eq!(hits.len(), 0);
    }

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
        let hit = |j: usize, d: f64| (j, d, [j as f64, 0.0]);
        let fit = swarm_protocol::MAX_OBSTACLES;
        for before in [fit - 1, 3] {
            let hits =
                (0..before).map(|k| hit(100 + k, 0.3 + 0.1 * k as f64)).chain([hit(40, d1), hit(20, d2)]);
            let mut found = Found { hits: hits_of(hits), ..Found::default() };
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
            let mut hits: Vec<(usize, f64, [f64; 2])> = (0..n)
                .map(|j| {
                    let d = match j % 4 {
                        0 => f64::from_bits(base + rng.random_range(0..40)),
                        1 => 0.0,
                        2 => f64::from_bits(base),
                        _ => rng.random_range(0.0..4.0),
                    };
                    (j, d, [1.0, 0.0])
                })
                .collect();
            hits.shuffle(&mut rng);
            let mut want: Vec<(u64, usize)> = hits.iter().map(|h| (h.1.to_bits(), h.0)).collect();
            want.sort_unstable();
            found.hits = hits_of(hits);
            sort_hits(&mut found);
            let got: Vec<(u64, usize)> =
                found.nearest().map(|at| (found.hits.d[at].to_bits(), found.hits.j()[at] as usize)).collect();
            assert_eq!(got, want, "{n} hits");
        }
    }
}
