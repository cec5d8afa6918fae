//! Lanes: the pair terms are written once over a lane type — [`f64`] (one pair at a time) or,
//! on x86-64 with AVX2, [`F64x4`] (four pairs of one particle in one register) — so that the
//! vector path computes every pair with exactly the scalar path's IEEE operations (the same
//! additions, multiplications, divisions and square roots in the same order, no fused
//! multiply–add): results are bit-identical with and without AVX2.
//!
//! Branches of the terms become masks: `choose!` evaluates one side when every lane agrees
//! (for `f64`, always: a plain `if`) and both sides, blended, when they differ; `pick!`
//! always blends on vector lanes.
//!
//! The vector types are crate-private: their safe methods use AVX instructions, and only the
//! pair loop, after checking the CPU ([`avx2_available`]), runs them.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `choose!(L, m, a, b)`: `a` where the mask `m` holds, else `b`, for the lane type `L`;
/// evaluates only the side that every lane needs (for `f64`, a plain `if`), both sides
/// blended when the lanes differ. A macro, not a function taking closures, so that both
/// sides are compiled inline into the AVX2 code (closures were not inlined, and the
/// intrinsics in them then ran as calls).
macro_rules! choose {
    ($L:ty, $m:expr, $a:expr, $b:expr) => {{
        let m = $m;
        if $crate::engine::lanes::Mask::all(m) {
            $a
        } else if $crate::engine::lanes::Mask::none(m) {
            $b
        } else {
            <$L as $crate::engine::lanes::Lanes>::select(m, $a, $b)
        }
    }};
}
pub(crate) use choose;

/// `pick!(L, m, a, b)`: like [`choose!`], but on vector lanes it always evaluates both sides
/// and blends, without testing the mask: for cheap sides whose mask varies from group to group
/// (the kernel's inner and outer branch), where the test would be mispredicted.
macro_rules! pick {
    ($L:ty, $m:expr, $a:expr, $b:expr) => {{
        if <$L as $crate::engine::lanes::Lanes>::LANES == 1 {
            $crate::engine::lanes::choose!($L, $m, $a, $b)
        } else {
            <$L as $crate::engine::lanes::Lanes>::select($m, $a, $b)
        }
    }};
}
pub(crate) use pick;

/// A per-lane condition.
pub trait Mask: Copy {
    fn all(self) -> bool;
    fn none(self) -> bool;
    fn and(self, o: Self) -> Self;
    /// The opposite condition.
    fn flip(self) -> Self;
}

impl Mask for bool {
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn none(self) -> bool {
        !self
    }
    #[inline(always)]
    fn and(self, o: bool) -> bool {
        self && o
    }
    #[inline(always)]
    fn flip(self) -> bool {
        !self
    }
}

/// Numbers of one or more pairs evaluated together.
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Pairs per value.
    const LANES: usize;
    type Mask: Mask;
    /// The neighbour indices of the lanes.
    type Idx: Copy;
    fn splat(v: f64) -> Self;
    /// The same condition in every lane.
    fn mask(b: bool) -> Self::Mask;
    /// `v[k..k + LANES]`.
    fn load(v: &[f64], k: usize) -> Self;
    /// The indices `j[k..k + LANES]`.
    fn load_idx(j: &[u32], k: usize) -> Self::Idx;
    /// `v[j]` per lane, without bounds checks.
    ///
    /// # Safety
    /// Every lane's index in `j` is below `v.len()`.
    unsafe fn gather(v: &[f64], j: Self::Idx) -> Self;
    fn sqrt(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Lane `k`.
    fn lane(self, k: usize) -> f64;

    /// `self^n` by binary powering (the same products in both lane types; n = 4 is `(x²)²`).
    #[inline(always)]
    fn powi(self, n: u32) -> Self {
        let (mut r, mut b, mut n) = (Self::splat(1.0), self, n);
        let mut first = true;
        while n > 0 {
            if n & 1 == 1 {
                r = if first { b } else { r * b };
                first = false;
            }
            n >>= 1;
            if n > 0 {
                b = b * b;
            }
        }
        r
    }
}

