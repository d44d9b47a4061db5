//! Sorting a sensor's few dozen 64-bit words ([`crate::nearest`]'s hits, one word each)
//! by a bitonic network, eight words per AVX-512 register where the CPU has AVX-512F,
//! else four per AVX2 register where it has AVX2.
//!
//! A robot sorts its 12 to 40 or so hits every tick. The standard library's
//! `sort_unstable` branches on its comparisons, which distances make unpredictable; a
//! network makes the same compare-exchanges whatever the words: 8, 16, 32 or 64 lanes
//! (the list padded with `u64::MAX`), without a branch. AVX-512 has the unsigned 64-bit
//! minimum and maximum as single instructions, where AVX2 compares signed and blends
//! twice. A sorted list of words is the one order of them, so the result is
//! `sort_unstable`'s bit for bit, whichever path sorts it.
//!
//! ```
//! let mut words = vec![5u64, u64::MAX, 0, 1 << 63, 3, 3];
//! swarm_world::bitonic::sort(&mut words);
//! assert_eq!(words, [0, 3, 3, 5, 1 << 63, u64::MAX]);
//! ```

/// The longest list the network sorts; longer ones go to `sort_unstable`.
pub const NETWORK_MAX: usize = 64;

/// Sorts `words` in increasing order.
pub fn sort(words: &mut [u64]) {
    #[cfg(target_arch = "x86_64")]
    if words.len() > 1 && words.len() <= NETWORK_MAX {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            unsafe { avx512::sort(words) };
            return;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            unsafe { avx2::sort(words) };
            return;
        }
    }
    words.sort_unstable();
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        __m256i, _mm256_andnot_si256, _mm256_blendv_epi8, _mm256_cmpgt_epi64, _mm256_loadu_si256,
        _mm256_maskload_epi64, _mm256_maskstore_epi64, _mm256_or_si256, _mm256_permute4x64_epi64,
        _mm256_set1_epi64x, _mm256_set_epi64x, _mm256_storeu_si256, _mm256_xor_si256,
    };

    /// The most words the largest network's 16 registers hold ([`super::NETWORK_MAX`]:
    /// the tests sort every length up to that through [`super::sort`]).
    const MOST: usize = 4 * 16;

    /// Flipping the sign bit makes the signed comparison, the one AVX2 has for 64 bits,
    /// order the words as unsigned.
    const SIGN: i64 = i64::MIN;

    /// Sorts 2 to [`MOST`] words; panics on more.
    ///
    /// # Safety
    ///
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sort(words: &mut [u64]) {
        assert!(words.len() <= MOST, "{} words for the network", words.len());
        match words.len() {
            0..=8 => sort_in::<2>(words),
            9..=16 => sort_in::<4>(words),
            17..=32 => sort_in::<8>(words),
            _ => sort_in::<16>(words),
        }
    }

    /// Sorts `words` (at most `4 R` of them) padded to `4 R` in `R` registers: lane `i`
    /// of register `r` holds word `4 r + i`.
    #[target_feature(enable = "avx2")]
    fn sort_in<const R: usize>(words: &mut [u64]) {
        debug_assert!(words.len() <= 4 * R);
        let (sign, ones) = (_mm256_set1_epi64x(SIGN), _mm256_set1_epi64x(-1));
        let mut v = [_mm256_xor_si256(ones, sign); R];
        let (whole, rest) = (words.len() / 4, words.len() % 4);
        // The last few words' register is read and written under a mask: its lanes past the
        // end are not touched, and hold the pad.
        let tail = _mm256_cmpgt_epi64(_mm256_set1_epi64x(rest as i64), _mm256_set_epi64x(3, 2, 1, 0));
        for (reg, four) in v.iter_mut().zip(words.chunks_exact(4)) {
            // SAFETY: `four` holds the 32 bytes read; unaligned loads are allowed.
            *reg = _mm256_xor_si256(unsafe { _mm256_loadu_si256(four.as_ptr().cast()) }, sign);
        }
        if rest > 0 {
            // SAFETY: word `4 whole` is in `words`; the masked lanes past the end are not read.
            let read = unsafe { _mm256_maskload_epi64(words.as_ptr().add(4 * whole).cast(), tail) };
            v[whole] = _mm256_xor_si256(_mm256_or_si256(read, _mm256_andnot_si256(tail, ones)), sign);
        }
        network(&mut v);
        for (reg, four) in v.iter().zip(words.chunks_exact_mut(4)) {
            // SAFETY: `four` holds the 32 bytes written; unaligned stores are allowed.
            unsafe { _mm256_storeu_si256(four.as_mut_ptr().cast(), _mm256_xor_si256(*reg, sign)) };
        }
        if rest > 0 {
            let sorted = _mm256_xor_si256(v[whole], sign);
            // SAFETY: word `4 whole` is in `words`; the masked lanes past the end are not written.
            unsafe { _mm256_maskstore_epi64(words.as_mut_ptr().add(4 * whole).cast(), tail, sorted) };
        }
    }

    /// The bitonic network on `4 R` lanes (`R` a power of two, at least 2), in the form
    /// where every merge sorts up: merging blocks of `k` lanes first compares each lane of
    /// a block's first half with its mirror in the second (the flip), then lanes `k / 4`,
    /// `k / 8`, ..., 1 apart.
    #[target_feature(enable = "avx2")]
    fn network<const R: usize>(v: &mut [__m256i; R]) {
        // Lane pairs within a register, and which lane of a pair takes the larger word.
        let odd = _mm256_set_epi64x(-1, 0, -1, 0);
        let high = _mm256_set_epi64x(-1, -1, 0, 0);
        // k = 2, then k = 4.
        for r in v.iter_mut() {
            *r = in_lanes::<0b10_11_00_01>(*r, odd);
        }
        for r in v.iter_mut() {
            *r = in_lanes::<0b00_01_10_11>(*r, high);
            *r = in_lanes::<0b10_11_00_01>(*r, odd);
        }
        // k = 8, 16, ...: blocks of `k / 4` registers, each merge a function of its own so
        // that every loop's bounds are constants and it unrolls into straight code.
        merge::<R, 2>(v, odd, high);
        if R >= 4 {
            merge::<R, 4>(v, odd, high);
        }
        if R >= 8 {
            merge::<R, 8>(v, odd, high);
        }
        if R >= 16 {
            merge::<R, 16>(v, odd, high);
        }
    }

    /// Merges blocks of `B` registers (`4 B` lanes), each made of two sorted halves;
    /// `odd` and `high` as in [`network`].
    #[target_feature(enable = "avx2")]
    fn merge<const R: usize, const B: usize>(v: &mut [__m256i; R], odd: __m256i, high: __m256i) {
        for first in (0..R / B).map(|k| k * B) {
            for q in 0..B / 2 {
                let (a, b) = (first + q, first + B - 1 - q);
                let (low, up) = min_max(v[a], reverse(v[b]));
                v[a] = low;
                v[b] = reverse(up);
            }
        }
        for shift in (0..B.trailing_zeros().saturating_sub(1)).rev() {
            let apart = 1 << shift;
            for a in (0..R).filter(|a| a & apart == 0) {
                (v[a], v[a + apart]) = min_max(v[a], v[a + apart]);
            }
        }
        for r in v.iter_mut() {
            *r = in_lanes::<0b01_00_11_10>(*r, high);
            *r = in_lanes::<0b10_11_00_01>(*r, odd);
        }
    }

    /// Lane by lane, the smaller and the larger of `a` and `b` (signed).
    #[target_feature(enable = "avx2")]
    fn min_max(a: __m256i, b: __m256i) -> (__m256i, __m256i) {
        let a_larger = _mm256_cmpgt_epi64(a, b);
        (_mm256_blendv_epi8(a, b, a_larger), _mm256_blendv_epi8(b, a, a_larger))
    }

    /// Compare-exchanges the lanes of `a` paired by the permutation `P` (an involution):
    /// the lanes set in `larger` take the larger word of their pair, the others the smaller.
    #[target_feature(enable = "avx2")]
    fn in_lanes<const P: i32>(a: __m256i, larger: __m256i) -> __m256i {
        let b = _mm256_permute4x64_epi64::<P>(a);
        let take_b = _mm256_xor_si256(_mm256_cmpgt_epi64(a, b), larger);
        _mm256_blendv_epi8(a, b, take_b)
    }

    /// The lanes of `a` in reverse order.
    #[target_feature(enable = "avx2")]
    fn reverse(a: __m256i) -> __m256i {
        _mm256_permute4x64_epi64::<0b00_01_10_11>(a)
    }
}

