//! OSL's noise functions, computed the way OSL computes them.
//!
//! A clean re-implementation of the noises of the Open Shading Language (`oslnoise.h`,
//! `liboslnoise/simplexnoise.cpp`, `liboslexec/opnoise.cpp`). OSL is Copyright Contributors
//! to the Open Shading Language project, BSD-3-Clause; its simplex noise derives from Stefan
//! Gustavson's public-domain `sdnoise1234`.
//!
//! Every function takes one of OSL's four domains — `f32`, `(f32, f32)`, `Vec3` and
//! `(Vec3, f32)` — or the same with [`Dual2`] coordinates when derivatives are wanted; the
//! result is then a `Dual2` too. The `v` variants return a vector (OSL's colour, point or
//! vector results).
//!
//! | OSL | here | range |
//! |---|---|---|
//! | `snoise`, `noise("perlin")` | [`snoise`] | [-1, 1] in 1D and 2D; OSL's scales allow ±1.018 in 3D, ±1.281 in 4D |
//! | `noise`, `noise("uperlin")` | [`noise`] | `0.5 * (snoise + 1)`: [0, 1] in 1D and 2D |
//! | `cellnoise`, `noise("cell")` | [`cellnoise`] | [0, 1], constant per unit cell |
//! | `hashnoise`, `noise("hash")` | [`hashnoise`] | [0, 1], a hash of the float bits |
//! | `noise("simplex")` | [`simplex`] | [-1, 1] (the bound is about 0.91) |
//! | `noise("usimplex")` | [`usimplex`] | [0, 1] |
//! | `psnoise`, `pnoise`, periodic cell and hash | [`psnoise`], [`pnoise`], [`pcellnoise`], [`phashnoise`] | as above |
//! | `hash` | [`hash`], [`hash_int`] | `int` |
//!
//! Names are resolved by [`NoiseKind::resolve`]; Gabor noise is reported as unsupported.
//!
//! Where OSL's own result is NaN or garbage Nodal defines one instead: a coordinate that is
//! NaN, infinite or at least 2^31 in magnitude falls in the lattice cell `i32::MIN` (what
//! x86 makes of it, so cell and hash noise match OSL there) at offset 0, and simplex noise of
//! a non-finite coordinate is 0 with zero derivatives. No input value yields NaN; input
//! derivatives that are NaN stay NaN.

mod cell;
mod dual;
mod hash;
mod lanes;
mod names;
mod periodic;
mod perlin;
#[cfg(target_arch = "x86_64")]
mod perlin_avx2;
pub(crate) mod perlin_lanes;
#[cfg(target_arch = "x86_64")]
mod perlin_sse2;
mod simplex;

use glam::Vec3;

pub use dual::{Dual2, Scalar};
pub(crate) use hash::floor;
pub use hash::hash_int;
pub use names::{
    NameSource, NoiseError, NoiseKind, noise_by_name, pnoise_by_name, vnoise_by_name,
    vpnoise_by_name,
};

use cell::Key;
use periodic::Lattice;

mod sealed {
    use super::{Dual2, Vec3};
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for (f32, f32) {}
    impl Sealed for Vec3 {}
    impl Sealed for (Vec3, f32) {}
    impl Sealed for Dual2<f32> {}
    impl Sealed for (Dual2<f32>, Dual2<f32>) {}
    impl Sealed for Dual2<Vec3> {}
    impl Sealed for (Dual2<Vec3>, Dual2<f32>) {}
}

/// One of OSL's noise domains: `f32` (1D), `(f32, f32)` (2D), `Vec3` (3D, a point) and
/// `(Vec3, f32)` (4D, a point and time), plain or with [`Dual2`] coordinates.
pub trait Domain: Copy + sealed::Sealed {
    /// `f32`, or `Dual2<f32>` when the domain carries derivatives.
    type Value: Scalar;
    /// The period of periodic noise: the plain domain of the same shape.
    type Period: Copy;
    #[doc(hidden)]
    fn coords(self) -> ([Self::Value; 4], usize);
    #[doc(hidden)]
    fn periods(period: Self::Period) -> [f32; 4];
}

/// The vector result for domain `D`: `Vec3`, or `Dual2<Vec3>`.
pub type Vector<D> = <<D as Domain>::Value as Scalar>::Vector;

impl Domain for f32 {
    type Value = f32;
    type Period = f32;
    fn coords(self) -> ([f32; 4], usize) {
        ([self, 0.0, 0.0, 0.0], 1)
    }
    fn periods(p: f32) -> [f32; 4] {
        [p, 0.0, 0.0, 0.0]
    }
}

