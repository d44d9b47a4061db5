//! Matching specificity `m`, the comparison kernel of the AAPD fault detector.
//!
//! This is equation `ok_spec` of the paper (`anticipating-degradation.tex`), as pinned down
//! by `docs/spec/READING.md`, section "Fault detection":
//!
//! ```text
//! m(a, b; s, g, k) = 1/dim * sum_dim  1/|kappa| * sum_{o in kappa}  G[ s - R_o ]
//! R_o              = sum_{n < eta(o)} | a[n] - b[n + o] |
//! kappa            = { 0, g, 2g, ... } up to tau - 1,   tau = |Lb - La| + k + 1
//! G(x)             = max(0, x)
//! ```
//!
//! * `a` is the shorter sequence (length `La`), `b` the longer (`Lb >= La`); if the caller
//!   passes them the other way round they are swapped. With equal lengths nothing is
//!   swapped and **argument order matters**: the shift is one-sided (`b` moves against `a`
//!   by `0 ..= tau - 1`, never backwards), so `m(p, q)` and `m(q, p)` can differ.
//! * `eta(o)` is the number of overlapping points at offset `o`: those `n` with `n < La`
//!   and `n + o < Lb`. It is `La` except at the `k` "overhang" offsets past `Lb - La`.
//! * `s` is the match threshold: an offset whose residual reaches `s` scores nothing, so
//!   `0 <= m <= s`, with `m = s` only when every offset matches perfectly (or overlaps
//!   no point at all, which needs `k >= La`; see [`matching_specificity`]).
//! * The residual uses `|..|` (the paper prints it without; signed residuals cancel).
//!
//! The paper's parameter sets (table `param_values`) are the associated constants of
//! [`MatchParams`].
//!
//! # Data layout
//! A [`Sequence`] is a borrowed, **dimension-major** buffer: all `len` values of
//! dimension 0, then all of dimension 1, and so on. The hot loop then reads two
//! contiguous `f64` runs, which LLVM turns into SIMD loads, and nothing is allocated per
//! call.
//!
//! # Why `f64`
//! Sequences are tiny (a 300 x 3 window is 7.2 KB, well inside L1), so `f32` would buy
//! almost no bandwidth, while its 24-bit mantissa would put rounding error (~1e-7 relative
//! over a 30-term residual) above the 1e-9 agreement that the reference vectors in
//! `matching-vectors.json` (rounded to 9 decimal places) allow, and close to thresholds
//! such as `theta_add` that `m` is compared against.
//!
//! # Determinism
//! The summation order is fixed by the code (four accumulators, combined pairwise) and
//! does not depend on the target's SIMD width, and Rust neither fuses nor reorders these
//! float operations, so a given input gives the same bits on every run and target. On
//! x86-64 a build for AVX2 is chosen at run time where the CPU has it (2.3x faster in
//! `cargo bench -p swarm-agent --bench matching`): the same operations, the same bits.
//!
//! # Many signatures against one window
//! The suppression term scores every member of a repertoire against each window it hears.
//! [`phased::PhasedWindow`] lays a window out once so that eight offsets are scored at
//! once (1.7-1.9x per call in the same bench, about 0.4 us to lay out a motor window),
//! again with the same bits.

#![warn(missing_docs)]

use std::iter::StepBy;
use std::ops::RangeInclusive;

pub mod phased;

/// Parameters of the matching specificity `m`: threshold `s`, offset resolution `g` and
/// permissible extra index offset `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchParams {
    /// Threshold `s`: an offset whose residual `R_o` is `s` or more scores 0; a perfect
    /// match scores `s`. Must be positive for `m` to be meaningful (`s <= 0` gives 0).
    pub s: f64,
    /// Resolution `g` of the convolution: offsets are `0, g, 2g, ...`. Must be at least 1.
    pub g: usize,
    /// Permissible extra offset `k`: offsets run up to `|Lb - La| + k`, i.e. `tau - 1`.
    pub k: usize,
}

