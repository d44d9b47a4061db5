//! A behavioural window laid out by offset phase, so that the matching specificity scores
//! eight offsets of one signature at once: the suppression term's kernel.
//!
//! `m(p_i, W_j)` slides a 30-point signature along a 300-point window in steps of `g`.
//! [`matching_specificity`](super::matching_specificity) sums each offset's residual
//! `R_o` in turn; here each of eight lanes holds one offset, so a point `a[n]` is set
//! against `b[n + o]` for eight offsets `o = g j` at once. Those eight values lie `g` apart
//! in `b`, so the window is stored once per update split into its `g` phases (`b[r]`,
//! `b[r + g]`, `b[r + 2g]`, ... for each `r < g`), where they lie side by side and are read
//! with one load. A robot scores every member of its repertoire against each window it
//! hears, so one split serves them all.
//!
//! # The same bits
//! Each lane does, for its offset, the operations of
//! [`residual_capped`](super::residual_capped) in the same order: four accumulators over
//! the points `n = i mod 4`, combined pairwise, then the tail points one by one. The
//! scores are summed in the order of the offsets. A block of eight stops early only when
//! every lane's partial sum has reached `s`, where each offset scores 0 either way; a lane
//! that reached `s` before the others keeps adding terms that are not negative, so it stays
//! at or above `s`. [`PhasedWindow::specificity`] therefore returns exactly
//! [`matching_specificity`](super::matching_specificity)'s bits (tests below, and
//! `every_build_of_the_kernel_gives_the_same_bits`). Offsets that overhang the window
//! (only with `k > 0`) are summed by the per-offset code.

use super::{dimension_fraction_sum, matching_specificity, offset_count, MatchParams, Sequence};

/// Offsets scored together: one AVX-512 register of `f64`, two of AVX2.
const LANES: usize = 8;

/// The longer sequence `b` of `m(a, b; s, g, k)` (a behavioural window `W`), split by
/// the phase of its index modulo `g` into rows of a scratch buffer that the caller keeps
/// from window to window (it grows only for a window larger than any before).
///
/// ```
/// use swarm_agent::detector::matching::phased::PhasedWindow;
/// use swarm_agent::detector::matching::{matching_specificity, MatchParams, Sequence};
///
/// let window: Vec<f64> = (0..300).map(|n| (n as f64 * 0.1).sin()).collect();
/// let signature: Vec<f64> = window[40..70].to_vec();
/// let (a, b) = (Sequence::new(&signature, 1), Sequence::new(&window, 1));
/// let mut scratch = Vec::new();
/// let phased = PhasedWindow::split(b, MatchParams::SENSOR_WINDOW.g, &mut scratch);
/// let m = phased.specificity(a, MatchParams::SENSOR_WINDOW);
/// assert_eq!(m.to_bits(), matching_specificity(a, b, MatchParams::SENSOR_WINDOW).to_bits());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct PhasedWindow<'a> {
    /// `b` as given: for the overhanging offsets, and for calls the split does not serve.
    plain: Sequence<'a>,
    /// For each dimension `d` and phase `r < g`, a row of `stride` values:
    /// `b_d[r], b_d[r + g], ...`, then `+inf`, which scores nothing and lets a block stop.
    rows: &'a [f64],
    g: usize,
    stride: usize,
}

impl<'a> PhasedWindow<'a> {
    /// Lays out `b` in `scratch` for offsets in steps of `g`.
    ///
    /// # Panics
    /// If `g` is 0.
    pub fn split(b: Sequence<'a>, g: usize, scratch: &'a mut Vec<f64>) -> Self {
        assert!(g > 0, "offset resolution g must be at least 1");
        // A lane reads up to LANES - 1 values past the last offset's: a full row of
        // padding keeps every read in bounds.
        let stride = b.len().div_ceil(g) + LANES;
        scratch.resize(b.dims() * g * stride, 0.0);
        let mut rows = scratch.chunks_exact_mut(stride);
        for d in 0..b.dims() {
            let run = b.dim(d);
            for phase in 0..g {
                let row = rows.next().expect("a row per dimension and phase");
                let used = run.len().saturating_sub(phase).div_ceil(g);
                for (m, slot) in row[..used].iter_mut().enumerate() {
                    *slot = run[phase + m * g];
                }
                row[used..].fill(f64::INFINITY);
            }
        }
        Self { plain: b, rows: scratch, g, stride }
    }

