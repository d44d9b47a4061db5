//! Angles, computed the same way on every machine.
//!
//! [`atan2`] is built from IEEE-754 additions, multiplications and divisions only (no
//! platform libm), so bearings, and with them whole trials, are bit-identical across
//! machines and processes. It is also several times faster than libm's, which matters:
//! every sensed robot and wall costs one bearing per tick.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

/// `tan(pi / 8)`: below it the arctangent series converges fast.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// Coefficients of the odd arctangent series, `(-1)^k / (2k + 1)`.
const SERIES: [f64; 12] = {
    let mut c = [0.0; 12];
    let mut k = 0;
    while k < 12 {
        c[k] = if k % 2 == 0 { 1.0 } else { -1.0 } / (2 * k + 1) as f64;
        k += 1;
    }
    c
};

/// `atan(x)` for `|x| <= tan(pi/8)`: the Taylor series to `x^23`; the first omitted
/// term is below `tan(pi/8)^25 / 25 < 3e-11`.
fn atan_small(x: f64) -> f64 {
    let x2 = x * x;
    let mut sum = 0.0;
    for c in SERIES.iter().rev() {
        sum = sum * x2 + c;
    }
    x * sum
}

/// `atan(x)` for `x >= 0`.
fn atan_pos(x: f64) -> f64 {
    if x > 1.0 {
        FRAC_PI_2 - atan_pos(1.0 / x)
    } else if x > TAN_PI_8 {
        // atan(x) = pi/4 + atan((x - 1) / (x + 1)), the argument in (-tan(pi/8), 0].
        FRAC_PI_4 - atan_small((1.0 - x) / (1.0 + x))
    } else {
        atan_small(x)
    }
}

/// The angle of the vector `(x, y)`, in (-pi, pi], like `f64::atan2(y, x)` to within
/// 1e-10 rad; 0 for the zero vector.
///
/// ```
/// use swarm_protocol::angle::atan2;
/// assert!((atan2(1.0, 1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
/// assert!((atan2(-1.0, -1.0) + 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-12);
/// ```
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let a = if ay <= ax { atan_pos(ay / ax) } else { FRAC_PI_2 - atan_pos(ax / ay) };
    let a = if x < 0.0 { PI - a } else { a };
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// Wraps an angle into (-pi, pi].
///
/// ```
/// use swarm_protocol::angle::wrap;
/// assert_eq!(wrap(std::f64::consts::PI), std::f64::consts::PI);
/// assert!((wrap(-std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-15);
/// ```
pub fn wrap(a: f64) -> f64 {
    // The usual case (within one turn either way) without a division.
    let mut w = if (-3.0 * PI..=3.0 * PI).contains(&a) { a } else { a % TAU };
    if w > PI {
        w -= TAU;
    } else if w <= -PI {
        w += TAU;
    }
    if w > PI {
        w -= TAU;
    } else if w <= -PI {
        w += TAU;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_matches_libm_everywhere() {
        let mut worst: f64 = 0.0;
        for i in 0..20_000 {
            let t = i as f64 * 0.000_314_159_3 * 1.0001;
            for r in [1e-6, 0.3, 1.0, 7.5, 1e6] {
                let (y, x) = ((t * 7.0).sin() * r, (t * 7.0).cos() * r);
                worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 1e-10, "{worst}");
        for (y, x) in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0), (-3.0, 4.0)] {
            assert!((atan2(y, x) - f64::atan2(y, x)).abs() < 1e-10, "{y} {x}");
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn wrap_lands_in_range() {
        for i in -2000..2000 {
            let a = i as f64 * 0.0137;
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
        assert!(wrap(1e9) > -PI && wrap(1e9) <= PI);
    }
}
