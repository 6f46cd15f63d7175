//! OSL's gradient ("Perlin") noise, signed, on 1–4 dimensions.
//!
//! Gradients are Perlin's improved-noise edge vectors picked by the low bits of the corner
//! hash, blended with the quintic fade curve and scaled so the range is about [-1, 1].
//! Vector noise uses bytes 0, 1 and 2 of the same corner hashes for its three components, so
//! its x component equals the float noise.
//!
//! The blend order is the one OSL's SIMD code path uses, since that is the path its CPU
//! builds run: z before x and y in 3D; in 4D z, x, y and then w for values, but w, z, x, y
//! when derivatives are carried. Other orders round differently in the last bit.

use super::dual::{Scalar, lerp};
use super::hash::floorfrac;
use super::periodic::Lattice;

// OSL's empirical range scales, per dimension.
const SCALE1: f32 = 0.2500;
const SCALE2: f32 = 0.6616;
pub(super) const SCALE3: f32 = 0.9820;
const SCALE4: f32 = 0.8344;

/// Perlin's quintic `6t^5 - 15t^4 + 10t^3`, in OSL's operation order and with its
/// constants as `T(c)`.
#[inline]
pub(super) fn fade<T: Scalar>(t: T) -> T {
    t * t * t * (t * (t * T::constant(6.0) - T::constant(15.0)) + T::constant(10.0))
}

#[inline]
fn negate_if<T: Scalar>(v: T, cond: bool) -> T {
    if cond { -v } else { v }
}

/// 1D: a slope of ±1…±8.
#[inline]
fn grad1<T: Scalar>(hash: u32, x: T) -> T {
    let h = hash & 15;
    let g = 1.0 + (h & 7) as f32;
    x * if h & 8 != 0 { -g } else { g }
}

/// 2D: the eight directions (±1, ±2) and (±2, ±1).
#[inline]
fn grad2<T: Scalar>(hash: u32, x: T, y: T) -> T {
    let h = hash & 7;
    let (u, v) = if h < 4 { (x, y) } else { (y, x) };
    negate_if(u, h & 1 != 0) + negate_if(v * 2.0, h & 2 != 0)
}

/// 3D: the twelve cube-edge directions (four repeated to make sixteen).
#[inline]
fn grad3<T: Scalar>(hash: u32, x: T, y: T, z: T) -> T {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    negate_if(u, h & 1 != 0) + negate_if(v, h & 2 != 0)
}

/// 4D: the thirty-two hypercube-edge directions.
#[inline]
fn grad4<T: Scalar>(hash: u32, x: T, y: T, z: T, w: T) -> T {
    let h = hash & 31;
    let u = if h < 24 { x } else { y };
    let v = if h < 16 { y } else { z };
    let s = if h < 8 { z } else { w };
    negate_if(u, h & 1 != 0) + negate_if(v, h & 2 != 0) + negate_if(s, h & 4 != 0)
}

/// Byte `c` of a corner hash: the gradient choice for output component `c`.
#[inline]
fn byte(h: u32, c: usize) -> u32 {
    (h >> (8 * c)) & 0xFF
}

/// The cell of one coordinate and the offset inside it, derivatives kept.
#[inline]
fn split<T: Scalar>(x: T) -> (i32, T) {
    let (i, f) = floorfrac(x.value());
    (i, x.with_value(f))
}

/// The `N` output components (1 for float noise, 3 for vector noise).
#[inline(always)]
fn components<T: Scalar, const N: usize>(mut f: impl FnMut(usize) -> T) -> [T; N] {
    let mut r = [T::constant(0.0); N];
    for (c, slot) in r.iter_mut().enumerate() {
        *slot = f(c);
    }
    r
}

/// Signed Perlin noise at `p` (1–4 coordinates), its first `N` output components (1 or 3).
/// Inlined, so a domain's dimension picks its kernel at compile time; each kernel is
/// compiled for its component count.
#[inline(always)]
pub(crate) fn perlin<T: Scalar, const N: usize>(p: &[T], lattice: &Lattice) -> [T; N] {
    match *p {
        [x] => perlin1(x, lattice),
        [x, y] => perlin2(x, y, lattice),
        [x, y, z] => perlin3(x, y, z, lattice),
        [x, y, z, w] => perlin4([x, y, z, w], lattice),
        _ => unreachable!("noise domains have 1 to 4 dimensions"),
    }
}

fn perlin1<T: Scalar, const N: usize>(x: T, lat: &Lattice) -> [T; N] {
    let (xi, fx) = split(x);
    let u = fade(fx);
    let [h0, h1] = lat.corner_hashes([xi]);
    let fx1 = fx - 1.0;
    components(|c| lerp(grad1(byte(h0, c), fx), grad1(byte(h1, c), fx1), u) * SCALE1)
}

