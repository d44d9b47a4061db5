//! Which of the candidates a grid hands over lie within a disc: the distance test a
//! robot's sensor makes of every body in the cells around it, four at a time in AVX2
//! registers where the CPU has AVX2.
//!
//! A robot's sensing query meets about two candidates for every body it hits, so the test
//! runs some 45 times per robot per tick in a crowd. One at a time it costs about 22
//! instructions (the offsets, the square, a compare and branch-free stores); four at a
//! time, the kept indices packed by one byte shuffle and each centre stored after those
//! kept before it, about 11 each, and some 100 for each row of cells (its setup and its
//! last few). Both compute `dx * dx + dy * dy <= reach2` with the same roundings, so they
//! keep the same candidates, in the order given.
//!
//! ```
//! use nalgebra::Point2;
//! use swarm_world::within::{within, Kept};
//! let (items, positions) = ([7, 8, 9], [(3.0, 4.0), (3.0, 4.1), (-1.0, 0.0)].map(|(x, y)| Point2::new(x, y)));
//! let mut kept = Kept::default();
//! let n = within([(&items[..], &positions[..])], Point2::new(0.0, 0.0), 25.0, &mut kept);
//! assert_eq!(kept.indices[..n], [7, 9]);
//! assert_eq!(kept.positions[..n], [positions[0], positions[2]]);
//! ```

use nalgebra::Point2;

/// The room past the candidates that the fast path needs in its output: it stores four
/// candidates at a time, however few of them it keeps.
const SLACK: usize = 3;

/// The candidates kept, as indices and positions, alike: scratch lists, grown as needed
/// and never shrunk, of which [`within`] says how many are filled.
#[derive(Clone, Debug, Default)]
pub struct Kept {
    /// The indices.
    pub indices: Vec<u32>,
    /// Their positions.
    pub positions: Vec<Point2<f64>>,
}

impl Kept {
    /// Makes room for `more` candidates past the first `n`, and the slack.
    #[inline(always)]
    fn room(&mut self, n: usize, more: usize) {
        if self.indices.len() < n + more + SLACK {
            self.grow(n + more + SLACK);
        }
    }

    /// Rarely: only until the longest rows of the trial have been met.
    #[cold]
    #[inline(never)]
    fn grow(&mut self, len: usize) {
        self.indices.resize(len, 0);
        self.positions.resize(len, Point2::origin());
    }
}

/// Puts at the front of `kept`, in order, each candidate of the rows (indices and
/// positions, alike, as [`crate::grid::Grid::rows`] hands them over) whose position `q`
/// has `(q.x - p.x)^2 + (q.y - p.y)^2 <= reach2`, and returns how many. What lies in
/// `kept` past them is unspecified.
///
/// # Panics
///
/// If a row has more positions than indices or fewer.
pub fn within<'a>(
    rows: impl IntoIterator<Item = (&'a [u32], &'a [Point2<f64>])>,
    p: Point2<f64>,
    reach2: f64,
    kept: &mut Kept,
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("popcnt") {
        // SAFETY: the CPU has AVX2 and POPCNT, checked just above.
        return unsafe { avx2::within(rows, [p.x, p.y], reach2, kept) };
    }
    one_by_one(rows, p, reach2, kept)
}

