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
    __m128, __m128i, _mm_add_epi32, _mm_add_ps, _mm_and_ps, _mm_and_si128, _mm_andnot_ps,
    _mm_andnot_si128, _mm_castps_si128, _mm_castsi128_ps, _mm_cmpeq_epi32, _mm_cmpge_ps,
    _mm_cmpgt_ps, _mm_cmplt_epi32, _mm_cmplt_ps, _mm_cvtepi32_ps, _mm_cvtsi32_si128,
    _mm_cvtsi128_si32, _mm_cvtss_f32, _mm_cvttps_epi32, _mm_mul_ps, _mm_or_ps, _mm_or_si128,
    _mm_set1_epi32, _mm_set1_ps, _mm_setr_epi32, _mm_setr_ps, _mm_shuffle_epi32, _mm_shuffle_ps,
    _mm_slli_epi32, _mm_srl_epi32, _mm_srli_epi32, _mm_sub_epi32, _mm_sub_ps, _mm_unpacklo_ps,
    _mm_xor_si128,
};

/// `x.rotate_left(K)` in each lane (`R` = 32 − `K`).
#[inline]
#[target_feature(enable = "sse2")]
fn rotl<const K: i32, const R: i32>(x: __m128i) -> __m128i {
    _mm_or_si128(_mm_slli_epi32::<K>(x), _mm_srli_epi32::<R>(x))
}

/// `hash::bjfinal` in each lane.
#[inline]
#[target_feature(enable = "sse2")]
fn bjfinal(mut a: __m128i, mut b: __m128i, mut c: __m128i) -> __m128i {
    c = _mm_xor_si128(c, b);
    c = _mm_sub_epi32(c, rotl::<14, 18>(b));
    a = _mm_xor_si128(a, c);
    a = _mm_sub_epi32(a, rotl::<11, 21>(c));
    b = _mm_xor_si128(b, a);
    b = _mm_sub_epi32(b, rotl::<25, 7>(a));
    c = _mm_xor_si128(c, b);
    c = _mm_sub_epi32(c, rotl::<16, 16>(b));
    a = _mm_xor_si128(a, c);
    a = _mm_sub_epi32(a, rotl::<4, 28>(c));
    b = _mm_xor_si128(b, a);
    b = _mm_sub_epi32(b, rotl::<14, 18>(a));
    c = _mm_xor_si128(c, b);
    _mm_sub_epi32(c, rotl::<24, 8>(b))
}

/// `mask ? a : b`, lane by lane.
#[inline]
#[target_feature(enable = "sse2")]
fn select(mask: __m128i, a: __m128i, b: __m128i) -> __m128i {
    _mm_or_si128(_mm_and_si128(mask, a), _mm_andnot_si128(mask, b))
}

/// `perlin::grad3` of the low four bits of each lane of `h`, offsets `x`, `y`, `z`.
#[inline]
#[target_feature(enable = "sse2")]
fn grad3(h: __m128i, x: __m128i, y: __m128i, z: __m128i) -> __m128 {
    let h = _mm_and_si128(h, _mm_set1_epi32(15));
    let u = select(_mm_cmplt_epi32(h, _mm_set1_epi32(8)), x, y);
    let x_not_z = _mm_or_si128(
        _mm_cmpeq_epi32(h, _mm_set1_epi32(12)),
        _mm_cmpeq_epi32(h, _mm_set1_epi32(14)),
    );
    let v = select(
        _mm_cmplt_epi32(h, _mm_set1_epi32(4)),
        y,
        select(x_not_z, x, z),
    );
    // Bit 0 negates u, bit 1 negates v: a sign flip, as `-v` is.
    let u = _mm_xor_si128(u, _mm_slli_epi32::<31>(h));
    let v = _mm_xor_si128(v, _mm_slli_epi32::<31>(_mm_srli_epi32::<1>(h)));
    _mm_add_ps(_mm_castsi128_ps(u), _mm_castsi128_ps(v))
}

/// `dual::lerp` in each lane: `a·(1 − t) + b·t`.
#[inline]
#[target_feature(enable = "sse2")]
fn lerp(a: __m128, b: __m128, t: __m128) -> __m128 {
    _mm_add_ps(
        _mm_mul_ps(a, _mm_sub_ps(_mm_set1_ps(1.0), t)),
        _mm_mul_ps(b, t),
    )
}