fn perlin2<T: Scalar, const N: usize>(x: T, y: T, lat: &Lattice) -> [T; N] {
    let (xi, fx) = split(x);
    let (yi, fy) = split(y);
    let (u, v) = (fade(fx), fade(fy));
    let [h00, h10, h01, h11] = lat.corner_hashes([xi, yi]);
    let (fx1, fy1) = (fx - 1.0, fy - 1.0);
    components(|c| {
        let g00 = grad2(byte(h00, c), fx, fy);
        let g10 = grad2(byte(h10, c), fx1, fy);
        let g01 = grad2(byte(h01, c), fx, fy1);
        let g11 = grad2(byte(h11, c), fx1, fy1);
        lerp(lerp(g00, g10, u), lerp(g01, g11, u), v) * SCALE2
    })
}

fn perlin3<T: Scalar, const N: usize>(x: T, y: T, z: T, lat: &Lattice) -> [T; N] {
    #[cfg(target_arch = "x86_64")]
    if !T::HAS_DERIVS {
        let p = [x, y, z].map(T::value);
        // SAFETY: SSE2 is part of every x86-64 target, so the kernel's instructions exist.
        let r = unsafe { super::perlin_sse2::perlin3::<N>(p[0], p[1], p[2], lat) };
        return r.map(T::constant);
    }
    let (xi, fx) = split(x);
    let (yi, fy) = split(y);
    let (zi, fz) = split(z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    perlin3_lanes(fx, fy, fz, u, v, w, [xi, yi, zi], lat)
}

/// [`perlin3`] after the split, one corner at a time (derivatives, and other targets).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn perlin3_lanes<T: Scalar, const N: usize>(
    fx: T,
    fy: T,
    fz: T,
    u: T,
    v: T,
    w: T,
    cell: [i32; 3],
    lat: &Lattice,
) -> [T; N] {
    let [xi, yi, zi] = cell;
    // The offsets from the far corners (what `offsets` gives on the axes a corner steps).
    let (gx, gy, gz) = (fx - 1.0, fy - 1.0, fz - 1.0);
    // hash[k] for corner k = x + 2y + 4z.
    let hash: [u32; 8] = lat.corner_hashes([xi, yi, zi]);
    components(|c| {
        let g = |k: usize, rx, ry, rz| grad3(byte(hash[k], c), rx, ry, rz);
        // Along z, then x, then y.
        let xy0 = lerp(g(0, fx, fy, fz), g(4, fx, fy, gz), w);
        let xy1 = lerp(g(1, gx, fy, fz), g(5, gx, fy, gz), w);
        let xy2 = lerp(g(2, fx, gy, fz), g(6, fx, gy, gz), w);
        let xy3 = lerp(g(3, gx, gy, fz), g(7, gx, gy, gz), w);
        let xx0 = lerp(xy0, xy1, u);
        let xx1 = lerp(xy2, xy3, u);
        lerp(xx0, xx1, v) * SCALE3
    })
}

fn perlin4<T: Scalar, const N: usize>(p: [T; 4], lat: &Lattice) -> [T; N] {
    let split4 = p.map(split);
    let cell = split4.map(|(i, _)| i);
    let frac = split4.map(|(_, f)| f);
    let [u, v, t, s] = frac.map(fade);
    // hash[k] for corner k = x + 2y + 4z + 8w.
    let hash: [u32; 16] = lat.corner_hashes(cell);
    components(|c| {
        let g: [T; 16] = std::array::from_fn(|k| {
            let [rx, ry, rz, rw] = offsets(frac, k);
            grad4(byte(hash[k], c), rx, ry, rz, rw)
        });
        let r = if T::HAS_DERIVS {
            // Along w, z, x, y.
            let xyz: [T; 8] = std::array::from_fn(|k| lerp(g[k], g[k + 8], s));
            let xy: [T; 4] = std::array::from_fn(|k| lerp(xyz[k], xyz[k + 4], t));
            lerp(lerp(xy[0], xy[1], u), lerp(xy[2], xy[3], u), v)
        } else {
            // Along z, x, y within each w slice, then along w.
            let slice = |o: usize| {
                let xy: [T; 4] = std::array::from_fn(|k| lerp(g[o + k], g[o + k + 4], t));
                lerp(lerp(xy[0], xy[1], u), lerp(xy[2], xy[3], u), v)
            };
            lerp(slice(0), slice(8), s)
        };
        r * SCALE4
    })
}