impl MatchParams {
    /// Add rule, `p_i ∪ X`: `s = 1.5, g = 1, k = 10` (motor and sensor).
    pub const ADD_RULE: Self = Self { s: 1.5, g: 1, k: 10 };
    /// Motor signature against a behavioural window, `m(p_i, W)`: `s = 4, g = 5, k = 0`.
    pub const MOTOR_WINDOW: Self = Self { s: 4.0, g: 5, k: 0 };
    /// Motor signature against the learned faulty set, `m(p_i, Y)`: `s = 1.5, g = 1, k = 10`.
    pub const MOTOR_LEARNED: Self = Self { s: 1.5, g: 1, k: 10 };
    /// Sensor signature against a behavioural window, `m(p_i, W)`: `s = 5, g = 5, k = 0`.
    pub const SENSOR_WINDOW: Self = Self { s: 5.0, g: 5, k: 0 };
    /// Sensor signature against the learned faulty set, `m(p_i, Y)`: `s = 3.3, g = 1, k = 10`.
    pub const SENSOR_LEARNED: Self = Self { s: 3.3, g: 1, k: 10 };
}

/// A borrowed, dimension-major sequence of `len` points in `dims` dimensions
/// (motor: 3, `(v, omega, dP)` normalised; sensor: 1, `gamma / r_max`).
///
/// Value `n` of dimension `d` is `data[d * len + n]`.
#[derive(Clone, Copy, Debug)]
pub struct Sequence<'a> {
    data: &'a [f64],
    len: usize,
    dims: usize,
}

impl<'a> Sequence<'a> {
    /// Views `data` as `dims` consecutive runs of equal length.
    ///
    /// # Panics
    /// If `dims` is 0 or `data.len()` is not a multiple of `dims`.
    pub fn new(data: &'a [f64], dims: usize) -> Self {
        assert!(dims > 0, "a sequence needs at least one dimension");
        assert!(
            data.len().is_multiple_of(dims),
            "buffer of {} values is not {dims} runs of equal length",
            data.len()
        );
        Self { data, len: data.len() / dims, dims }
    }

    /// Number of points (`La` or `Lb`).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if the sequence has no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of dimensions (`dim` in the paper).
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The contiguous run of values of dimension `d`.
    ///
    /// # Panics
    /// If `d >= self.dims()`.
    pub fn dim(&self, d: usize) -> &'a [f64] {
        &self.data[d * self.len..(d + 1) * self.len]
    }
}

/// The offset set `kappa` for sequences of lengths `la` and `lb` (in either order):
/// `0, g, 2g, ...` while the offset is at most `|lb - la| + k` (`= tau - 1`).
///
/// # Panics
/// If `g` is 0.
pub fn offsets(la: usize, lb: usize, g: usize, k: usize) -> StepBy<RangeInclusive<usize>> {
    assert!(g > 0, "offset resolution g must be at least 1");
    (0..=la.abs_diff(lb) + k).step_by(g)
}

/// `|kappa|`, the number of items [`offsets`] yields, without iterating.
///
/// # Panics
/// If `g` is 0.
pub fn offset_count(la: usize, lb: usize, g: usize, k: usize) -> usize {
    assert!(g > 0, "offset resolution g must be at least 1");
    (la.abs_diff(lb) + k) / g + 1
}

