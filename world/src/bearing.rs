//! Where a sensed point lies from the sensing robot: its distance and its direction in the
//! robot's frame; for the bodies a sensor hits, four at a time in AVX2 registers where the
//! CPU has AVX2.
//!
//! A robot in a crowd hits some 25 bodies a tick, and each costs a square root and two
//! divisions. Four at a time, the last few of a list included, a body costs about 16
//! instructions. Both paths make the same operations in the same order on each body, so
//! their results are the same bit for bit.

use nalgebra::Point2;

/// The sensing robot's centre and heading (as its sine and cosine).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// The centre, m.
    pub(crate) p: Point2<f64>,
    /// The heading's sine.
    pub(crate) sin_h: f64,
    /// The heading's cosine.
    pub(crate) cos_h: f64,
}

impl Frame {
    /// The unit vector toward `(dx, dy)` at distance `d`, turned into the robot's frame;
    /// `[1, 0]` (straight ahead) at distance 0.
    pub(crate) fn direction(&self, dx: f64, dy: f64, d: f64) -> [f64; 2] {
        if d > 0.0 {
            [(dx * self.cos_h + dy * self.sin_h) / d, (dy * self.cos_h - dx * self.sin_h) / d]
        } else {
            [1.0, 0.0]
        }
    }

    /// The distance to `q` and the direction toward it.
    pub(crate) fn bearing(&self, q: Point2<f64>) -> (f64, [f64; 2]) {
        let (dx, dy) = (q.x - self.p.x, q.y - self.p.y);
        let d = (dx * dx + dy * dy).sqrt();
        (d, self.direction(dx, dy, d))
    }
}