impl Lanes for f64 {
    const LANES: usize = 1;
    type Mask = bool;
    type Idx = usize;
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn mask(b: bool) -> bool {
        b
    }
    #[inline(always)]
    fn load(v: &[f64], k: usize) -> f64 {
        v[k]
    }
    #[inline(always)]
    fn load_idx(j: &[u32], k: usize) -> usize {
        j[k] as usize
    }
    #[inline(always)]
    unsafe fn gather(v: &[f64], j: usize) -> f64 {
        // SAFETY: j < v.len() by the caller's contract.
        unsafe { super::terms::at(v, j) }
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn lane(self, _k: usize) -> f64 {
        self
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::{within_support, F64x4};

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! Four f64 lanes in an AVX2 register. Every function here is only called from code
    //! compiled with `#[target_feature(enable = "avx2")]` after a run-time check that the CPU
    //! has AVX2 ([`super::avx2_available`]), into which they are inlined.
    use super::{Lanes, Mask};
    use crate::engine::neighbours::Run;
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    #[derive(Clone, Copy)]
    pub struct F64x4(__m256d);

    /// Lane mask: all bits set in a true lane.
    #[derive(Clone, Copy)]
    pub struct M64x4(__m256d);

    impl Mask for M64x4 {
        #[inline(always)]
        fn all(self) -> bool {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { _mm256_movemask_pd(self.0) == 0xF }
        }
        #[inline(always)]
        fn none(self) -> bool {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { _mm256_movemask_pd(self.0) == 0 }
        }
        #[inline(always)]
        fn and(self, o: M64x4) -> M64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { M64x4(_mm256_and_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn flip(self) -> M64x4 {
            // SAFETY: AVX2 is enabled wherever this is inlined (see the module docs).
            unsafe {
                M64x4(_mm256_xor_pd(
                    self.0,
                    _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
                ))
            }
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for F64x4 {
                type Output = F64x4;
                #[inline(always)]
                fn $f(self, o: F64x4) -> F64x4 {
                    // SAFETY: AVX is enabled wherever this is inlined.
                    unsafe { F64x4($intr(self.0, o.0)) }
                }
            }
        };
    }
    binop!(Add, add, _mm256_add_pd);
    binop!(Sub, sub, _mm256_sub_pd);
    binop!(Mul, mul, _mm256_mul_pd);
    binop!(Div, div, _mm256_div_pd);

    impl Neg for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn neg(self) -> F64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { F64x4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Lanes for F64x4 {
        const LANES: usize = 4;
        type Mask = M64x4;
        /// Four neighbour indices as `i32` lanes.
        type Idx = __m128i;
        #[inline(always)]
        fn splat(v: f64) -> F64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { F64x4(_mm256_set1_pd(v)) }
        }
        #[inline(always)]
        fn mask(b: bool) -> M64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { M64x4(_mm256_castsi256_pd(_mm256_set1_epi64x(-(b as i64)))) }
        }
        #[inline(always)]
        fn load(v: &[f64], k: usize) -> F64x4 {
            let v = &v[k..k + 4];
            // SAFETY: four values in bounds (checked above); AVX is enabled wherever this is
            // inlined.
            unsafe { F64x4(_mm256_loadu_pd(v.as_ptr())) }
        }
        #[inline(always)]
        fn load_idx(j: &[u32], k: usize) -> __m128i {
            let j = &j[k..k + 4];
            // SAFETY: four values in bounds (checked above).
            unsafe { _mm_loadu_si128(j.as_ptr() as *const __m128i) }
        }
        #[inline(always)]
        unsafe fn gather(v: &[f64], j: __m128i) -> F64x4 {
            // SAFETY: every lane's index is below v.len() (the caller's contract), and AVX2
            // is enabled wherever this is inlined.
            unsafe { F64x4(_mm256_i32gather_pd::<8>(v.as_ptr(), j)) }
        }
        #[inline(always)]
        fn sqrt(self) -> F64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { F64x4(_mm256_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: F64x4) -> M64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { M64x4(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn eq(self, o: F64x4) -> M64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { M64x4(_mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn select(m: M64x4, a: F64x4, b: F64x4) -> F64x4 {
            // SAFETY: AVX is enabled wherever this is inlined (see the module docs).
            unsafe { F64x4(_mm256_blendv_pd(b.0, a.0, m.0)) }
        }
        #[inline(always)]
        fn lane(self, k: usize) -> f64 {
            // SAFETY: __m256d and [f64; 4] have the same size and every bit pattern is a
            // valid f64.
            let a: [f64; 4] = unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) };
            a[k]
        }
    }

    /// For each 4-bit lane mask, the `vpermd` indices that move its set lanes (64-bit, as
    /// pairs of 32-bit halves) to the front, in order.
    const COMPRESS64: [[i32; 8]; 16] = compress_table(true);
    /// The same for 32-bit lanes (the neighbour indices).
    const COMPRESS32: [[i32; 8]; 16] = compress_table(false);

    const fn compress_table(wide: bool) -> [[i32; 8]; 16] {
        let mut t = [[0i32; 8]; 16];
        let mut m = 0;
        while m < 16 {
            let mut out = 0;
            let mut l = 0;
            while l < 4 {
                if m & (1 << l) != 0 {
                    if wide {
                        t[m][2 * out] = 2 * l;
                        t[m][2 * out + 1] = 2 * l + 1;
                    } else {
                        t[m][out] = l;
                    }
                    out += 1;
                }
                l += 1;
            }
            m += 1;
        }
        t
    }

    /// The distance test of the pair loop on four candidates at a time: appends the
    /// candidates of `run` from `k` on that lie within the support `r² < (h_i + h_j)²`
    /// (j ≠ i) to the buffer columns `bj, bdx, bdy` from `nb` on, in order, with the
    /// separation `x_i − x_j` (minimum image if `period` is given), exactly as the scalar test
    /// computes them. Stops before a group of four that might not fit
    /// (`nb + 4 > bj.len()`); returns the candidates consumed and the new `nb`.
    ///
    /// # Safety
    /// The CPU has AVX2.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub unsafe fn within_support(
        run: Run,
        mut k: usize,
        i: u32,
        (xi, yi, hi): (f64, f64, f64),
        period: Option<f64>,
        (bj, bdx, bdy): (&mut [u32], &mut [f64], &mut [f64]),
        mut nb: usize,
    ) -> (usize, usize) {
        let cap = bj.len().min(bdx.len()).min(bdy.len());
        let len = run
            .j
            .len()
            .min(run.x.len())
            .min(run.y.len())
            .min(run.h.len());
        let (vxi, vyi, vhi) = (_mm256_set1_pd(xi), _mm256_set1_pd(yi), _mm256_set1_pd(hi));
        let vi = _mm_set1_epi32(i as i32);
        let k0 = k;
        while k < len && nb + 4 <= cap {
            let left = len - k;
            let (idx, xj, yj, hj) = if left >= 4 {
                // SAFETY: lanes k..k + 4 are below len, the length of all four columns.
                unsafe {
                    (
                        _mm_loadu_si128(run.j.as_ptr().add(k) as *const __m128i),
                        _mm256_loadu_pd(run.x.as_ptr().add(k)),
                        _mm256_loadu_pd(run.y.as_ptr().add(k)),
                        _mm256_loadu_pd(run.h.as_ptr().add(k)),
                    )
                }
            } else {
                // The tail: lanes past the run's end read nothing and hold index i, which
                // the test excludes.
                let valid =
                    _mm_cmpgt_epi32(_mm_set1_epi32(left as i32), _mm_setr_epi32(0, 1, 2, 3));
                let wide = _mm256_cvtepi32_epi64(valid);
                // SAFETY: k < len; the masked loads touch only the lanes below len.
                unsafe {
                    let j = _mm_maskload_epi32(run.j.as_ptr().add(k) as *const i32, valid);
                    (
                        _mm_blendv_epi8(vi, j, valid),
                        _mm256_maskload_pd(run.x.as_ptr().add(k), wide),
                        _mm256_maskload_pd(run.y.as_ptr().add(k), wide),
                        _mm256_maskload_pd(run.h.as_ptr().add(k), wide),
                    )
                }
            };
            let mut dx = _mm256_sub_pd(vxi, xj);
            if let Some(p) = period {
                // d − L·k, k = trunc(d/L + copysign(½, d/L)): the scalar `CellGrid::dx`.
                let vp = _mm256_set1_pd(p);
                let v = _mm256_div_pd(dx, vp);
                let half =
                    _mm256_or_pd(_mm256_and_pd(v, _mm256_set1_pd(-0.0)), _mm256_set1_pd(0.5));
                let kk = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(
                    _mm256_add_pd(v, half),
                );
                dx = _mm256_sub_pd(dx, _mm256_mul_pd(vp, kk));
            }
            let dy = _mm256_sub_pd(vyi, yj);
            let r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            let rs = _mm256_add_pd(vhi, hj);
            let inside = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, _mm256_mul_pd(rs, rs)));
            let me = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(idx, vi)));
            let m = (inside & !me) as usize;
            // SAFETY: each table row is eight i32, one 256-bit load; m < 16.
            let (p64, p32) = unsafe {
                (
                    _mm256_loadu_si256(COMPRESS64[m].as_ptr() as *const __m256i),
                    _mm256_loadu_si256(COMPRESS32[m].as_ptr() as *const __m256i),
                )
            };
            macro_rules! pack {
                ($v:expr) => {
                    _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps($v), p64))
                };
            }
            let j = _mm256_permutevar8x32_epi32(_mm256_castsi128_si256(idx), p32);
            // SAFETY: nb + 4 <= cap, the length of all three buffer columns (loop condition).
            unsafe {
                _mm256_storeu_pd(bdx.as_mut_ptr().add(nb), pack!(dx));
                _mm256_storeu_pd(bdy.as_mut_ptr().add(nb), pack!(dy));
                _mm_storeu_si128(
                    bj.as_mut_ptr().add(nb) as *mut __m128i,
                    _mm256_castsi256_si128(j),
                );
            }
            nb += m.count_ones() as usize;
            k += 4;
        }
        (k.min(len) - k0, nb)
    }
}