/// The offset from corner `k` to the point: `frac - 1` on the axes the corner steps.
#[inline]
fn offsets<T: Scalar, const N: usize>(frac: [T; N], k: usize) -> [T; N] {
    std::array::from_fn(|d| {
        if (k >> d) & 1 == 1 {
            frac[d] - 1.0
        } else {
            frac[d]
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE2 kernel gives the scalar one's bits: values and vector components, on an
    /// unbounded and a periodic lattice, at ordinary, negative, huge and non-finite points.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse2_kernel_equals_the_scalar_one() {
        fn scalar<const N: usize>(p: [f32; 3], lat: &Lattice) -> [f32; N] {
            let [(xi, fx), (yi, fy), (zi, fz)] = p.map(split);
            perlin3_lanes(fx, fy, fz, fade(fx), fade(fy), fade(fz), [xi, yi, zi], lat)
        }
        let mut s = 0x2545_f491_u32;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            s
        };
        let mut points = vec![
            [0.0, 0.0, 0.0],
            [-0.0, 1.0, -1.0],
            [0.5, -0.5, 7.25],
            [f32::NAN, 0.3, 0.2],
            [f32::INFINITY, -3.5, 1e30],
            [3.0e9, -3.0e9, 16_777_216.0],
            // The edges of the floor's and the cell conversion's ranges.
            [-2_147_483_648.0, 2_147_483_648.0, -2_147_483_904.0],
            [8_388_608.0, -8_388_608.0, 8_388_607.5],
            [-8_388_607.5, -0.5, -1.0e-45],
            [-f32::MIN_POSITIVE, f32::NEG_INFINITY, -0.999_999_94],
            [2_147_483_520.0, -2_147_483_520.0, f32::MAX],
        ];
        for _ in 0..20_000 {
            let v = |b: u32| (b as i32) as f32 / 16_777_216.0;
            points.push([v(next()), v(next()), v(next())]);
            points.push([f32::from_bits(next()), v(next()), f32::from_bits(next())]);
        }
        let lattices = [Lattice::UNBOUNDED, Lattice::periodic([3.0, 5.0, 2.0, 1.0])];
        for p in points {
            for lat in &lattices {
                let [x, y, z] = p;
                let bits = |v: &[f32]| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>();
                let one: [f32; 1] = perlin3(x, y, z, lat);
                let three: [f32; 3] = perlin3(x, y, z, lat);
                assert_eq!(bits(&one), bits(&scalar::<1>(p, lat)), "{p:?} {lat:?}");
                assert_eq!(bits(&three), bits(&scalar::<3>(p, lat)), "{p:?} {lat:?}");
            }
        }
    }

    #[test]
    fn fade_fixes_ends_and_middle() {
        assert_eq!(fade(0.0f32), 0.0);
        assert_eq!(fade(1.0f32), 1.0);
        assert_eq!(fade(0.5f32), 0.5);
    }

    #[test]
    fn gradient_tables_are_perlins() {
        // 1D: slopes 1..8 and their negatives.
        let slopes: Vec<f32> = (0..16).map(|h| grad1(h, 1.0f32)).collect();
        assert_eq!(
            slopes,
            [
                1., 2., 3., 4., 5., 6., 7., 8., -1., -2., -3., -4., -5., -6., -7., -8.
            ]
        );
        // 2D: read the direction back from the dot products with the axes.
        let dirs: Vec<(f32, f32)> = (0..8)
            .map(|h| (grad2(h, 1.0f32, 0.0), grad2(h, 0.0f32, 1.0)))
            .collect();
        assert_eq!(
            dirs,
            [
                (1., 2.),
                (-1., 2.),
                (1., -2.),
                (-1., -2.),
                (2., 1.),
                (2., -1.),
                (-2., 1.),
                (-2., -1.)
            ]
        );
        // 3D: every direction is a cube edge midpoint (two ±1, one 0).
        for h in 0..16 {
            let g = [
                grad3(h, 1.0f32, 0.0, 0.0),
                grad3(h, 0.0f32, 1.0, 0.0),
                grad3(h, 0.0f32, 0.0, 1.0),
            ];
            assert_eq!(g.iter().filter(|c| c.abs() == 1.0).count(), 2, "{h}: {g:?}");
            assert_eq!(g.iter().filter(|c| **c == 0.0).count(), 1, "{h}: {g:?}");
        }
        // 4D: three ±1 and one 0, all 32 distinct.
        let mut seen = std::collections::HashSet::new();
        for h in 0..32 {
            let g: [f32; 4] = std::array::from_fn(|d| {
                let mut e = [0.0f32; 4];
                e[d] = 1.0;
                grad4(h, e[0], e[1], e[2], e[3])
            });
            assert_eq!(g.iter().filter(|c| c.abs() == 1.0).count(), 3, "{h}: {g:?}");
            assert!(seen.insert(g.map(f32::to_bits)));
        }
    }
}
