//! The x86-64 lanes. The types are private to the crate, and the crate makes their values only
//! inside the functions `super::super::dispatch` calls after detecting the instructions (the kernels
//! are generic and inlined there), which is what makes each `unsafe` block below sound: every
//! intrinsic's one requirement is its instruction set, and the loads, stores and gathers stay inside
//! the slices they are given (lengths checked, gather indices clamped). Each block says which.

use super::I32s;
use std::arch::x86_64::*;

/// 8 lanes in a 256-bit register; masks are lanes of all ones or all zeros.
#[derive(Clone, Copy)]
pub struct Avx2(__m256i);

impl I32s for Avx2 {
    const N: usize = 8;
    type Walk = Self;
    type M = __m256i;
    #[inline(always)]
    fn splat(v: i32) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_set1_epi32(v) })
    }
    #[inline(always)]
    fn load(s: &[i32]) -> Self {
        let s = &s[..8];
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path), and the
        // unaligned load reads the 8 lanes of the slice cut to 8 above.
        Avx2(unsafe { _mm256_loadu_si256(s.as_ptr() as *const __m256i) })
    }
    #[inline(always)]
    fn store(self, s: &mut [i32]) {
        let s = &mut s[..8];
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path), and the
        // unaligned store writes the 8 lanes of the slice cut to 8 above.
        unsafe { _mm256_storeu_si256(s.as_mut_ptr() as *mut __m256i, self.0) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_add_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_sub_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_mullo_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn shl(self, k: u32) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_sllv_epi32(self.0, _mm256_set1_epi32(k as i32)) })
    }
    #[inline(always)]
    fn shr(self, k: u32) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_srav_epi32(self.0, _mm256_set1_epi32(k as i32)) })
    }
    #[inline(always)]
    fn shr_logical(self, by: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_srlv_epi32(self.0, by.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_min_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_max_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_abs_epi32(self.0) })
    }
    #[inline(always)]
    fn and_bits(a: Self, b: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_and_si256(a.0, b.0) })
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __m256i {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_cmpgt_epi32(self.0, o.0) }
    }
    #[inline(always)]
    fn eq(self, o: Self) -> __m256i {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_cmpeq_epi32(self.0, o.0) }
    }
    #[inline(always)]
    fn select(m: __m256i, a: Self, b: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        Avx2(unsafe { _mm256_blendv_epi8(b.0, a.0, m) })
    }
    #[inline(always)]
    fn and(a: __m256i, b: __m256i) -> __m256i {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_and_si256(a, b) }
    }
    #[inline(always)]
    fn or(a: __m256i, b: __m256i) -> __m256i {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_or_si256(a, b) }
    }
    #[inline(always)]
    fn and_not(a: __m256i, b: __m256i) -> __m256i {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_andnot_si256(b, a) }
    }
    #[inline(always)]
    fn any(m: __m256i) -> bool {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe { _mm256_movemask_epi8(m) != 0 }
    }
    #[inline(always)]
    fn gather(table: &[i32], idx: Self) -> Self {
        assert!(!table.is_empty() && table.len() <= i32::MAX as usize);
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path), and every
        // index is clamped into the non-empty table above.
        unsafe {
            // as unsigned, a negative index is above the last too
            let i = _mm256_min_epu32(idx.0, _mm256_set1_epi32(table.len() as i32 - 1));
            Avx2(_mm256_i32gather_epi32::<4>(table.as_ptr(), i))
        }
    }
    #[inline(always)]
    fn div_f64(n: Self, d: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe {
            let lo = _mm256_div_pd(
                _mm256_cvtepi32_pd(_mm256_castsi256_si128(n.0)),
                _mm256_cvtepi32_pd(_mm256_castsi256_si128(d.0)),
            );
            let hi = _mm256_div_pd(
                _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(n.0)),
                _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(d.0)),
            );
            Avx2(_mm256_set_m128i(_mm256_cvttpd_epi32(hi), _mm256_cvttpd_epi32(lo)))
        }
    }
    #[inline(always)]
    fn sqrt_f64(v: Self) -> Self {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe {
            let lo = _mm256_sqrt_pd(_mm256_cvtepi32_pd(_mm256_castsi256_si128(v.0)));
            let hi = _mm256_sqrt_pd(_mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(v.0)));
            Avx2(_mm256_set_m128i(_mm256_cvttpd_epi32(hi), _mm256_cvttpd_epi32(lo)))
        }
    }
    #[inline(always)]
    fn sum(self) -> i32 {
        // SAFETY: AVX2 is present (values of this type exist only on `dispatch`'s AVX2 path).
        unsafe {
            let q = _mm_add_epi32(_mm256_castsi256_si128(self.0), _mm256_extracti128_si256::<1>(self.0));
            let q = _mm_add_epi32(q, _mm_shuffle_epi32::<0b01_00_11_10>(q));
            _mm_cvtsi128_si32(_mm_add_epi32(q, _mm_shuffle_epi32::<0b10_11_00_01>(q)))
        }
    }
}