/// `hash::floorfrac` of each lane: the cells and the offsets in them.
#[inline]
#[target_feature(enable = "sse2")]
fn floorfrac(x: __m128) -> (__m128i, __m128) {
    let sign = _mm_set1_ps(-0.0);
    // `hash::floor`: truncate, step down where that rounded up, keep the argument's sign;
    // magnitudes of 2^23 and more (integers already) and NaN stay as they are.
    let small = _mm_cmplt_ps(_mm_andnot_ps(sign, x), _mm_set1_ps(8_388_608.0));
    let t = _mm_cvtepi32_ps(_mm_cvttps_epi32(x));
    let t = _mm_sub_ps(t, _mm_and_ps(_mm_cmpgt_ps(t, x), _mm_set1_ps(1.0)));
    let t = _mm_or_ps(_mm_andnot_ps(sign, t), _mm_and_ps(sign, x));
    let f = _mm_or_ps(_mm_and_ps(small, t), _mm_andnot_ps(small, x));
    // Outside the i32 range (and NaN) the cell is i32::MIN, which is what the conversion
    // gives there, and the offset 0.
    let in_range = _mm_and_ps(
        _mm_cmpge_ps(f, _mm_set1_ps(-2_147_483_648.0)),
        _mm_cmplt_ps(f, _mm_set1_ps(2_147_483_648.0)),
    );
    (_mm_cvttps_epi32(f), _mm_and_ps(in_range, _mm_sub_ps(x, f)))
}

/// `perlin::fade` in each lane, in its operation order.
#[inline]
#[target_feature(enable = "sse2")]
fn fade(t: __m128) -> __m128 {
    let t3 = _mm_mul_ps(_mm_mul_ps(t, t), t);
    let six = _mm_mul_ps(t, _mm_set1_ps(6.0));
    let inner = _mm_add_ps(
        _mm_mul_ps(t, _mm_sub_ps(six, _mm_set1_ps(15.0))),
        _mm_set1_ps(10.0),
    );
    _mm_mul_ps(t3, inner)
}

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

/// `perlin::perlin3`'s float noise of four points at once, one per lane (`x`, `y`, `z`
/// hold the four points' coordinates): the same steps as [`perlin3`], across points
/// instead of across one point's corners.
#[target_feature(enable = "sse2")]
pub(super) fn snoise3_points(x: __m128, y: __m128, z: __m128) -> __m128 {
    let (xi, fx) = floorfrac(x);
    let (yi, fy) = floorfrac(y);
    let (zi, fz) = floorfrac(z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    let one = _mm_set1_ps(1.0);
    let (gx, gy, gz) = (
        _mm_sub_ps(fx, one),
        _mm_sub_ps(fy, one),
        _mm_sub_ps(fz, one),
    );
    // Each axis' two lattice words, lookup3's seed added (corner k steps axis d when bit d
    // of k is set).
    let s = _mm_set1_epi32(super::hash::seed(3) as i32);
    let next = _mm_set1_epi32(1);
    let words = |c: __m128i| {
        (
            _mm_add_epi32(c, s),
            _mm_add_epi32(_mm_add_epi32(c, next), s),
        )
    };
    let ((x0, x1), (y0, y1), (z0, z1)) = (words(xi), words(yi), words(zi));
    let bits = _mm_castps_si128;
    let g = |a, b, c, rx, ry, rz| grad3(bjfinal(a, b, c), bits(rx), bits(ry), bits(rz));
    // Along z, then x, then y.
    let xy0 = lerp(g(x0, y0, z0, fx, fy, fz), g(x0, y0, z1, fx, fy, gz), w);
    let xy1 = lerp(g(x1, y0, z0, gx, fy, fz), g(x1, y0, z1, gx, fy, gz), w);
    let xy2 = lerp(g(x0, y1, z0, fx, gy, fz), g(x0, y1, z1, fx, gy, gz), w);
    let xy3 = lerp(g(x1, y1, z0, gx, gy, fz), g(x1, y1, z1, gx, gy, gz), w);
    let r = lerp(lerp(xy0, xy1, u), lerp(xy2, xy3, u), v);
    _mm_mul_ps(r, _mm_set1_ps(SCALE3))
}
