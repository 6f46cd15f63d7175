//! Reading and writing float operands, with and without derivatives.

use glam::Vec3;

use super::layout::F;
use crate::noise::Dual2;

pub type D = Dual2<f32>;

#[inline]
fn at(o: F, k: u32) -> usize {
    (o.off + if o.n == 1 { 0 } else { k }) as usize
}

/// Value `k` (a one-value operand broadcasts).
#[inline]
pub fn get(f: &[f32], o: F, k: u32) -> f32 {
    f[at(o, k)]
}

/// Value `k` with its partials (zero when the operand carries none).
#[inline]
pub fn getd(f: &[f32], o: F, k: u32) -> D {
    let i = at(o, k);
    if o.dstride == 0 {
        D::constant(f[i])
    } else {
        let s = o.dstride as usize;
        D::new(f[i], f[i + s], f[i + 2 * s])
    }
}

/// Stores value `k` and, when the destination carries them, its partials.
#[inline]
pub fn putd(f: &mut [f32], o: F, k: u32, v: D) {
    let i = (o.off + k) as usize;
    f[i] = v.val;
    if o.dstride != 0 {
        let s = o.dstride as usize;
        f[i + s] = v.dx;
        f[i + 2 * s] = v.dy;
    }
}

/// Stores a plain value and clears the partials a derivative-carrying destination has.
#[inline]
pub fn put_plain(f: &mut [f32], o: F, k: u32, v: f32) {
    putd(f, o, k, D::constant(v));
}

#[inline(always)]
pub fn get3(f: &[f32], o: F) -> Vec3 {
    Vec3::new(get(f, o, 0), get(f, o, 1), get(f, o, 2))
}

#[inline(always)]
pub fn get3d(f: &[f32], o: F) -> Dual2<Vec3> {
    if o.dstride == 0 {
        return Dual2::<Vec3>::constant(get3(f, o));
    }
    Dual2::<Vec3>::from_components([getd(f, o, 0), getd(f, o, 1), getd(f, o, 2)])
}

/// Stores a plain vector, clearing the partials a derivative-carrying destination has.
#[inline(always)]
pub fn put3(f: &mut [f32], o: F, v: Vec3) {
    put3d(f, o, Dual2::<Vec3>::constant(v))
}

/// Stores a vector and, when the destination carries them, its partials: each block whole
/// when the blocks do not overlap (every vector symbol's), else value by value as `putd`.
#[inline(always)]
pub fn put3d(f: &mut [f32], o: F, v: Dual2<Vec3>) {
    let (i, s) = (o.off as usize, o.dstride as usize);
    if s == 0 || s >= 3 {
        f[i..i + 3].copy_from_slice(&v.val.to_array());
        if s != 0 {
            f[i + s..i + s + 3].copy_from_slice(&v.dx.to_array());
            f[i + 2 * s..i + 2 * s + 3].copy_from_slice(&v.dy.to_array());
        }
        return;
    }
    for k in 0..3 {
        putd(f, o, k, v.component(k as usize));
    }
}

/// A matrix operand as glam reads it (OSL's row-major numbers are glam's columns).
pub fn get_m(f: &[f32], o: F) -> glam::Mat4 {
    let s = o.off as usize;
    let mut a = [0.0; 16];
    if o.n == 1 {
        a.fill(f[s]);
    } else {
        a.copy_from_slice(&f[s..s + 16]);
    }
    glam::Mat4::from_cols_array(&a)
}

pub fn put_m(f: &mut [f32], o: F, m: glam::Mat4) {
    for (k, v) in m.to_cols_array().iter().enumerate() {
        put_plain(f, o, k as u32, *v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whole-block stores leave the registers as value-by-value stores do, for every
    /// derivative stride, overlapping blocks included.
    #[test]
    fn put3d_equals_component_stores() {
        let v = Dual2::new(
            Vec3::new(1.0, -2.0, 3.5),
            Vec3::new(-0.0, 0.25, 7.0),
            Vec3::new(9.0, -1.5, f32::NAN),
        );
        for dstride in [0, 1, 2, 3, 4, 9] {
            for off in [0, 5] {
                let o = F { off, n: 3, dstride };
                let (mut a, mut b) = (vec![-1.0f32; 48], vec![-1.0f32; 48]);
                put3d(&mut a, o, v);
                for k in 0..3 {
                    putd(&mut b, o, k, v.component(k as usize));
                }
                let bits = |x: &[f32]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "{o:?}");
                put3(&mut a, o, v.val);
                for k in 0..3 {
                    put_plain(&mut b, o, k, v.val[k as usize]);
                }
                assert_eq!(bits(&a), bits(&b), "{o:?}");
            }
        }
    }
}