/// 16 lanes in a 512-bit register; masks are 16-bit lane masks.
#[derive(Clone, Copy)]
pub struct Avx512(__m512i);

impl I32s for Avx512 {
    const N: usize = 16;
    // one 16-lane walk waits on each gather (10 % of the samples on the instruction after it);
    // two side by side overlap them (about 1.1× the whole step, docs/PERFORMANCE.md)
    type Walk = super::Pair<Avx512>;
    type M = __mmask16;
    #[inline(always)]
    fn splat(v: i32) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_set1_epi32(v) })
    }
    #[inline(always)]
    fn load(s: &[i32]) -> Self {
        let s = &s[..16];
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path), and the
        // unaligned load reads the 16 lanes of the slice cut to 16 above.
        Avx512(unsafe { _mm512_loadu_si512(s.as_ptr() as *const __m512i) })
    }
    #[inline(always)]
    fn store(self, s: &mut [i32]) {
        let s = &mut s[..16];
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path), and the
        // unaligned store writes the 16 lanes of the slice cut to 16 above.
        unsafe { _mm512_storeu_si512(s.as_mut_ptr() as *mut __m512i, self.0) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_add_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_sub_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_mullo_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn shl(self, k: u32) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_sllv_epi32(self.0, _mm512_set1_epi32(k as i32)) })
    }
    #[inline(always)]
    fn shr(self, k: u32) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_srav_epi32(self.0, _mm512_set1_epi32(k as i32)) })
    }
    #[inline(always)]
    fn shr_logical(self, by: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_srlv_epi32(self.0, by.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_min_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_max_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_abs_epi32(self.0) })
    }
    #[inline(always)]
    fn and_bits(a: Self, b: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_and_si512(a.0, b.0) })
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __mmask16 {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        unsafe { _mm512_cmpgt_epi32_mask(self.0, o.0) }
    }
    #[inline(always)]
    fn eq(self, o: Self) -> __mmask16 {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        unsafe { _mm512_cmpeq_epi32_mask(self.0, o.0) }
    }
    #[inline(always)]
    fn select(m: __mmask16, a: Self, b: Self) -> Self {
        // the blend takes its second operand where the mask is set
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        Avx512(unsafe { _mm512_mask_blend_epi32(m, b.0, a.0) })
    }
    #[inline(always)]
    fn and(a: __mmask16, b: __mmask16) -> __mmask16 {
        a & b
    }
    #[inline(always)]
    fn or(a: __mmask16, b: __mmask16) -> __mmask16 {
        a | b
    }
    #[inline(always)]
    fn and_not(a: __mmask16, b: __mmask16) -> __mmask16 {
        a & !b
    }
    #[inline(always)]
    fn any(m: __mmask16) -> bool {
        m != 0
    }
    #[inline(always)]
    fn gather(table: &[i32], idx: Self) -> Self {
        assert!(!table.is_empty() && table.len() <= i32::MAX as usize);
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path), and every
        // index is clamped into the non-empty table above.
        unsafe {
            let i = _mm512_min_epu32(idx.0, _mm512_set1_epi32(table.len() as i32 - 1));
            Avx512(_mm512_i32gather_epi32::<4>(i, table.as_ptr()))
        }
    }
    #[inline(always)]
    fn div_f64(n: Self, d: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        unsafe {
            let half = |v: __m512i, hi: bool| {
                _mm512_cvtepi32_pd(if hi { _mm512_extracti64x4_epi64::<1>(v) } else { _mm512_castsi512_si256(v) })
            };
            let lo = _mm512_cvttpd_epi32(_mm512_div_pd(half(n.0, false), half(d.0, false)));
            let hi = _mm512_cvttpd_epi32(_mm512_div_pd(half(n.0, true), half(d.0, true)));
            Avx512(_mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi))
        }
    }
    #[inline(always)]
    fn sqrt_f64(v: Self) -> Self {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        unsafe {
            let lo = _mm512_cvttpd_epi32(_mm512_sqrt_pd(_mm512_cvtepi32_pd(_mm512_castsi512_si256(v.0))));
            let hi = _mm512_cvttpd_epi32(_mm512_sqrt_pd(_mm512_cvtepi32_pd(_mm512_extracti64x4_epi64::<1>(v.0))));
            Avx512(_mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi))
        }
    }
    #[inline(always)]
    fn sum(self) -> i32 {
        // SAFETY: AVX-512 is present (values of this type exist only on `dispatch`'s AVX-512 path).
        unsafe { _mm512_reduce_add_epi32(self.0) }
    }
}