/// Sets `d` and `direction` to the [`Frame::bearing`] of each of `centres`, in order.
pub(crate) fn bearings(
    frame: &Frame,
    centres: &[Point2<f64>],
    d: &mut Vec<f64>,
    direction: &mut Vec<[f64; 2]>,
) {
    d.clear();
    direction.clear();
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { avx2::bearings(frame, centres, d, direction) };
        return;
    }
    for &q in centres {
        let (distance, toward) = frame.bearing(q);
        d.push(distance);
        direction.push(toward);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_div_pd, _mm256_loadu_pd, _mm256_mul_pd,
        _mm256_permute4x64_pd, _mm256_set1_pd, _mm256_setr_pd, _mm256_setzero_pd, _mm256_sqrt_pd,
        _mm256_storeu_pd, _mm256_sub_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd, _CMP_GT_OQ,
    };

    use nalgebra::Point2;

    use crate::bearing::Frame;

    /// A point is two `f64`s, x then y: `Point2` is `repr(C)` over an array of two.
    const _: () = assert!(std::mem::size_of::<Point2<f64>>() == 16);

    /// [`crate::bearing::bearings`] four at a time, appended to the empty `d` and `direction`.
    ///
    /// # Safety
    ///
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn bearings(
        frame: &Frame,
        centres: &[Point2<f64>],
        d: &mut Vec<f64>,
        direction: &mut Vec<[f64; 2]>,
    ) {
        let at = _mm256_setr_pd(frame.p.x, frame.p.y, frame.p.x, frame.p.y);
        let (cos, sin) = (_mm256_set1_pd(frame.cos_h), _mm256_set1_pd(frame.sin_h));
        let (ahead, zero) = (_mm256_set1_pd(1.0), _mm256_setzero_pd());
        d.reserve(centres.len() + 3);
        direction.reserve(centres.len() + 3);
        let four_at_a_time = |four: [Point2<f64>; 4]| {
            // SAFETY: `four` is 64 bytes, two points per load.
            let (a, b) = unsafe {
                let xy = four.as_ptr().cast::<f64>();
                (_mm256_sub_pd(_mm256_loadu_pd(xy), at), _mm256_sub_pd(_mm256_loadu_pd(xy.add(4)), at))
            };
            // The offsets of points 0, 2, 1 and 3, in that order.
            let (dx, dy) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
            let distance = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
            let ux = _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(dx, cos), _mm256_mul_pd(dy, sin)), distance);
            let uy = _mm256_div_pd(_mm256_sub_pd(_mm256_mul_pd(dy, cos), _mm256_mul_pd(dx, sin)), distance);
            let beyond = _mm256_cmp_pd::<_CMP_GT_OQ>(distance, zero);
            let (ux, uy) = (_mm256_blendv_pd(ahead, ux, beyond), _mm256_blendv_pd(zero, uy, beyond));
            let (mut distances, mut directions) = ([0.0; 4], [[0.0; 2]; 4]);
            // SAFETY: each store writes 32 bytes, the size of the array it is given (the
            // second into the second half of `directions`).
            unsafe {
                _mm256_storeu_pd(distances.as_mut_ptr(), _mm256_permute4x64_pd::<0b11_01_10_00>(distance));
                // The directions of points 0 and 1, then of 2 and 3.
                let out = directions.as_mut_ptr().cast::<f64>();
                _mm256_storeu_pd(out, _mm256_unpacklo_pd(ux, uy));
                _mm256_storeu_pd(out.add(4), _mm256_unpackhi_pd(ux, uy));
            }
            (distances, directions)
        };
        let mut fours = centres.chunks_exact(4);
        for four in fours.by_ref() {
            let (distances, directions) = four_at_a_time([four[0], four[1], four[2], four[3]]);
            d.extend_from_slice(&distances);
            direction.extend_from_slice(&directions);
        }
        let rest = fours.remainder();
        if let Some(&last) = rest.last() {
            // The lanes past the last point repeat it.
            let mut four = [last; 4];
            four[..rest.len()].copy_from_slice(rest);
            let (distances, directions) = four_at_a_time(four);
            for (&distance, &toward) in distances.iter().zip(&directions).take(rest.len()) {
                d.push(distance);
                direction.push(toward);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn four_at_a_time_is_one_at_a_time_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for count in 0..30 {
            for _ in 0..40 {
                let theta: f64 = rng.random_range(-4.0..4.0);
                let p = Point2::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0));
                let frame = Frame { p, sin_h: theta.sin(), cos_h: theta.cos() };
                // Some at the robot's own centre (distance 0), some far, some near.
                let points: Vec<Point2<f64>> = (0..count)
                    .map(|k| match k % 5 {
                        0 => p,
                        1 => Point2::new(p.x + rng.random_range(-1e-9..1e-9), p.y),
                        _ => {
                            Point2::new(p.x + rng.random_range(-5.0..5.0), p.y + rng.random_range(-5.0..5.0))
                        }
                    })
                    .collect();
                let (mut d, mut direction) = (vec![7.0], Vec::new());
                bearings(&frame, &points, &mut d, &mut direction);
                let got: Vec<(usize, f64, [f64; 2])> =
                    d.iter().zip(&direction).enumerate().map(|(k, (&d, &u))| (k, d, u)).collect();
                let want: Vec<(usize, f64, [f64; 2])> = points
                    .iter()
                    .enumerate()
                    .map(|(k, &q)| {
                        let (d, direction) = frame.bearing(q);
                        (k, d, direction)
                    })
                    .collect();
                let bits = |v: &[(usize, f64, [f64; 2])]| {
                    v.iter()
                        .map(|&(k, d, [x, y])| (k, d.to_bits(), x.to_bits(), y.to_bits()))
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&got), bits(&want), "{count} points");
            }
        }
    }

    #[test]
    fn a_point_at_the_centre_is_straight_ahead() {
        let frame = Frame { p: Point2::new(1.0, 2.0), sin_h: 1.0, cos_h: 0.0 };
        assert_eq!(frame.bearing(Point2::new(1.0, 2.0)), (0.0, [1.0, 0.0]));
        assert_eq!(frame.bearing(Point2::new(1.0, 5.0)), (3.0, [1.0, 0.0]));
        assert_eq!(frame.bearing(Point2::new(4.0, 2.0)), (3.0, [0.0, -1.0]));
    }
}
