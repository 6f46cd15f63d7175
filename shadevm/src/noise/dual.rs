//! Values with screen-space partial derivatives, the way OSL's `Dual2` carries them.
//!
//! The noise kernels are written once over [`Scalar`], which is either a plain `f32` or a
//! [`Dual2<f32>`]. Each operation here performs the same floating-point operations, in the
//! same order, as OSL's `dual.h`, so derivatives come out bit for bit as OSL computes them
//! (down to the sign of zero, which `printf("%g")` shows).

use std::fmt::Debug;
use std::ops::{Add, Mul, Neg, Sub};

use glam::Vec3;

/// A value with its partial derivatives along screen x and y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual2<T> {
    pub val: T,
    pub dx: T,
    pub dy: T,
}

impl<T> Dual2<T> {
    pub const fn new(val: T, dx: T, dy: T) -> Self {
        Dual2 { val, dx, dy }
    }
}

impl Dual2<f32> {
    /// A value whose derivatives are zero.
    pub const fn constant(val: f32) -> Self {
        Dual2::new(val, 0.0, 0.0)
    }
}

impl Dual2<Vec3> {
    /// A value whose derivatives are zero.
    pub const fn constant(val: Vec3) -> Self {
        Dual2::new(val, Vec3::ZERO, Vec3::ZERO)
    }

    /// Component `i` (0, 1 or 2) as a scalar dual.
    pub fn component(self, i: usize) -> Dual2<f32> {
        Dual2::new(self.val[i], self.dx[i], self.dy[i])
    }

    /// Assembles a vector dual from three scalar ones.
    pub fn from_components(c: [Dual2<f32>; 3]) -> Self {
        Dual2::new(
            Vec3::new(c[0].val, c[1].val, c[2].val),
            Vec3::new(c[0].dx, c[1].dx, c[2].dx),
            Vec3::new(c[0].dy, c[1].dy, c[2].dy),
        )
    }
}

impl Add for Dual2<f32> {
    type Output = Self;
    fn add(self, b: Self) -> Self {
        Dual2::new(self.val + b.val, self.dx + b.dx, self.dy + b.dy)
    }
}

impl Sub for Dual2<f32> {
    type Output = Self;
    fn sub(self, b: Self) -> Self {
        Dual2::new(self.val - b.val, self.dx - b.dx, self.dy - b.dy)
    }
}

impl Mul for Dual2<f32> {
    type Output = Self;
    fn mul(self, b: Self) -> Self {
        Dual2::new(
            self.val * b.val,
            self.val * b.dx + self.dx * b.val,
            self.val * b.dy + self.dy * b.val,
        )
    }
}

impl Neg for Dual2<f32> {
    type Output = Self;
    fn neg(self) -> Self {
        Dual2::new(-self.val, -self.dx, -self.dy)
    }
}

/// Dual times a plain number scales every element (OSL's `Dual * S`).
impl Mul<f32> for Dual2<f32> {
    type Output = Self;
    fn mul(self, b: f32) -> Self {
        Dual2::new(self.val * b, self.dx * b, self.dy * b)
    }
}

/// Adding a plain number moves only the value.
impl Add<f32> for Dual2<f32> {
    type Output = Self;
    fn add(self, b: f32) -> Self {
        Dual2::new(self.val + b, self.dx, self.dy)
    }
}

impl Sub<f32> for Dual2<f32> {
    type Output = Self;
    fn sub(self, b: f32) -> Self {
        Dual2::new(self.val - b, self.dx, self.dy)
    }
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for super::Dual2<f32> {}
}

/// The number type a noise is evaluated in: `f32`, or [`Dual2<f32>`] when derivatives are
/// wanted. Sealed: the kernels rely on exactly these two.
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Mul<f32, Output = Self>
    + Add<f32, Output = Self>
    + Sub<f32, Output = Self>
    + sealed::Sealed
{
    /// The matching vector-valued result: `Vec3` or `Dual2<Vec3>`.
    type Vector: Copy + Debug + PartialEq;

    /// Whether derivatives are carried; kernels skip derivative-only work when not.
    const HAS_DERIVS: bool;

    /// The value without its derivatives.
    fn value(self) -> f32;

    /// A constant: OSL's `T(c)`, whose derivatives are zero. Kept distinct from `Mul<f32>`
    /// and friends because `Dual * T(c)` and `Dual * c` differ in the sign of zero partials.
    fn constant(c: f32) -> Self;

    /// The same derivatives with another value (what `floorfrac` does to its input).
    fn with_value(self, v: f32) -> Self;

    /// Packs three components into the vector result.
    fn vector(c: [Self; 3]) -> Self::Vector;

    /// `value` with derivatives from the chain rule, given the noise's gradient with respect
    /// to each input coordinate. The sum runs in input order, as OSL writes it.
    fn chain(value: f32, gradient: &[f32], inputs: &[Self]) -> Self;
}

impl Scalar for f32 {
    type Vector = Vec3;
    const HAS_DERIVS: bool = false;

    fn value(self) -> f32 {
        self
    }
    fn constant(c: f32) -> Self {
        c
    }
    fn with_value(self, v: f32) -> Self {
        v
    }
    fn vector(c: [Self; 3]) -> Vec3 {
        Vec3::new(c[0], c[1], c[2])
    }
    fn chain(value: f32, _gradient: &[f32], _inputs: &[Self]) -> Self {
        value
    }
}

impl Scalar for Dual2<f32> {
    type Vector = Dual2<Vec3>;
    const HAS_DERIVS: bool = true;

    fn value(self) -> f32 {
        self.val
    }
    fn constant(c: f32) -> Self {
        Dual2::<f32>::constant(c)
    }
    fn with_value(self, v: f32) -> Self {
        Dual2::new(v, self.dx, self.dy)
    }
    fn vector(c: [Self; 3]) -> Dual2<Vec3> {
        Dual2::from_components(c)
    }
    fn chain(value: f32, gradient: &[f32], inputs: &[Self]) -> Self {
        let mut dx = gradient[0] * inputs[0].dx;
        let mut dy = gradient[0] * inputs[0].dy;
        for (g, i) in gradient.iter().zip(inputs).skip(1) {
            dx += g * i.dx;
            dy += g * i.dy;
        }
        Dual2::new(value, dx, dy)
    }
}

/// `a` at `u = 0`, `b` at `u = 1`, as OIIO's `lerp`: `a*(1-u) + b*u`.
pub(crate) fn lerp<T: Scalar>(a: T, b: T, u: T) -> T {
    a * (T::constant(1.0) - u) + b * u
}
