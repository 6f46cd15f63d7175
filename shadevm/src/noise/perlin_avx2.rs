//! Perlin's float noise of eight points at once with AVX2 (`lanes::lane_kernel!` on
//! eight-lane vectors), for CPUs that have it; `perlin_lanes` picks it at run time.

/// The lane operations of `lanes::lane_kernel!` on AVX2's eight-lane vectors.
mod ops {
    use std::arch::x86_64::*;
    pub(super) use std::arch::x86_64::{__m256 as F, __m256i as I};

    crate::noise::lanes::lane_ops!("avx2", F, I, {
        fset = _mm256_set1_ps, iset = _mm256_set1_epi32,
        fadd = _mm256_add_ps, fsub = _mm256_sub_ps, fmul = _mm256_mul_ps,
        fand = _mm256_and_ps, fandnot = _mm256_andnot_ps, f_or = _mm256_or_ps,
        iadd = _mm256_add_epi32, isub = _mm256_sub_epi32, ixor = _mm256_xor_si256,
        iand = _mm256_and_si256, iandnot = _mm256_andnot_si256, i_or = _mm256_or_si256,
        ieq = _mm256_cmpeq_epi32, icvt = _mm256_cvtepi32_ps, fcvtt = _mm256_cvttps_epi32,
        ibits = _mm256_castps_si256, fbits = _mm256_castsi256_ps,
        shl = _mm256_slli_epi32, shr = _mm256_srli_epi32,
    });

    /// `a < b` in each lane, a mask.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) fn ilt(a: I, b: I) -> I {
        _mm256_cmpgt_epi32(b, a)
    }

    /// `a < b`, `a > b`, `a >= b` in each lane (ordered: false for NaN, as SSE's), masks.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) fn flt(a: F, b: F) -> F {
        _mm256_cmp_ps::<_CMP_LT_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) fn fgt(a: F, b: F) -> F {
        _mm256_cmp_ps::<_CMP_GT_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) fn fge(a: F, b: F) -> F {
        _mm256_cmp_ps::<_CMP_GE_OQ>(a, b)
    }
}

use ops::{F, I};
crate::noise::lanes::lane_kernel!("avx2");
