//! Perlin's 3D kernel on plain floats with SSE2, which every x86-64 target has: the eight
//! corner hashes as two vectors of four lanes (corners `x + 2y` at the cell's lower and
//! upper z), the gradients and the blend along z on those lanes, then along x and y.
//!
//! Each lane runs the scalar kernel's operations in its order (integer lookup3 steps; float
//! multiplies, adds and sign flips, which SSE rounds as the scalar instructions do), so the
//! bits are the scalar kernel's; `tests` compares the two.

use super::periodic::Lattice;
use super::perlin::SCALE3;
use std::arch::x86_64::{
    _mm_add_epi32, _mm_castps_si128, _mm_cvtsi32_si128, _mm_cvtsi128_si32, _mm_cvtss_f32,
    _mm_set1_epi32, _mm_set1_ps, _mm_setr_epi32, _mm_setr_ps, _mm_shuffle_epi32, _mm_shuffle_ps,
    _mm_srl_epi32, _mm_sub_ps, _mm_unpacklo_ps,
};

/// The lane operations of `lanes::lane_kernel!` on SSE2's four-lane vectors.
mod ops {
    use std::arch::x86_64::*;
    pub(super) use std::arch::x86_64::{__m128 as F, __m128i as I};

    crate::noise::lanes::lane_ops!("sse2", F, I, {
        fset = _mm_set1_ps, iset = _mm_set1_epi32,
        fadd = _mm_add_ps, fsub = _mm_sub_ps, fmul = _mm_mul_ps,
        fand = _mm_and_ps, fandnot = _mm_andnot_ps, f_or = _mm_or_ps,
        iadd = _mm_add_epi32, isub = _mm_sub_epi32, ixor = _mm_xor_si128,
        iand = _mm_and_si128, iandnot = _mm_andnot_si128, i_or = _mm_or_si128,
        ieq = _mm_cmpeq_epi32, icvt = _mm_cvtepi32_ps, fcvtt = _mm_cvttps_epi32,
        ibits = _mm_castps_si128, fbits = _mm_castsi128_ps,
        shl = _mm_slli_epi32, shr = _mm_srli_epi32,
    });

    /// `a < b` in each lane, a mask.
    #[inline]
    #[target_feature(enable = "sse2")]
    pub(super) fn ilt(a: I, b: I) -> I {
        _mm_cmplt_epi32(a, b)
    }

    /// `a < b`, `a > b`, `a >= b` in each lane (false for NaN), masks.
    #[inline]
    #[target_feature(enable = "sse2")]
    pub(super) fn flt(a: F, b: F) -> F {
        _mm_cmplt_ps(a, b)
    }
    #[inline]
    #[target_feature(enable = "sse2")]
    pub(super) fn fgt(a: F, b: F) -> F {
        _mm_cmpgt_ps(a, b)
    }
    #[inline]
    #[target_feature(enable = "sse2")]
    pub(super) fn fge(a: F, b: F) -> F {
        _mm_cmpge_ps(a, b)
    }
}

use ops::{F, I};
crate::noise::lanes::lane_kernel!("sse2");

/// `perlin::perlin3` of plain floats at (`x`, `y`, `z`): the first `N` components. The
/// coordinates come in registers and the whole kernel is here, so nothing goes through
/// memory between the caller's stores and this code's loads (a store-forwarding stall).
#[target_feature(enable = "sse2")]
pub(super) fn perlin3<const N: usize>(x: f32, y: f32, z: f32, lat: &Lattice) -> [f32; N] {
    // Lanes x, y, z: the split and the fade curves of the three axes at once.
    let (cell, frac) = floorfrac(_mm_setr_ps(x, y, z, 0.0));
    let fades = fade(frac);
    // The offsets from the far corners.
    let far = _mm_sub_ps(frac, _mm_set1_ps(1.0));
    let cell = [
        _mm_cvtsi128_si32(cell),
        _mm_cvtsi128_si32(_mm_shuffle_epi32::<0b01_01_01_01>(cell)),
        _mm_cvtsi128_si32(_mm_shuffle_epi32::<0b10_10_10_10>(cell)),
    ];
    let edges = lat.edges(cell);
    let [[x0, x1], [y0, y1], [z0, z1]] = edges.map(|e| e.map(|w| w as i32));
    // Lane k is corner k (low z) or k + 4 (high z): x steps with bit 0, y with bit 1.
    let s = _mm_set1_epi32(super::hash::seed(3) as i32);
    let a = _mm_add_epi32(_mm_setr_epi32(x0, x1, x0, x1), s);
    let b = _mm_add_epi32(_mm_setr_epi32(y0, y0, y1, y1), s);
    let lo = bjfinal(a, b, _mm_add_epi32(_mm_set1_epi32(z0), s));
    let hi = bjfinal(a, b, _mm_add_epi32(_mm_set1_epi32(z1), s));
    // fx gx fy gy, then the offsets of each corner's lane.
    let xy = _mm_unpacklo_ps(frac, far);
    let rx = _mm_castps_si128(_mm_shuffle_ps::<0b01_00_01_00>(xy, xy));
    let ry = _mm_castps_si128(_mm_shuffle_ps::<0b11_11_10_10>(xy, xy));
    let (rz0, rz1) = (
        _mm_castps_si128(_mm_shuffle_ps::<0b10_10_10_10>(frac, frac)),
        _mm_castps_si128(_mm_shuffle_ps::<0b10_10_10_10>(far, far)),
    );
    let (u, w) = (
        _mm_shuffle_ps::<0b00_00_00_00>(fades, fades),
        _mm_shuffle_ps::<0b10_10_10_10>(fades, fades),
    );
    let v = _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(fades, fades));
    let mut out = [0.0; N];
    for (c, o) in out.iter_mut().enumerate() {
        // Byte c of each hash picks component c's gradient.
        let shift = _mm_cvtsi32_si128(8 * c as i32);
        let g0 = grad3(_mm_srl_epi32(lo, shift), rx, ry, rz0);
        let g1 = grad3(_mm_srl_epi32(hi, shift), rx, ry, rz1);
        // Along z: lanes (0,4) (1,5) (2,6) (3,7).
        let xy = lerp(g0, g1, w);
        // Along x: (xy0, xy1) and (xy2, xy3).
        let even = _mm_shuffle_ps::<0b00_00_10_00>(xy, xy);
        let odd = _mm_shuffle_ps::<0b00_00_11_01>(xy, xy);
        let xx = lerp(even, odd, u);
        let (xx0, xx1) = (
            _mm_cvtss_f32(xx),
            _mm_cvtss_f32(_mm_shuffle_ps::<0b00_00_00_01>(xx, xx)),
        );
        *o = super::dual::lerp(xx0, xx1, v) * SCALE3;
    }
    out
}