/// Whether the CPU runs the AVX2 lanes.
#[inline]
pub fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_is_binary_powering() {
        let x = 0.7312_f64;
        assert_eq!(Lanes::powi(x, 1), x);
        assert_eq!(Lanes::powi(x, 4), (x * x) * (x * x));
        for n in 1..=12u32 {
            let want = x.powi(n as i32);
            let got = Lanes::powi(x, n);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want,
                "n = {n}: {got} vs {want}"
            );
        }
    }

    /// The vector distance test keeps exactly the candidates the scalar test keeps, in order,
    /// with the same separations (open and periodic, runs of every tail length).
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn vector_distance_test_matches_the_scalar_one() {
        use crate::engine::neighbours::Run;
        if !avx2_available() {
            return;
        }
        let m = 23;
        let x: Vec<f64> = (0..m).map(|k| ((k * 7919) % 101) as f64 * 0.01).collect();
        let y: Vec<f64> = (0..m).map(|k| ((k * 104729) % 97) as f64 * 0.01).collect();
        let h: Vec<f64> = (0..m).map(|k| 0.1 + 0.05 * (k % 3) as f64).collect();
        let j: Vec<u32> = (0..m as u32).collect();
        let i = 5usize;
        let (mut kept, mut dropped) = (0, 0);
        for period in [None, Some(0.6)] {
            for len in 0..=m {
                let run = Run {
                    j: &j[..len],
                    x: &x[..len],
                    y: &y[..len],
                    h: &h[..len],
                };
                let (mut bj, mut bdx, mut bdy) = ([0u32; 64], [0.0; 64], [0.0; 64]);
                // SAFETY: AVX2 is available (checked above).
                let (used, nb) = unsafe {
                    within_support(
                        run,
                        0,
                        i as u32,
                        (x[i], y[i], h[i]),
                        period,
                        (&mut bj, &mut bdx, &mut bdy),
                        0,
                    )
                };
                assert_eq!(used, len);
                let mut want = Vec::new();
                for k in 0..len {
                    let mut dx = x[i] - x[k];
                    if let Some(p) = period {
                        let v = dx / p;
                        dx -= p * ((v + 0.5f64.copysign(v)) as i64 as f64);
                    }
                    let dy = y[i] - y[k];
                    let rs = h[i] + h[k];
                    if dx * dx + dy * dy < rs * rs && k != i {
                        want.push((k as u32, dx, dy));
                    } else {
                        dropped += 1;
                    }
                }
                let got: Vec<(u32, f64, f64)> = (0..nb).map(|k| (bj[k], bdx[k], bdy[k])).collect();
                assert_eq!(got, want, "run of {len}, period {period:?}");
                kept += want.len();
            }
        }
        assert!(kept > 20 && dropped > 20, "kept {kept}, dropped {dropped}");
    }
}