/// Matching specificity `m(a, b; s, g, k)`, in `[0, s]`.
///
/// `a` and `b` may come in either length order (the shorter one plays `a`); with equal
/// lengths `b` is the one that is shifted. Identical constant sequences give exactly `s`;
/// sequences whose residual reaches `s` at every offset give exactly 0.
///
/// Edge case kept from the definition: an offset with no overlapping points (only
/// possible when `k >= La`) has residual 0 and so scores `s`, and an empty `a` gives `s`.
///
/// Allocates nothing; cost is about `dims * |kappa| * La` absolute differences.
///
/// # Panics
/// If the dimensions differ or `p.g` is 0.
///
/// # Example
/// ```
/// use swarm_agent::detector::matching::{matching_specificity, MatchParams, Sequence};
///
/// // One-dimensional sensor data (gamma / r_max): a steady signature and window.
/// let signature = [1.0; 30];
/// let window = [1.0; 300];
/// let m = matching_specificity(
///     Sequence::new(&signature, 1),
///     Sequence::new(&window, 1),
///     MatchParams::SENSOR_WINDOW,
/// );
/// assert_eq!(m, 5.0); // a perfect match at every offset scores s
///
/// // Two points in 2 dimensions, dimension-major: (0, 0), (1, 1).
/// let a = [0.0, 1.0, 0.0, 1.0];
/// let far = [9.0, 9.0, 9.0, 9.0];
/// let p = MatchParams { s: 1.0, g: 1, k: 0 };
/// assert_eq!(matching_specificity(Sequence::new(&a, 2), Sequence::new(&far, 2), p), 0.0);
/// ```
pub fn matching_specificity(a: Sequence<'_>, b: Sequence<'_>, p: MatchParams) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: this CPU has AVX2, just checked.
        return unsafe { specificity_avx2(a, b, p) };
    }
    specificity(a, b, p)
}

/// [`specificity`] compiled for AVX2, where the four accumulators of
/// [`residual_capped`] fill one register instead of two. The same operations in the same
/// order on each lane: the same bits as on baseline x86-64 (no fused multiply-add is
/// enabled, and Rust contracts none).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn specificity_avx2(a: Sequence<'_>, b: Sequence<'_>, p: MatchParams) -> f64 {
    specificity(a, b, p)
}

/// [`matching_specificity`], inlined into each build of it.
#[inline(always)]
fn specificity(a: Sequence<'_>, b: Sequence<'_>, p: MatchParams) -> f64 {
    assert_eq!(a.dims(), b.dims(), "sequences differ in dimension");
    let (a, b) = if a.len() > b.len() { (b, a) } else { (a, b) };
    let count = offset_count(a.len(), b.len(), p.g, p.k);
    // Score each offset as a fraction u_o = G[s - R_o] / s of s, and scale by s once at
    // the end. Means of exact 1s and 0s are then exact, so a perfect match gives exactly s
    // (summing 11 copies of s = 3.3 and dividing by 11 would not) and a total mismatch
    // exactly 0. Every dimension has the same |kappa|, so the mean over dimensions of the
    // means over offsets is one sum divided by dims * |kappa|.
    let inv_s = 1.0 / p.s;
    let mut fraction_sum = 0.0;
    for d in 0..a.dims() {
        fraction_sum += dimension_fraction_sum(0.0, a.dim(d), b.dim(d), p, inv_s, 0);
    }
    p.s * (fraction_sum / (a.dims() * count) as f64)
}

/// `sum` plus, one by one, `G[s - R_o] / s` for the offsets `o = from, from + g, ...` of
/// `kappa`, for one dimension (`a.len() <= b.len()`; `inv_s` is `1 / s`).
#[inline(always)]
fn dimension_fraction_sum(
    mut sum: f64,
    a: &[f64],
    b: &[f64],
    p: MatchParams,
    inv_s: f64,
    from: usize,
) -> f64 {
    let s = p.s;
    for o in (from..=b.len() - a.len() + p.k).step_by(p.g) {
        // eta(o): points n < La with n + o < Lb. `start` keeps the slice in bounds when an
        // overhang offset (k >= La) leaves no overlap at all.
        let eta = a.len().min(b.len().saturating_sub(o));
        let start = o.min(b.len());
        let r = residual_capped(&a[..eta], &b[start..start + eta], s);
        if r < s {
            // r < s in exact terms, but r * inv_s may round to just above 1; clamp.
            sum += (1.0 - r * inv_s).max(0.0);
        }
    }
    sum
}