impl Domain for (f32, f32) {
    type Value = f32;
    type Period = (f32, f32);
    fn coords(self) -> ([f32; 4], usize) {
        ([self.0, self.1, 0.0, 0.0], 2)
    }
    fn periods(p: (f32, f32)) -> [f32; 4] {
        [p.0, p.1, 0.0, 0.0]
    }
}

impl Domain for Vec3 {
    type Value = f32;
    type Period = Vec3;
    fn coords(self) -> ([f32; 4], usize) {
        ([self.x, self.y, self.z, 0.0], 3)
    }
    fn periods(p: Vec3) -> [f32; 4] {
        [p.x, p.y, p.z, 0.0]
    }
}

impl Domain for (Vec3, f32) {
    type Value = f32;
    type Period = (Vec3, f32);
    fn coords(self) -> ([f32; 4], usize) {
        ([self.0.x, self.0.y, self.0.z, self.1], 4)
    }
    fn periods(p: (Vec3, f32)) -> [f32; 4] {
        [p.0.x, p.0.y, p.0.z, p.1]
    }
}

const DZERO: Dual2<f32> = Dual2::<f32>::constant(0.0);

impl Domain for Dual2<f32> {
    type Value = Dual2<f32>;
    type Period = f32;
    fn coords(self) -> ([Dual2<f32>; 4], usize) {
        ([self, DZERO, DZERO, DZERO], 1)
    }
    fn periods(p: f32) -> [f32; 4] {
        f32::periods(p)
    }
}

impl Domain for (Dual2<f32>, Dual2<f32>) {
    type Value = Dual2<f32>;
    type Period = (f32, f32);
    fn coords(self) -> ([Dual2<f32>; 4], usize) {
        ([self.0, self.1, DZERO, DZERO], 2)
    }
    fn periods(p: (f32, f32)) -> [f32; 4] {
        <(f32, f32)>::periods(p)
    }
}

impl Domain for Dual2<Vec3> {
    type Value = Dual2<f32>;
    type Period = Vec3;
    fn coords(self) -> ([Dual2<f32>; 4], usize) {
        (
            [
                self.component(0),
                self.component(1),
                self.component(2),
                DZERO,
            ],
            3,
        )
    }
    fn periods(p: Vec3) -> [f32; 4] {
        Vec3::periods(p)
    }
}

impl Domain for (Dual2<Vec3>, Dual2<f32>) {
    type Value = Dual2<f32>;
    type Period = (Vec3, f32);
    fn coords(self) -> ([Dual2<f32>; 4], usize) {
        let p = self.0;
        ([p.component(0), p.component(1), p.component(2), self.1], 4)
    }
    fn periods(p: (Vec3, f32)) -> [f32; 4] {
        <(Vec3, f32)>::periods(p)
    }
}

#[inline(always)]
fn perlin_at<D: Domain, const N: usize>(p: D, lattice: Lattice) -> [D::Value; N] {
    let (c, dim) = p.coords();
    perlin::perlin(&c[..dim], &lattice)
}

/// OSL's `0.5 * (r + 1)`.
fn unsigned<T: Scalar>(r: T) -> T {
    (r + 1.0) * 0.5
}

fn values<D: Domain>(p: D) -> ([f32; 4], usize) {
    let (c, dim) = p.coords();
    (c.map(Scalar::value), dim)
}

/// Signed Perlin noise, about [-1, 1] (OSL `snoise`, `noise("perlin")`).
pub fn snoise<D: Domain>(p: D) -> D::Value {
    perlin_at::<D, 1>(p, Lattice::UNBOUNDED)[0]
}

/// Vector signed Perlin noise; its x component equals [`snoise`].
pub fn vsnoise<D: Domain>(p: D) -> Vector<D> {
    D::Value::vector(perlin_at::<D, 3>(p, Lattice::UNBOUNDED))
}

/// Unsigned Perlin noise, [0, 1] (OSL `noise`, `noise("uperlin")`).
pub fn noise<D: Domain>(p: D) -> D::Value {
    unsigned(snoise(p))
}

/// Vector unsigned Perlin noise.
pub fn vnoise<D: Domain>(p: D) -> Vector<D> {
    D::Value::vector(perlin_at::<D, 3>(p, Lattice::UNBOUNDED).map(unsigned))
}

/// Periodic signed Perlin noise (OSL `psnoise`): periodic with `period` (floored, at least 1)
/// along each axis.
pub fn psnoise<D: Domain>(p: D, period: D::Period) -> D::Value {
    perlin_at::<D, 1>(p, Lattice::periodic(D::periods(period)))[0]
}

/// Periodic vector signed Perlin noise.
pub fn vpsnoise<D: Domain>(p: D, period: D::Period) -> Vector<D> {
    D::Value::vector(perlin_at::<D, 3>(p, Lattice::periodic(D::periods(period))))
}