/// [`within`] one candidate at a time.
fn one_by_one<'a>(
    rows: impl IntoIterator<Item = (&'a [u32], &'a [Point2<f64>])>,
    p: Point2<f64>,
    reach2: f64,
    kept: &mut Kept,
) -> usize {
    let mut n = 0;
    for (items, positions) in rows {
        assert_eq!(items.len(), positions.len(), "a position for every index");
        kept.room(n, items.len());
        // Without a branch on the test: most candidates fail it, unpredictably.
        for (&j, &q) in items.iter().zip(positions) {
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            (kept.indices[n], kept.positions[n]) = (j, q);
            n += usize::from(dx * dx + dy * dy <= reach2);
        }
    }
    n
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        _mm256_castpd256_pd128, _mm256_cmp_pd, _mm256_cmpgt_epi64, _mm256_extractf128_pd, _mm256_hadd_pd,
        _mm256_loadu_pd, _mm256_maskload_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_set1_epi64x,
        _mm256_set1_pd, _mm256_setr_epi64x, _mm256_setr_pd, _mm256_sub_pd, _mm_cmpgt_epi32, _mm_loadu_si128,
        _mm_maskload_epi32, _mm_set1_epi32, _mm_setr_epi32, _mm_shuffle_epi8, _mm_storeu_pd,
        _mm_storeu_si128, _CMP_LE_OQ,
    };

    use nalgebra::Point2;

    /// A point is two `f64`s, x then y: `Point2` is `repr(C)` over an array of two.
    const _: () = assert!(std::mem::size_of::<Point2<f64>>() == 16);

    /// Candidate `k` of four, as its bit in the mask of the distance test: the horizontal
    /// add leaves the squared distances in the order 0, 2, 1, 3.
    const BIT: [usize; 4] = [1, 4, 2, 8];

    /// For each mask of the test, the byte shuffle that packs the kept candidates' indices
    /// (four bytes each) to the front, in candidate order.
    static PACK: [[u8; 16]; 16] = {
        let mut table = [[0x80u8; 16]; 16];
        let mut mask = 0;
        while mask < 16 {
            let (mut k, mut to) = (0, 0);
            while k < 4 {
                if mask & BIT[k] != 0 {
                    let mut b = 0;
                    while b < 4 {
                        table[mask][4 * to + b] = (4 * k + b) as u8;
                        b += 1;
                    }
                    to += 1;
                }
                k += 1;
            }
            mask += 1;
        }
        table
    };

    /// The bits of the first 0 to 3 candidates (see [`BIT`]).
    const FIRST: [usize; 4] = [0b0000, 0b0001, 0b0101, 0b0111];

    /// [`crate::within::within`], four candidates at a time.
    ///
    /// # Safety
    ///
    /// The CPU must have AVX2 and POPCNT.
    #[target_feature(enable = "avx2,popcnt")]
    pub(super) unsafe fn within<'a>(
        rows: impl IntoIterator<Item = (&'a [u32], &'a [Point2<f64>])>,
        p: [f64; 2],
        reach2: f64,
        kept: &mut crate::within::Kept,
    ) -> usize {
        let (at, reach2) = (_mm256_setr_pd(p[0], p[1], p[0], p[1]), _mm256_set1_pd(reach2));
        // Four candidates' test, their indices and positions packed to the `n`th places of
        // the lists (which have room for four), and how many were kept.
        let keep = |first, second, indices, valid: usize, kept: &mut crate::within::Kept, n: usize| {
            let (a, b) = (_mm256_sub_pd(first, at), _mm256_sub_pd(second, at));
            let squared = _mm256_hadd_pd(_mm256_mul_pd(a, a), _mm256_mul_pd(b, b));
            let bits = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(squared, reach2)) as usize & valid;
            let (four, places) = (&mut kept.indices[n..n + 4], &mut kept.positions[n..n + 4]);
            // Each position goes to the place after those kept before it; the next
            // overwrites it unless it is kept.
            let (one, two) = (bits & 1, (bits >> 2) & 1);
            let three = two + ((bits >> 1) & 1);
            // SAFETY: a row of `PACK` is 16 bytes, and so is `four`; `places` holds four
            // positions of 16 bytes, and each place (at most `one + three`) is below 4.
            unsafe {
                let packed = _mm_shuffle_epi8(indices, _mm_loadu_si128(PACK[bits].as_ptr().cast()));
                _mm_storeu_si128(four.as_mut_ptr().cast(), packed);
                let to = places.as_mut_ptr().cast::<f64>();
                _mm_storeu_pd(to, _mm256_castpd256_pd128(first));
                _mm_storeu_pd(to.add(2 * one), _mm256_extractf128_pd::<1>(first));
                _mm_storeu_pd(to.add(2 * (one + two)), _mm256_castpd256_pd128(second));
                _mm_storeu_pd(to.add(2 * (one + three)), _mm256_extractf128_pd::<1>(second));
            }
            bits.count_ones() as usize
        };
        let mut n = 0;
        for (items, positions) in rows {
            assert_eq!(items.len(), positions.len(), "a position for every index");
            kept.room(n, items.len());
            let (whole, left) = (items.len() / 4, items.len() % 4);
            let xy = positions.as_ptr().cast::<f64>();
            for i in (0..whole).map(|k| 4 * k) {
                // SAFETY: candidates `i..i + 4` exist: their 64 coordinate bytes and 16
                // index bytes are in the slices.
                let (first, second, indices) = unsafe {
                    (
                        _mm256_loadu_pd(xy.add(2 * i)),
                        _mm256_loadu_pd(xy.add(2 * i + 4)),
                        _mm_loadu_si128(items.as_ptr().add(i).cast()),
                    )
                };
                n += keep(first, second, indices, 0b1111, kept, n);
            }
            if left > 0 {
                let i = 4 * whole;
                let coordinates = _mm256_set1_epi64x((2 * left) as i64);
                let low = _mm256_cmpgt_epi64(coordinates, _mm256_setr_epi64x(0, 1, 2, 3));
                let high = _mm256_cmpgt_epi64(coordinates, _mm256_setr_epi64x(4, 5, 6, 7));
                let ids = _mm_cmpgt_epi32(_mm_set1_epi32(left as i32), _mm_setr_epi32(0, 1, 2, 3));
                // SAFETY: candidate `i` exists; the masks leave the lanes past the last
                // candidate untouched.
                let (first, second, indices) = unsafe {
                    (
                        _mm256_maskload_pd(xy.add(2 * i), low),
                        _mm256_maskload_pd(xy.add(2 * i + 4), high),
                        _mm_maskload_epi32(items.as_ptr().add(i).cast(), ids),
                    )
                };
                n += keep(first, second, indices, FIRST[left], kept, n);
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The candidates within reach, one row at a time by the iterator's filter.
    fn expected(
        rows: &[(Vec<u32>, Vec<Point2<f64>>)],
        p: Point2<f64>,
        reach2: f64,
    ) -> Vec<(u32, Point2<f64>)> {
        let inside = |q: &Point2<f64>| (q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y) <= reach2;
        rows.iter()
            .flat_map(|(items, positions)| items.iter().zip(positions).filter(|(_, q)| inside(q)))
            .map(|(&j, &q)| (j, q))
            .collect()
    }

    /// The first `n` candidates of `kept`.
    fn first(kept: &Kept, n: usize) -> Vec<(u32, Point2<f64>)> {
        kept.indices[..n].iter().copied().zip(kept.positions[..n].iter().copied()).collect()
    }

    #[test]
    fn every_path_keeps_what_a_filter_keeps() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut slow, mut fast) = (Kept::default(), Kept::default());
        for round in 0..2000 {
            let p = Point2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
            let reach: f64 = rng.random_range(0.5..3.0);
            // Points on the circle, within a rounding of it, and around it; rows of every
            // length up to 20 (of whole groups of four and not).
            let rows: Vec<(Vec<u32>, Vec<Point2<f64>>)> = (0..rng.random_range(0..6))
                .map(|_| {
                    let len = rng.random_range(0..21);
                    let items = (0..len).map(|_| rng.random()).collect();
                    let positions = (0..len)
                        .map(|_| match rng.random_range(0..3) {
                            0 => Point2::new(p.x + 3.0 * reach / 5.0, p.y - 4.0 * reach / 5.0),
                            1 => {
                                let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                                Point2::new(p.x + reach * angle.cos(), p.y + reach * angle.sin())
                            }
                            _ => Point2::new(
                                p.x + rng.random_range(-4.0..4.0),
                                p.y + rng.random_range(-4.0..4.0),
                            ),
                        })
                        .collect();
                    (items, positions)
                })
                .collect();
            let slices = || rows.iter().map(|(items, positions)| (&items[..], &positions[..]));
            let expected = expected(&rows, p, reach * reach);
            let m = one_by_one(slices(), p, reach * reach, &mut slow);
            let n = within(slices(), p, reach * reach, &mut fast);
            assert_eq!(first(&slow, m), expected, "one at a time, round {round}");
            assert_eq!(first(&fast, n), expected, "round {round}");
        }
    }

    #[test]
    fn a_candidate_exactly_at_the_reach_is_kept() {
        let items = [1, 2, 3, 4, 5];
        let positions =
            [(3.0, 4.0), (-3.0, -4.0), (5.0, 0.0), (0.0, -5.0), (4.0, 3.0)].map(|(x, y)| Point2::new(x, y));
        let mut kept = Kept::default();
        assert_eq!(within([(&items[..], &positions[..])], Point2::origin(), 25.0, &mut kept), 5);
        assert_eq!(first(&kept, 5), items.into_iter().zip(positions).collect::<Vec<_>>());
        assert_eq!(within([(&items[..], &positions[..])], Point2::origin(), 24.999_999_999, &mut kept), 0);
    }

    #[test]
    #[should_panic(expected = "a position for every index")]
    fn a_row_of_unlike_lengths_is_refused() {
        within([(&[1, 2][..], &[Point2::origin()][..])], Point2::origin(), 1.0, &mut Kept::default());
    }
}