/// `sum |a[n] - b[n]|` in a fixed order, or any value `>= s` once the running sum has
/// reached `s`.
///
/// Four accumulators over chunks of 4 points: the compiler may not reassociate
/// floating-point adds, so one running sum would neither vectorise nor pipeline; four
/// lanes become two SSE2 registers on baseline x86-64, one with AVX2 (measured 15-40%
/// faster than the plain loop on a noisy 2-core VM). The early exit cannot change `m`:
/// every term is non-negative and IEEE addition is monotone, so a partial sum that has
/// reached `s` only grows, and the offset would score 0 either way.
#[inline(always)]
fn residual_capped(a: &[f64], b: &[f64], s: f64) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let (a_quads, a_tail) = a.as_chunks::<4>();
    let (b_quads, b_tail) = b.as_chunks::<4>();
    let mut acc = [0.0f64; 4];
    for (q, (x, y)) in a_quads.iter().zip(b_quads).enumerate() {
        for i in 0..4 {
            acc[i] += (x[i] - y[i]).abs();
        }
        // Check the cap every 8 points: for a 30-point signature that is 3 checks, enough
        // to skip much of a mismatching offset without stalling the adds of a matching one.
        if q % 2 == 1 {
            let partial = (acc[0] + acc[1]) + (acc[2] + acc[3]);
            if partial >= s {
                return partial;
            }
        }
    }
    let mut r = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in a_tail.iter().zip(b_tail) {
        r += (x - y).abs();
    }
    r
}

#[cfg(test)]
mod tests {
    use super::{matching_specificity, residual_capped, specificity, MatchParams, Sequence};

    /// Uniform numbers in [0, 1) from a linear congruential generator seeded `state`.
    pub(super) fn units(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Whichever build [`matching_specificity`] runs (AVX2 where the CPU has it), it gives
    /// the bits of the baseline build, for every shape the detector evaluates.
    #[test]
    fn every_build_of_the_kernel_gives_the_same_bits() {
        let mut unit = units(11);
        let shapes = [
            (30, 300, 3, 4.0, 5, 0),
            (30, 300, 1, 5.0, 5, 0),
            (30, 30, 3, 1.5, 1, 10),
            (7, 13, 2, 0.8, 2, 3),
        ];
        let mut scores = Vec::new();
        for (la, lb, dims, s, g, k) in shapes {
            let p = MatchParams { s, g, k };
            for spread in [0.02, 0.1, 0.5] {
                let base: Vec<f64> = (0..lb * dims).map(|_| unit()).collect();
                let a: Vec<f64> = (0..la * dims).map(|i| base[i] + spread * unit()).collect();
                let (a, b) = (Sequence::new(&a, dims), Sequence::new(&base, dims));
                let m = matching_specificity(a, b, p);
                assert_eq!(m.to_bits(), specificity(a, b, p).to_bits(), "{la} vs {lb}, {dims} dims");
                scores.push(m);
            }
        }
        assert!(scores.iter().any(|&m| m > 0.0) && scores.iter().any(|&m| m < 0.5), "{scores:?}");
    }

    /// The cap only ever replaces a residual that would have reached `s` anyway: below
    /// the cap the result is bit-identical to the uncapped sum, above it both are `>= s`.
    #[test]
    fn early_exit_never_changes_a_score() {
        let mut unit = units(1);
        let (mut below, mut capped) = (0, 0);
        for len in 0..64 {
            for _ in 0..200 {
                let a: Vec<f64> = (0..len).map(|_| unit()).collect();
                let b: Vec<f64> = (0..len).map(|_| unit()).collect();
                // s around the typical residual, so both outcomes occur.
                let s = len as f64 * (0.2 + 0.3 * unit());
                let full = residual_capped(&a, &b, f64::INFINITY);
                let r = residual_capped(&a, &b, s);
                if r < s {
                    assert_eq!(r.to_bits(), full.to_bits());
                    below += 1;
                } else {
                    assert!(full >= s);
                    capped += 1;
                }
            }
        }
        assert!(below > 1000 && capped > 1000, "{below} below, {capped} capped");
    }
}