/// The same network on AVX-512's eight lanes a register: unsigned 64-bit minimum and
/// maximum are single instructions there, where AVX2 compares signed and blends twice.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::{
        __m512i, __mmask8, _mm512_loadu_si512, _mm512_mask_blend_epi64, _mm512_mask_loadu_epi64,
        _mm512_mask_storeu_epi64, _mm512_max_epu64, _mm512_min_epu64, _mm512_permutexvar_epi64,
        _mm512_set1_epi64, _mm512_setr_epi64, _mm512_storeu_si512,
    };

    /// The most words the largest network's 8 registers hold (the tests sort every length
    /// up to that).
    const MOST: usize = 8 * 8;

    /// Sorts 2 to [`MOST`] words; panics on more.
    ///
    /// # Safety
    ///
    /// The CPU must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn sort(words: &mut [u64]) {
        assert!(words.len() <= MOST, "{} words for the network", words.len());
        match words.len() {
            0..=8 => sort_in::<1>(words),
            9..=16 => sort_in::<2>(words),
            17..=32 => sort_in::<4>(words),
            _ => sort_in::<8>(words),
        }
    }

    /// Sorts `words` (at most `8 R` of them) padded to `8 R` with `u64::MAX` in `R`
    /// registers: lane `i` of register `r` holds word `8 r + i`.
    #[target_feature(enable = "avx512f")]
    fn sort_in<const R: usize>(words: &mut [u64]) {
        debug_assert!(words.len() <= 8 * R);
        let pad = _mm512_set1_epi64(-1);
        let mut v = [pad; R];
        let (whole, rest) = (words.len() / 8, words.len() % 8);
        // The last few words' register is read and written under a mask: its lanes past the
        // end are not touched, and hold the pad.
        let tail: __mmask8 = (1u8 << rest).wrapping_sub(1);
        for (reg, eight) in v.iter_mut().zip(words.chunks_exact(8)) {
            // SAFETY: `eight` holds the 64 bytes read; unaligned loads are allowed.
            *reg = unsafe { _mm512_loadu_si512(eight.as_ptr().cast()) };
        }
        if rest > 0 {
            // SAFETY: word `8 whole` is in `words`; the masked lanes past the end are not read.
            v[whole] = unsafe { _mm512_mask_loadu_epi64(pad, tail, words.as_ptr().add(8 * whole).cast()) };
        }
        network(&mut v);
        for (reg, eight) in v.iter().zip(words.chunks_exact_mut(8)) {
            // SAFETY: `eight` holds the 64 bytes written; unaligned stores are allowed.
            unsafe { _mm512_storeu_si512(eight.as_mut_ptr().cast(), *reg) };
        }
        if rest > 0 {
            // SAFETY: word `8 whole` is in `words`; the masked lanes past the end are not written.
            unsafe { _mm512_mask_storeu_epi64(words.as_mut_ptr().add(8 * whole).cast(), tail, v[whole]) };
        }
    }

    /// The lane permutations of a register the network uses: each lane's partner `l ^ 1`,
    /// `l ^ 2`, `l ^ 3`, `l ^ 4` and `l ^ 7` (the reverse).
    struct Partners {
        one: __m512i,
        two: __m512i,
        three: __m512i,
        four: __m512i,
        reverse: __m512i,
    }

    /// The lanes that take the larger word of their pair when the partners are `l ^ 1`,
    /// `l ^ 2` or `l ^ 3`, and `l ^ 4` or `l ^ 7`.
    const ODD: __mmask8 = 0b1010_1010;
    const UPPER_OF_TWO: __mmask8 = 0b1100_1100;
    const UPPER_OF_FOUR: __mmask8 = 0b1111_0000;

    /// The bitonic network on `8 R` lanes (`R` a power of two), in the form where every
    /// merge sorts up, as [`super::avx2`]'s.
    #[target_feature(enable = "avx512f")]
    fn network<const R: usize>(v: &mut [__m512i; R]) {
        let xor = |m: i64| _mm512_setr_epi64(m, 1 ^ m, 2 ^ m, 3 ^ m, 4 ^ m, 5 ^ m, 6 ^ m, 7 ^ m);
        let p = Partners { one: xor(1), two: xor(2), three: xor(3), four: xor(4), reverse: xor(7) };
        // k = 2, 4, then 8, within each register.
        for r in v.iter_mut() {
            *r = in_lanes(*r, p.one, ODD);
            *r = in_lanes(*r, p.three, UPPER_OF_TWO);
            *r = in_lanes(*r, p.one, ODD);
            *r = in_lanes(*r, p.reverse, UPPER_OF_FOUR);
            *r = in_lanes(*r, p.two, UPPER_OF_TWO);
            *r = in_lanes(*r, p.one, ODD);
        }
        // k = 16, 32, 64: blocks of `k / 8` registers.
        if R >= 2 {
            merge::<R, 2>(v, &p);
        }
        if R >= 4 {
            merge::<R, 4>(v, &p);
        }
        if R >= 8 {
            merge::<R, 8>(v, &p);
        }
    }

    /// Merges blocks of `B` registers (`8 B` lanes), each made of two sorted halves.
    #[target_feature(enable = "avx512f")]
    fn merge<const R: usize, const B: usize>(v: &mut [__m512i; R], p: &Partners) {
        for first in (0..R / B).map(|k| k * B) {
            for q in 0..B / 2 {
                let (a, b) = (first + q, first + B - 1 - q);
                let mirror = _mm512_permutexvar_epi64(p.reverse, v[b]);
                let (low, up) = (_mm512_min_epu64(v[a], mirror), _mm512_max_epu64(v[a], mirror));
                v[a] = low;
                v[b] = _mm512_permutexvar_epi64(p.reverse, up);
            }
        }
        for shift in (0..B.trailing_zeros().saturating_sub(1)).rev() {
            let apart = 1 << shift;
            for a in (0..R).filter(|a| a & apart == 0) {
                let (low, up) = (_mm512_min_epu64(v[a], v[a + apart]), _mm512_max_epu64(v[a], v[a + apart]));
                (v[a], v[a + apart]) = (low, up);
            }
        }
        for r in v.iter_mut() {
            *r = in_lanes(*r, p.four, UPPER_OF_FOUR);
            *r = in_lanes(*r, p.two, UPPER_OF_TWO);
            *r = in_lanes(*r, p.one, ODD);
        }
    }

    /// Compare-exchanges the lanes of `a` paired by `partner` (an involution): the lanes
    /// set in `larger` take the larger word of their pair, the others the smaller.
    #[target_feature(enable = "avx512f")]
    fn in_lanes(a: __m512i, partner: __m512i, larger: __mmask8) -> __m512i {
        let b = _mm512_permutexvar_epi64(partner, a);
        _mm512_mask_blend_epi64(larger, _mm512_min_epu64(a, b), _mm512_max_epu64(a, b))
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};

    /// Every length the network takes and a few past it, of words drawn from the whole
    /// range, from a few values (many equal) and near the sign bit, come out as
    /// `sort_unstable` leaves them.
    #[test]
    fn sorts_as_the_standard_library_does() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in 0..=super::NETWORK_MAX + 3 {
            for draw in 0..40 {
                let words: Vec<u64> = (0..n)
                    .map(|_| match draw % 4 {
                        0 => rng.random(),
                        1 => rng.random_range(0..4),
                        2 => (1 << 63) + rng.random_range(0..3) - 1,
                        _ => f64::to_bits(rng.random_range(0.0..4.0)),
                    })
                    .collect();
                let mut want = words.clone();
                want.sort_unstable();
                let mut got = words.clone();
                super::sort(&mut got);
                assert_eq!(got, want, "{n} words, draw {draw}");
                // Each network this CPU runs, whichever `sort` picks.
                #[cfg(target_arch = "x86_64")]
                if (2..=super::NETWORK_MAX).contains(&n) {
                    if std::arch::is_x86_feature_detected!("avx2") {
                        let mut got = words.clone();
                        // SAFETY: the CPU has AVX2.
                        unsafe { super::avx2::sort(&mut got) };
                        assert_eq!(got, want, "AVX2, {n} words, draw {draw}");
                    }
                    if std::arch::is_x86_feature_detected!("avx512f") {
                        let mut got = words.clone();
                        // SAFETY: the CPU has AVX-512F.
                        unsafe { super::avx512::sort(&mut got) };
                        assert_eq!(got, want, "AVX-512, {n} words, draw {draw}");
                    }
                }
            }
        }
    }
}