    /// `m(a, b; s, g, k)` with `b` this window: the bits of
    /// [`matching_specificity`](super::matching_specificity)`(a, b, p)`. A call the split
    /// does not serve (a different `g`, or `a` longer than `b`) is handed to it whole.
    ///
    /// # Panics
    /// If the dimensions differ.
    pub fn specificity(&self, a: Sequence<'_>, p: MatchParams) -> f64 {
        assert_eq!(a.dims(), self.plain.dims(), "sequences differ in dimension");
        if p.g != self.g || a.len() > self.plain.len() {
            return matching_specificity(a, self.plain, p);
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: this CPU has AVX-512F, just checked.
                return unsafe { phased_avx512(self, a, p) };
            }
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: this CPU has AVX2, just checked.
                return unsafe { phased_avx2(self, a, p) };
            }
        }
        phased(self, a, p)
    }
}

/// [`phased`] compiled for AVX-512F: one register per accumulator of eight lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn phased_avx512(w: &PhasedWindow<'_>, a: Sequence<'_>, p: MatchParams) -> f64 {
    phased(w, a, p)
}

/// [`phased`] compiled for AVX2: two registers per accumulator.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn phased_avx2(w: &PhasedWindow<'_>, a: Sequence<'_>, p: MatchParams) -> f64 {
    phased(w, a, p)
}

/// [`PhasedWindow::specificity`] for `a` no longer than the window and `p.g == w.g`,
/// inlined into each build of it.
#[inline(always)]
fn phased(w: &PhasedWindow<'_>, a: Sequence<'_>, p: MatchParams) -> f64 {
    let (g, plain) = (w.g, w.plain);
    let count = offset_count(a.len(), plain.len(), g, p.k);
    // offsets o = g j with o + La <= Lb, where every point of `a` overlaps `b`
    let full = (plain.len() - a.len()) / g + 1;
    let inv_s = 1.0 / p.s;
    let mut fraction_sum = 0.0;
    for d in 0..a.dims() {
        let rows = &w.rows[d * g * w.stride..(d + 1) * g * w.stride];
        let mut sum = 0.0;
        for first in (0..full).step_by(LANES) {
            let r = block_residuals(a.dim(d), rows, w.stride, g, first, p.s);
            for &r in &r[..LANES.min(full - first)] {
                if r < p.s {
                    sum += (1.0 - r * inv_s).max(0.0);
                }
            }
        }
        // the offsets past Lb - La (k > 0), each on its own, after the others in order
        let sum = dimension_fraction_sum(sum, a.dim(d), plain.dim(d), p, inv_s, full * g);
        fraction_sum += sum;
    }
    p.s * (fraction_sum / (a.dims() * count) as f64)
}

/// The residuals `R_o` of the eight offsets `o = g (first + j)`, `j < 8`, each as
/// [`residual_capped`] computes it, or a value `>= s` for all eight once each has
/// reached `s`. Lanes past the window's last full offset read `+inf` or the next values:
/// the caller ignores them.
#[inline(always)]
fn block_residuals(a: &[f64], rows: &[f64], stride: usize, g: usize, first: usize, s: f64) -> [f64; LANES] {
    let mut acc = [[0.0f64; LANES]; 4];
    // b[n + g (first + j)] lies in row n mod g at n / g + first + j: from one point to
    // the next, one row down, or from the last row back to the first, one value on
    let (mut phase, mut start) = (0, first);
    let last_row = (g - 1) * stride;
    assert!(
        a.len().saturating_sub(1) / g + first + LANES <= stride && g * stride <= rows.len(),
        "a block's points read past their rows"
    );
    let mut next_point = || -> &[f64; LANES] {
        let at = start;
        phase += 1;
        if phase == g {
            phase = 0;
            start = start + 1 - last_row;
        } else {
            start += stride;
        }
        // SAFETY: point n reads LANES values from n / g + first on in row n mod g < g;
        // the assertion above keeps the last point's (the farthest in any row) in its row.
        unsafe { &*(rows.as_ptr().add(at) as *const [f64; LANES]) }
    };
    let quads = a.len() / 4;
    for q in 0..quads {
        for (i, acc) in acc.iter_mut().enumerate() {
            let x = a[4 * q + i];
            let y = next_point();
            for l in 0..LANES {
                acc[l] += (x - y[l]).abs();
            }
        }
        // the cap is checked where residual_capped checks it, every 8 points
        if q % 2 == 1 {
            let partial = combine(&acc);
            if partial.iter().all(|&r| r >= s) {
                return partial;
            }
        }
    }
    let mut r = combine(&acc);
    for &x in &a[4 * quads..] {
        let y = next_point();
        for l in 0..LANES {
            r[l] += (x - y[l]).abs();
        }
    }
    r
}