/// Periodic unsigned Perlin noise (OSL `pnoise`).
pub fn pnoise<D: Domain>(p: D, period: D::Period) -> D::Value {
    unsigned(psnoise(p, period))
}

/// Periodic vector unsigned Perlin noise.
pub fn vpnoise<D: Domain>(p: D, period: D::Period) -> Vector<D> {
    let r = perlin_at::<D, 3>(p, Lattice::periodic(D::periods(period)));
    D::Value::vector(r.map(unsigned))
}

fn hashed<D: Domain>(key: Key, p: D, period: Option<D::Period>) -> D::Value {
    let (v, dim) = values(p);
    let per = period.map(D::periods);
    D::Value::constant(cell::scalar(
        key,
        &v[..dim],
        per.as_ref().map(|p| &p[..dim]),
    ))
}

fn vhashed<D: Domain>(key: Key, p: D, period: Option<D::Period>) -> Vector<D> {
    let (v, dim) = values(p);
    let per = period.map(D::periods);
    let r = cell::vector(key, &v[..dim], per.as_ref().map(|p| &p[..dim]));
    D::Value::vector(r.map(D::Value::constant))
}

/// Cell noise, [0, 1]: one value per unit cell (OSL `cellnoise`, `noise("cell")`).
/// Derivatives are zero.
pub fn cellnoise<D: Domain>(p: D) -> D::Value {
    hashed(Key::Cell, p, None)
}

/// Vector cell noise.
pub fn vcellnoise<D: Domain>(p: D) -> Vector<D> {
    vhashed(Key::Cell, p, None)
}

/// Periodic cell noise.
pub fn pcellnoise<D: Domain>(p: D, period: D::Period) -> D::Value {
    hashed(Key::Cell, p, Some(period))
}

/// Periodic vector cell noise.
pub fn vpcellnoise<D: Domain>(p: D, period: D::Period) -> Vector<D> {
    vhashed(Key::Cell, p, Some(period))
}

/// Hash noise, [0, 1]: uncorrelated for every distinct float input (OSL `hashnoise`,
/// `noise("hash")`). Derivatives are zero.
pub fn hashnoise<D: Domain>(p: D) -> D::Value {
    hashed(Key::Bits, p, None)
}

/// Vector hash noise.
pub fn vhashnoise<D: Domain>(p: D) -> Vector<D> {
    vhashed(Key::Bits, p, None)
}

/// Periodic hash noise: the coordinates are wrapped into `[0, period)` first.
pub fn phashnoise<D: Domain>(p: D, period: D::Period) -> D::Value {
    hashed(Key::Bits, p, Some(period))
}

/// Periodic vector hash noise.
pub fn vphashnoise<D: Domain>(p: D, period: D::Period) -> Vector<D> {
    vhashed(Key::Bits, p, Some(period))
}

fn simplex_at<D: Domain>(p: D, seed: u32, unsigned_range: bool) -> D::Value {
    let (c, dim) = p.coords();
    let v = c.map(Scalar::value);
    let (mut r, mut g) = simplex::simplex(&v[..dim], seed, D::Value::HAS_DERIVS);
    if unsigned_range {
        r = 0.5 * (r + 1.0);
        g = g.map(|d| d * 0.5);
    }
    D::Value::chain(r, &g[..dim], &c[..dim])
}

/// Signed simplex noise, about [-1, 1] (OSL `noise("simplex")`), with analytic derivatives.
pub fn simplex<D: Domain>(p: D) -> D::Value {
    simplex_at(p, 0, false)
}

/// Vector simplex noise: components use seeds 0, 1 and 2, so x equals [`simplex`].
pub fn vsimplex<D: Domain>(p: D) -> Vector<D> {
    D::Value::vector(std::array::from_fn(|s| simplex_at(p, s as u32, false)))
}

/// Unsigned simplex noise, [0, 1] (OSL `noise("usimplex")`).
pub fn usimplex<D: Domain>(p: D) -> D::Value {
    simplex_at(p, 0, true)
}

/// Vector unsigned simplex noise.
pub fn vusimplex<D: Domain>(p: D) -> Vector<D> {
    D::Value::vector(std::array::from_fn(|s| simplex_at(p, s as u32, true)))
}

/// OSL's `hash()` of floats: the lookup3 hash of their bits, as an `int`.
pub fn hash<D: Domain<Value = f32>>(p: D) -> i32 {
    let (v, dim) = p.coords();
    let bits = v.map(f32::to_bits);
    hash::inthash(&bits[..dim]) as i32
}

#[cfg(test)]
mod tests;