/// `(acc0 + acc1) + (acc2 + acc3)` in each lane.
#[inline(always)]
fn combine(acc: &[[f64; LANES]; 4]) -> [f64; LANES] {
    std::array::from_fn(|l| (acc[0][l] + acc[1][l]) + (acc[2][l] + acc[3][l]))
}

#[cfg(test)]
mod tests {
    use super::super::tests::units;
    use super::*;

    /// Random shapes, spreads around every threshold, non-finite values: the split gives
    /// the per-offset kernel's bits, in this CPU's build and the baseline one.
    #[test]
    fn the_split_window_gives_the_per_offset_bits() {
        let mut unit = units(5);
        let mut scores = Vec::new();
        let mut scratch = Vec::new();
        for case in 0..600 {
            let dims = 1 + case % 3;
            let lb = (unit() * 320.0) as usize;
            let la = ((unit() * 40.0) as usize).min(lb + (case % 5 == 0) as usize);
            let g = 1 + (unit() * 7.0) as usize;
            let k = if case % 4 == 0 { (unit() * 12.0) as usize } else { 0 };
            let s = 0.5 + unit() * 6.0;
            let spread = [0.01, 0.05, 0.2, 1.0][case % 4];
            let mut b: Vec<f64> = (0..lb * dims).map(|_| unit()).collect();
            let mut a: Vec<f64> = (0..la * dims).map(|_| 0.5 + spread * (unit() - 0.5)).collect();
            if case % 50 == 7 && !a.is_empty() && !b.is_empty() {
                a[0] = f64::NAN;
                b[lb * dims - 1] = f64::INFINITY;
            }
            let (sa, sb) = (Sequence::new(&a, dims), Sequence::new(&b, dims));
            let p = MatchParams { s, g, k };
            let phased_window = PhasedWindow::split(sb, g, &mut scratch);
            let expected = matching_specificity(sa, sb, p);
            let got = phased_window.specificity(sa, p);
            assert_eq!(
                got.to_bits(),
                expected.to_bits(),
                "case {case}: {la} vs {lb}, {dims} dims, g {g}, k {k}"
            );
            if la <= lb {
                assert_eq!(
                    phased(&phased_window, sa, p).to_bits(),
                    expected.to_bits(),
                    "baseline build, case {case}"
                );
            }
            scores.push(expected);
        }
        let positive = scores.iter().filter(|&&m| m > 0.0).count();
        assert!(positive > 100 && positive < 550, "{positive} of 600 scores above 0");
    }

    /// The window's own shapes: a 30-point signature against a 300-point window, `g = 5`,
    /// `k = 0`, motor and sensor, with residuals below and above `s`.
    #[test]
    fn the_detectors_shapes_give_the_per_offset_bits() {
        let mut unit = units(9);
        let mut scratch = Vec::new();
        for (dims, p) in [(3, MatchParams::MOTOR_WINDOW), (1, MatchParams::SENSOR_WINDOW)] {
            for spread in [0.0, 0.02, 0.1, 0.3] {
                let b: Vec<f64> = (0..300 * dims).map(|_| 0.5 + 0.1 * unit()).collect();
                let a: Vec<f64> = (0..30 * dims).map(|i| b[i + 40] + spread * unit()).collect();
                let (sa, sb) = (Sequence::new(&a, dims), Sequence::new(&b, dims));
                let got = PhasedWindow::split(sb, p.g, &mut scratch).specificity(sa, p);
                assert_eq!(
                    got.to_bits(),
                    matching_specificity(sa, sb, p).to_bits(),
                    "{dims} dims, spread {spread}"
                );
            }
        }
    }

    #[test]
    fn a_call_the_split_does_not_serve_is_scored_whole() {
        let long: Vec<f64> = (0..60).map(|n| n as f64 / 60.0).collect();
        let short: Vec<f64> = long[..20].to_vec();
        let mut scratch = Vec::new();
        let w = PhasedWindow::split(Sequence::new(&short, 1), 5, &mut scratch);
        let p = MatchParams { s: 2.0, g: 1, k: 3 };
        let (a, b) = (Sequence::new(&long, 1), Sequence::new(&short, 1));
        assert_eq!(w.specificity(a, p).to_bits(), matching_specificity(a, b, p).to_bits());
        assert_eq!(
            w.specificity(a, MatchParams { g: 5, ..p }).to_bits(),
            matching_specificity(a, b, MatchParams { g: 5, ..p }).to_bits()
        );
    }
}
